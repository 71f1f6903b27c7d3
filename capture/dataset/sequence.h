#pragma once

// The ORG dataset layout (formats.md s.2): reading and writing sequences.
//
//   ROOT/calibration.yaml
//   ROOT/image/<split>/<scene>/<seq>/<scene>_<seq>_<frame>_image.png
//   ROOT/gtCoarse_Segmentation/<split>/<scene>/<scene>_<seq>_<frame>_gtCoarse_labelIds.png
//   ROOT/odometry/<split>/<scene>/<scene>_<seq>_odom.txt
//   ROOT/timestamp/<split>/<scene>/<scene>_<seq>_ts.txt
//
// <seq> is three digits, <frame> seven digits counting from 1. Images are
// 8-bit colour PNG (read as BGR, OpenCV's order); labels 8-bit single
// channel: 0 unlabelled, 1 floor, >= 2 obstacle. Odometry rows:
// "name t x y z qx qy qz qw vx vy vz wx wy wz"; timestamp rows:
// "name image_time odometry_time". '#' starts a comment line.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/rigid3.h"

namespace org {

// Label values (formats.md s.2).
inline constexpr uint8_t kLabelUnlabelled = 0;
inline constexpr uint8_t kLabelFloor = 1;
inline constexpr uint8_t kLabelFirstObstacle = 2;

struct SequenceId {
  std::string split;  // "train" or "test"
  std::string scene;  // e.g. "19_TeachingBuilding3_F1Hall"
  std::string seq;    // three digits, "001"

  std::string ToString() const { return split + "/" + scene + "/" + seq; }
  bool operator==(const SequenceId&) const = default;
};

// "<scene>_<seq>_<frame:07>" (frame counts from 1).
std::string FrameName(const std::string& scene, const std::string& seq, int frame_number);

// Paths of one sequence's files under ROOT.
struct SequencePaths {
  std::filesystem::path root;
  SequenceId id;

  std::filesystem::path ImageDir() const;
  std::filesystem::path ImagePath(int frame_number) const;
  std::filesystem::path LabelDir() const;
  std::filesystem::path LabelPath(int frame_number) const;
  std::filesystem::path OdometryPath() const;
  std::filesystem::path TimestampPath() const;
};

// One row of the odometry file: the base's pose in the odometry frame.
struct OdometryRecord {
  std::string frame_name;
  double time = 0.0;                // s
  Rigid3 odom_from_base;            // position (m) and orientation
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();   // m/s
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // rad/s
};

// One row of the timestamp file.
struct TimestampRecord {
  std::string frame_name;
  double image_time = 0.0;     // s
  double odometry_time = 0.0;  // s, of the pose written for the image
};

// Parsers and writers of the two text files. Errors name the file and line
// (wrong column count, non-numeric or NaN values, non-unit quaternion,
// time stamps going backwards).
std::vector<OdometryRecord> ReadOdometryFile(const std::filesystem::path& path);
void WriteOdometryFile(const std::filesystem::path& path, const std::vector<OdometryRecord>& records);
std::vector<TimestampRecord> ReadTimestampFile(const std::filesystem::path& path);
void WriteTimestampFile(const std::filesystem::path& path, const std::vector<TimestampRecord>& records);

// As the two readers above, but every problem goes to *problems (one
// "<file>:<line>: <what>" message each) instead of throwing at the first;
// rows with a problem are left out; `lines` (optional) receives the line
// number of each returned row. What `org dataset check` uses.
std::vector<OdometryRecord> ReadOdometryFile(const std::filesystem::path& path, std::vector<std::string>* problems,
                                             std::vector<int>* lines = nullptr);
std::vector<TimestampRecord> ReadTimestampFile(const std::filesystem::path& path, std::vector<std::string>* problems,
                                               std::vector<int>* lines = nullptr);

// Parses "<scene>_<seq>_<frame:07>" back into its frame number; nullopt if
// `name` is not a frame name of that scene and sequence.
std::optional<int> ParseFrameName(const std::string& name, const std::string& scene, const std::string& seq);

// Largest allowed | |q| - 1 | of a quaternion read from a file.
inline constexpr double kQuaternionNormTolerance = 1e-3;

struct Frame {
  int number = 0;           // 1-based, from the file name
  std::string name;         // "<scene>_<seq>_<frame>"
  std::filesystem::path image_path;
  std::optional<std::filesystem::path> label_path;  // only labelled frames
  OdometryRecord odometry;
  std::optional<TimestampRecord> timestamp;
};

// A sequence opened for reading: frames in capture order with their poses.
class Sequence {
 public:
  // Enumerates images and labels, reads odometry and timestamps, and checks
  // they agree (one odometry row per image, same names, same order). Throws
  // FormatError naming the file and line on any mismatch.
  static Sequence Open(const std::filesystem::path& root, const SequenceId& id);

  const SequenceId& id() const { return paths_.id; }
  const SequencePaths& paths() const { return paths_; }
  const std::vector<Frame>& frames() const { return frames_; }
  size_t size() const { return frames_.size(); }

  // 8-bit BGR image; throws naming the file if unreadable.
  cv::Mat ReadImage(size_t index) const;
  // 8-bit single-channel label, checked to match the image size; nullopt if
  // the frame has no label file.
  std::optional<cv::Mat> ReadLabel(size_t index) const;
  // Distance travelled by the base over the whole sequence (m).
  double TravelledDistance() const;
  // Time from the first to the last odometry stamp (s); 0 for < 2 frames.
  double Duration() const;
  // Number of frames with a label file.
  size_t NumLabelled() const;

 private:
  SequencePaths paths_;
  std::vector<Frame> frames_;
};

// A dataset root: enumerates splits, scenes and sequences.
class Dataset {
 public:
  static Dataset Open(const std::filesystem::path& root);
  const std::filesystem::path& root() const { return root_; }
  // Every sequence found under image/, optionally of one split, sorted.
  std::vector<SequenceId> Sequences(const std::string& split = "") const;
  std::filesystem::path CalibrationPath() const { return root_ / "calibration.yaml"; }

 private:
  std::filesystem::path root_;
  std::vector<SequenceId> sequences_;
};

// Resolves a path given to a command: a dataset root, or one sequence's image
// folder (ROOT/image/<split>/<scene>/<seq>). Returns the root and, for a
// sequence folder, its id.
struct DatasetSelection {
  std::filesystem::path root;
  std::vector<SequenceId> sequences;
};
DatasetSelection ResolveDatasetPath(const std::filesystem::path& path, const std::string& split = "");

// Writes one sequence: images and labels as they come (atomically, each
// file temp + rename), the odometry and timestamp files at Finish() (and
// periodically, so an interrupted recording stays readable).
class SequenceWriter {
 public:
  // Refuses (org::Error) to write into a sequence that already has images or
  // an odometry file, so that nothing recorded earlier is overwritten.
  SequenceWriter(const std::filesystem::path& root, const SequenceId& id);
  // Writes the text files if frames were added since the last write (errors
  // are logged, not thrown), so an interrupted run stays readable.
  ~SequenceWriter();
  SequenceWriter(const SequenceWriter&) = delete;
  SequenceWriter& operator=(const SequenceWriter&) = delete;
  SequenceWriter(SequenceWriter&&) = default;
  // Appends the next frame (numbered from 1). `label` may be empty.
  // `bgr` is 8-bit, 3 (or 1) channels, every frame the same size; `label`
  // 8-bit single channel of that size. Empty frame names in the records are
  // filled in; given ones must equal FrameName(scene, seq, number). Times
  // must not go backwards and the quaternion must be unit (throws org::Error).
  void AddFrame(const cv::Mat& bgr, const OdometryRecord& odometry, const TimestampRecord& timestamp,
                const cv::Mat& label = cv::Mat());
  // Writes the text files; idempotent.
  void Finish();
  int num_frames() const { return static_cast<int>(odometry_.size()); }
  const SequencePaths& paths() const { return paths_; }

 private:
  SequencePaths paths_;
  std::vector<OdometryRecord> odometry_;
  std::vector<TimestampRecord> timestamps_;
  cv::Size image_size_;
  size_t frames_written_to_text_ = 0;  // frames in the text files on disk
};

// Every this many frames the writer rewrites the odometry and timestamp files.
inline constexpr int kSequenceWriterFlushEvery = 50;

}  // namespace org
