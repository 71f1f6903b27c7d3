#pragma once

// `org annotate stats ROOT`: how far labelling has got and what the labels
// hold. Per sequence: frames, labelled frames, the share of labelled pixels
// per class (unlabelled 0, floor 1, obstacle >= 2) and obstacle instances,
// counted as formats.md s.2 defines them (8-connected components of the
// pixels with label > 1), plus the number of distinct obstacle ids used.

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "capture/dataset/sequence.h"

namespace org::annotate {

// Which sequences of a root a command works on (empty: any).
struct SequenceFilter {
  std::string split;  // "train" / "test"
  std::string scene;
  std::string seq;    // three digits
};

// The sequences of `root` that pass `filter`, sorted; throws org::Error
// naming the root and the filter when there are none.
std::vector<SequenceId> SelectSequences(const std::filesystem::path& root, const SequenceFilter& filter);

struct LabelStatsOptions {
  std::filesystem::path root;  // dataset root (required)
  SequenceFilter filter;       // default: every sequence
  bool quiet = false;          // no progress output

  bool Check(std::string* why) const;
};

struct SequenceLabelStats {
  SequenceId id;
  size_t frames = 0;
  size_t labelled = 0;
  std::array<size_t, 3> pixels{};  // unlabelled, floor, obstacle, over labelled frames
  size_t instances = 0;            // 8-connected obstacle components, summed over frames
  size_t obstacle_ids = 0;         // distinct values >= 2, summed over frames
};

struct LabelStats {
  std::vector<SequenceLabelStats> sequences;
  SequenceLabelStats total;  // id left empty

  // A fixed-width table, one row per sequence and a total row.
  std::string Table() const;
};

LabelStats RunLabelStatsImpl(const LabelStatsOptions& options);

// Number of 8-connected components of the pixels with value > 1.
size_t CountObstacleInstances(const cv::Mat& label);

}  // namespace org::annotate
