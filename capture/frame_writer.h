#pragma once

// Writes the frames of one sequence as they are recorded, in the ORG layout
// (formats.md s.2), without ever blocking the capture loop.
//
//   capture loop --TryPush--> bounded queue --> N encoder threads (PNG)
//        |                                         |  write ".pending" file,
//   (full: frame dropped, counted)                 |  start its write-back
//                                                  v
//                          commit thread, strictly in push order: fdatasync
//                          the image (fsync_images), rename it to its final
//                          name, then append its odometry and timestamp rows
//
// The encoders never wait on the disk: the flush that makes a rename safe
// against power loss happens on the commit thread, whose write-back was
// started (sync_file_range) as soon as the encoder wrote the file.
// Frame numbers are given at commit, so a frame that fails to encode leaves
// no hole. The text files are appended one whole line per write() and
// fsync'd every `text_sync_interval_s`, so a killed recorder leaves files
// that read back: every committed image has its rows; only frames still in
// the queue, in an encoder or waiting for commit are lost (their .pending
// files sit in a hidden folder outside the image tree).

#include <condition_variable>
#include <deque>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

#include "capture/dataset/sequence.h"
#include "capture/diff_drive_odometry.h"
#include "capture/png_encoder.h"

namespace org {

struct FrameWriterOptions {
  // PNG encoder threads (0: one per core).
  int threads = 0;
  // Frames waiting for an encoder; beyond this a new frame is dropped.
  int queue_capacity = 16;
  // PNG encoding (png_encoder.h): filter Sub, zlib level 1, strategy RLE by
  // default, about 3x faster than cv::imencode with IMWRITE_PNG_COMPRESSION 1
  // (libpng's adaptive filters) and no larger.
  PngEncoderOptions png;
  // fsync each image before its rename (safe against power loss; costs I/O).
  bool fsync_images = true;
  // Seconds between fsyncs of the odometry and timestamp files.
  double text_sync_interval_s = 1.0;
  // Also write each frame's wheel angles (PlanarState::wheel_*_rad) to
  // <scene>_<seq>_wheels.txt beside the odometry file
  // (capture/dataset/wheel_angles.h): what `calib odom-camera` calibrates
  // the wheel radii and base from.
  bool write_wheel_angles = true;
  bool Check(std::string* why) const;
};

// One frame to write: the image and the base pose at its capture time.
struct FrameJob {
  cv::Mat bgr;
  double image_time = 0.0;     // s, as written
  double odometry_time = 0.0;  // s, as written
  PlanarState pose;            // odom_from_base (planar)
};

struct FrameWriterCounters {
  uint64_t pushed = 0;
  uint64_t written = 0;
  uint64_t dropped_queue_full = 0;
  uint64_t failed = 0;
  uint64_t bytes = 0;
  int queue_depth = 0;
  int queue_capacity = 0;
  std::string last_error;
};

// One odometry row (formats.md s.2) for a planar pose; velocities in the base frame.
OdometryRecord PlanarOdometryRecord(const std::string& frame_name, double time, const PlanarState& pose);

class FrameWriter {
 public:
  // Creates the sequence's folders and opens its text files for appending.
  FrameWriter(const SequencePaths& paths, FrameWriterOptions options);
  ~FrameWriter();
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;
  // Encoder threads actually running (options.threads, or the cores).
  int threads() const { return static_cast<int>(workers_.size()); }

  // Queues a frame; false (and counted) when the queue is full.
  bool TryPush(FrameJob job);
  // Writes everything queued, syncs and closes; idempotent.
  void Finish();
  FrameWriterCounters counters() const;
  const SequencePaths& paths() const { return paths_; }
  std::filesystem::path pending_dir() const { return pending_dir_; }

 private:
  struct Done {
    std::filesystem::path pending;  // empty: failed
    int fd = -1;                    // the pending file, still open (fsync_images)
    FrameJob meta;                  // bgr released
  };
  void Worker();
  void Committer();
  void Commit(Done* d);  // fdatasync, rename, rows; without commit_mutex_ held
  void AppendLine(int fd, const std::string& line);
  void SyncText(bool force);

  SequencePaths paths_;
  FrameWriterOptions options_;
  std::filesystem::path pending_dir_;
  int odometry_fd_ = -1;
  int timestamp_fd_ = -1;
  int wheels_fd_ = -1;

  mutable std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<std::pair<uint64_t, FrameJob>> queue_;
  bool stopping_ = false;
  bool finished_ = false;
  uint64_t next_id_ = 0;
  std::vector<std::thread> workers_;

  mutable std::mutex commit_mutex_;
  std::condition_variable commit_cv_;
  bool encoders_done_ = false;
  std::thread committer_;
  std::map<uint64_t, Done> done_;
  uint64_t next_commit_ = 0;
  int next_frame_number_ = 1;
  double last_sync_ = 0.0;
  FrameWriterCounters counters_;
};

}  // namespace org
