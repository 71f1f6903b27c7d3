#pragma once

// Proposal recall of the detector's <frame>_proposals.csv files (`org detect
// --proposals`) against a dataset's labels, scored the way a check outside
// the project scores them (issue 14): the obstacle instances of a frame are
// the 8-connected components of label > 1 at the image's own size; an
// instance is found by the first N rows of its frame's CSV when one of them
// has box IoU >= t with the instance's bounding box (both half-open pixel
// rectangles x, y, w, h), for each N of `tops` and t of `ious`. Recall =
// found / instances, over all instances, the small ones (under
// small_area_1080p px, scaled by the image's area from 1920x1080) and the
// others, and per obstacle type where the root names them
// (ROOT/sim_<split>.json, eval/obstacle_types.h).

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "eval/obstacle_types.h"

namespace org::eval {

struct ProposalRecallOptions {
  std::vector<int> tops = {300, 1000, 3000};  // rows counted, increasing
  std::vector<double> ious = {0.5, 0.7};      // box IoU a match needs
  double small_area_1080p = 1000;             // px at 1920x1080
  bool Check(std::string* why) const;
};

// The boxes of a proposals CSV (header x,y,w,h,objectness), in file order.
// Throws org::FormatError naming `file`, the line and what was expected
// (a missing or different header, a row without five finite numbers, a
// negative width or height).
std::vector<cv::Rect2f> ParseProposalsCsv(const std::string& text, const std::string& file);

class ProposalRecall {
 public:
  explicit ProposalRecall(ProposalRecallOptions options = {});

  // One labelled frame: its label (CV_8U), its CSV's boxes in file order
  // and the types of its label values (empty: none named).
  void AddFrame(const cv::Mat& label, const std::vector<cv::Rect2f>& rows, const LabelTypes& types = {});

  size_t frames() const { return frames_; }
  // Instances of a group: "all", "small", "large" or an obstacle type.
  size_t Instances(const std::string& group) const;
  // Share of a group's instances found (0 when it has none) at ious[i] by the first tops[j] rows.
  double Recall(const std::string& group, size_t i, size_t j) const;

  // One row per group (all, small, large, then the types) and a column per
  // (IoU, top), in percent.
  std::string Table() const;
  nlohmann::json Json() const;

 private:
  struct Counts {
    size_t instances = 0;
    std::vector<size_t> found;  // [i * tops + j]
  };
  void Count(const std::string& group, const std::vector<bool>& found);

  ProposalRecallOptions options_;
  size_t frames_ = 0;
  std::map<std::string, Counts> groups_;
  std::vector<std::string> types_;  // in the order first seen
};

struct ProposalRecallRun {
  ProposalRecall recall;
  size_t labelled_frames = 0;  // in the selected sequences
  size_t missing_csv = 0;      // labelled frames without a CSV (left out)
};

// Every labelled frame of `roots` (split `split`, '' = all) whose CSV is
// under `proposals_dir` where `org detect -o proposals_dir --proposals`
// writes it: <split>/<scene>/<seq>/<frame>_proposals.csv. Throws org::Error
// when no labelled frame has one (the wrong folder, or detect ran without
// --proposals).
ProposalRecallRun RunProposalRecall(const std::vector<std::filesystem::path>& roots, const std::string& split,
                                    const std::filesystem::path& proposals_dir, const ProposalRecallOptions& options,
                                    bool quiet = false);

}  // namespace org::eval
