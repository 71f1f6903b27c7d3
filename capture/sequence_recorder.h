#pragma once

// Records one ORG sequence (formats.md s.2) from a camera and a Kobuki base.
//
// Threads: the base driver's reader (kobuki_driver.h) pushes every odometry
// sample into a PoseInterpolator and a raw log buffer - it never waits on
// the disk. The capture loop (Run) grabs frames, holds each until odometry
// after its capture time has arrived, interpolates the base pose at that
// time (pose_interpolator.h; odometry is buffered on the firmware clock and
// the image time mapped through the clock model as it stands when the frame
// is processed, so early packets are not stuck with an early clock fit), applies --min-travel and hands the frame to
// the FrameWriter (bounded queue, PNG thread pool; a full queue drops the
// frame and counts it). A frame whose neighbours in time are missing (the
// base silent or unplugged) is flagged and left out, never given a stale
// pose. The camera's sequence numbers count frames the device dropped.
//
// Besides the ORG files it writes, under ROOT/capture/<split>/<scene>/:
//   <scene>_<seq>_manifest.json  devices, serials, firmware, camera controls,
//       clock model, counters, base gaps, flagged frames; rewritten every
//       few seconds ("complete": false until the end)
//   <scene>_<seq>_base.txt       every base packet: raw ticks, gyro, battery,
//       firmware clock and the integrated pose
//
// Times written: host monotonic seconds + (unix - monotonic) taken at start,
// i.e. Unix time on one steady time base (manifest key time_base).

#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "capture/camera_source.h"
#include "capture/dataset/sequence.h"
#include "capture/frame_writer.h"
#include "capture/kobuki_driver.h"
#include "capture/pose_interpolator.h"

namespace org {

struct RecorderOptions {
  std::filesystem::path root;      // dataset root (created if missing)
  std::string split = "train";     // "train" or "test"
  std::string scene;               // scene name, e.g. 19_TeachingBuilding3_F1Hall
  std::string seq;                 // three digits; empty: next free number of the scene
  int max_frames = 0;              // stop after this many frames written (0: no limit)
  double duration_s = 0.0;         // stop after this long (0: no limit)
  double min_travel_m = 0.0;       // keep a frame only when the base moved this far since the last kept one
  double max_pose_wait_s = 0.5;    // how long a frame waits for odometry after its capture time
  double base_period_s = 0.02;     // the base's packet period (Kobuki: 50 Hz); a longer odometry span means lost packets
  double base_connect_timeout_s = 5.0;  // give up if the base sends nothing at start
  double clock_warmup_s = 1.0;          // base packets collected before the camera starts (clock model)
  double manifest_interval_s = 2.0;     // seconds between manifest rewrites
  double status_interval_s = 0.5;       // seconds between status callbacks
  PoseInterpolatorOptions interpolation;
  FrameWriterOptions writer;
  bool Check(std::string* why) const;
};

// What the live status line shows.
struct RecorderStatus {
  std::string sequence;           // split/scene/seq
  double elapsed_s = 0.0;
  double fps = 0.0;               // frames written per second (recent)
  uint64_t frames_captured = 0;
  uint64_t frames_written = 0;
  uint64_t dropped_queue_full = 0;
  uint64_t camera_drops = 0;      // gaps in the camera's sequence numbers
  uint64_t flagged_no_odometry = 0;
  uint64_t skipped_min_travel = 0;
  int queue_depth = 0, queue_capacity = 0;
  double distance_m = 0.0;
  double battery_volts = 0.0;
  bool base_connected = false;
  bool base_silent = false;
  double base_silent_for_s = 0.0;
  // "rec train/x/001  12.3s  10.0 fps  queue 1/8  drops 0  flagged 0  1.23 m  16.2 V  base ok"
  std::string ToLine() const;
};

struct RecorderSummary {
  SequenceId id;
  RecorderStatus status;
  std::string stop_reason;  // "max-frames", "duration", "signal", "camera ended"
  std::filesystem::path manifest_path;
  std::filesystem::path base_log_path;
};

// Next free three-digit sequence number of ROOT/<split>/<scene> ("001" if none).
std::string NextSequenceNumber(const std::filesystem::path& root, const std::string& split, const std::string& scene);
// Where the recorder's side files go.
std::filesystem::path ManifestPath(const SequencePaths& paths);
std::filesystem::path BaseLogPath(const SequencePaths& paths);

class SequenceRecorder {
 public:
  // `devices` is merged into the manifest's "devices" (e.g. USB serials,
  // simulator settings).
  SequenceRecorder(RecorderOptions options, CameraSource* camera, KobukiDriverOptions base,
                   nlohmann::json devices = nlohmann::json::object());
  // Records until a limit is reached or `stop` becomes true. Throws
  // org::Error if the base never answers or the camera fails to start.
  RecorderSummary Run(const std::atomic<bool>& stop, const std::function<void(const RecorderStatus&)>& on_status);

 private:
  RecorderOptions options_;
  CameraSource* camera_;
  KobukiDriverOptions base_;
  nlohmann::json devices_;
};

}  // namespace org
