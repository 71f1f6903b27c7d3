#pragma once

// `org dataset info` and `org dataset check`: what is in one or more ORG
// dataset roots (formats.md s.2), and whether every file in them keeps its
// contract.
//
// info: one row per sequence (split, scene, sequence, frames, labelled
//   frames, distance travelled by the base = sum of |p_i - p_{i-1}| over the
//   odometry rows, duration = last - first odometry time, image size) and a
//   totals row.
// check: validates calibration.yaml, every odometry and timestamp row,
//   every image (decodes, 8-bit, size = calibration camera width x height),
//   every label (8-bit single channel, size of its image, belongs to an
//   image), and that names, order and counts agree. Unlike Sequence::Open,
//   which stops at the first problem, it lists EVERY problem, each as
//   "<file>[:<line>]: <what>".
//
// Both accept dataset roots and sequence image folders
// (ROOT/image/<split>/<scene>/<seq>), several at once.

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "capture/dataset/sequence.h"
#include "core/progress.h"

namespace org {

struct DatasetInfoOptions {
  // Only this split ("train", "test"); empty = all.
  std::string split;
  // Progress on stderr (quiet for --quiet).
  ProgressOptions progress;
  bool Check(std::string* why) const;
};

struct SequenceInfo {
  std::filesystem::path root;
  SequenceId id;
  size_t frames = 0;
  size_t labelled = 0;
  double distance_m = 0.0;
  double duration_s = 0.0;
  cv::Size image_size;       // of the first frame (0x0 if none or unreadable)
  std::string error;         // non-empty when the sequence could not be opened
};

struct DatasetInfo {
  std::vector<SequenceInfo> sequences;
  // Root-level failures (missing root, not a dataset).
  std::vector<std::string> errors;
  // The table (header, one row per sequence, totals), ready to print.
  std::string Table() const;
  bool ok() const;
};

DatasetInfo RunDatasetInfoImpl(const std::vector<std::filesystem::path>& roots, const DatasetInfoOptions& options);

struct DatasetCheckOptions {
  // Only this split; empty = all.
  std::string split;
  // Decode every image and label (true) or only read PNG headers (false,
  // much faster; misses truncated pixel data in images).
  bool decode_images = true;
  // Require ROOT/calibration.yaml (formats.md: one root, one rig). When
  // false a missing file is not a problem, but a broken one still is.
  bool require_calibration = true;
  // Require a timestamp file per sequence.
  bool require_timestamps = true;
  ProgressOptions progress;
  bool Check(std::string* why) const;
};

struct DatasetCheckReport {
  std::vector<std::string> problems;  // "<file>[:<line>]: <what>", in the order found
  size_t roots = 0;
  size_t sequences = 0;
  size_t images = 0;
  size_t labels = 0;
  size_t text_files = 0;  // calibration, odometry and timestamp files read
  bool ok() const { return problems.empty(); }
  // "checked 2 roots, 3 sequences, 120 images, 12 labels, 7 text files: 5 problems" (or "no problems").
  std::string Summary() const;
};

DatasetCheckReport RunDatasetCheckImpl(const std::vector<std::filesystem::path>& roots,
                                       const DatasetCheckOptions& options);

}  // namespace org
