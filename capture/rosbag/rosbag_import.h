#pragma once

// `org import rosbag`: ROS 1 bags recorded on a robot (a camera topic and
// the base's odometry) turned into ORG sequences (formats.md s.2), one
// sequence per bag, numbered from the scene's next free number.
//
// Per bag: the odometry (nav_msgs/Odometry, or with `tf` the odom -> base
// transform of tf2_msgs/TFMessage) is read whole into an OdometryTrack
// (odometry_track.h); then every image in the time window is decoded
// (capture/rosbag/io/bag_file.h) and given the base pose at its header
// stamp by the recorder's PoseInterpolator, loaded with the whole track:
// linear position and shortest-arc heading between the samples on either
// side, only when both lie within max_gap_s of the stamp. Images without
// that (inside an odometry gap, before the first sample, after the last)
// are flagged and left out, never given a stale pose; --min-travel keeps a
// frame only once the base moved that far since the last kept one. Rows:
// odometry t = image time = the header stamp (the pose is interpolated at
// it), the timestamp file's odometry time likewise.
//
// Side file: ROOT/capture/<split>/<scene>/<scene>_<seq>_manifest.json (the
// recorder's place, sequence_recorder.h): the bag, topics, types,
// encodings, frames, counters, odometry gaps (with the frames they flagged),
// corrupt data skipped, flagged frames.
//
// Nothing is written unless every bag imports: the sequences are written
// into ROOT/.org-import-<pid>/ and moved into place at the end; any error
// removes that folder (and ROOT, if the import created it). Errors (org::Error,
// UsageError for choices the user must make) name the bag and, for data,
// the topic, message and bag time: not a bag, unreadable index, corrupt data
// (skipped and counted with skip_corrupt), unsupported encoding, missing or
// ambiguous topic, odometry that ends more than max_gap_s (bag time) before
// the images do, no frame with odometry.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "capture/dataset/sequence.h"
#include "core/progress.h"

namespace org {

struct RosbagImportOptions {
  std::vector<std::filesystem::path> bags;
  std::filesystem::path root;       // dataset root (created if missing)
  std::string split = "train";      // "train" or "test"
  std::string scene;                // scene name, e.g. 19_TeachingBuilding3_F1Hall
  std::string image_topic;          // empty: the only Image/CompressedImage topic
  std::string odom_topic;           // empty: the only Odometry topic (with tf: /tf)
  bool tf = false;                  // odometry from /tf's odom -> base transform
  std::string odom_frame = "odom";  // tf: the parent frame
  std::string base_frame;           // tf: the child; empty: base_footprint, else base_link
  double min_travel_m = 0.0;        // keep a frame once the base moved this far since the last kept one
  double start_s = 0.0;             // skip this long from the bag's start (bag time)
  double duration_s = 0.0;          // import this long from there (0: to the end)
  double max_gap_s = 0.0;           // interpolation bound (s); 0: 4 x the odometry's median period
  bool skip_corrupt = false;        // leave unreadable messages out (counted) instead of stopping
  ProgressOptions progress;
  bool Check(std::string* why) const;
};

struct RosbagImportResult {
  std::filesystem::path bag;
  SequenceId id;
  std::filesystem::path manifest_path;
  nlohmann::json manifest;  // what the manifest file holds
  uint64_t frames_written = 0;
  uint64_t frames_flagged = 0;  // no odometry on both sides within max_gap_s
  uint64_t frames_skipped_min_travel = 0;
  uint64_t corrupt_messages = 0;
};

struct RosbagImportSummary {
  std::vector<RosbagImportResult> bags;
  // One line per bag: "bag.bag -> train/scene/001: 120 frames, 3 flagged (no odometry), ...".
  std::string ToText() const;
};

RosbagImportSummary RunRosbagImportImpl(const RosbagImportOptions& options);

}  // namespace org
