#pragma once

// Where the instance detection rate comes from: at a variant's operating
// threshold t, ITPR per obstacle type and per size, and ITPR / MIFP / TPR
// over the frames that have a partner frame (scored with geometry) and over
// those that have none (`org eval`, issue 15).
//
// GT instances are those of evaluation.h: the 8-connected components of
// label > 1. Per instance:
//   type   the obstacle type (obstacle_types.h) of the label value most of
//          its pixels have (a component may join two touching obstacles;
//          ties go to the smaller value); "unknown" for a value the frame's
//          types do not list, and for every instance of a frame without types;
//   size   its pixel area in the label image, binned as miss_diagnosis.h
//          does: "<300", "300-1k", "1k-4k", ">=4k";
//   found  more than half of its pixels have P > t, i.e. v > t for v the
//          value at rank floor(n/2) (from 0) of its n map values sorted from
//          the top. v is kept per instance, so the breakdown is exact at any
//          threshold without keeping the maps: O(instances) memory.
// The paired / unpaired pools are MetricsAccumulators fed with the frame's
// own FrameMetrics (the ones the variant's pool got), so their ITPR, MIFP,
// TPR and FPR at threshold index i are exactly the evaluation's over those
// frames; and the per-type and per-size counts add up to the variant's ITPR.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "eval/evaluation.h"
#include "eval/obstacle_types.h"

namespace org::eval {

// ITPR over one group of instances (a type or a size bin).
struct InstanceGroup {
  std::string name;       // "bottle", ..., "unknown"; or "<300", ...
  long long instances = 0;
  long long found = 0;    // more than half of its pixels predicted
  double Itpr() const { return instances > 0 ? static_cast<double>(found) / instances : 0.0; }
};

// The metrics over one group of frames (with a partner, without one).
struct FrameGroup {
  std::string name;       // "paired" / "unpaired"
  size_t frames = 0;
  long long gt_instances = 0;
  RocPoint point;         // at the operating threshold
};

struct BreakdownSummary {
  double threshold = 0;
  size_t threshold_index = 0;
  bool has_types = false;              // some frame came with obstacle types
  std::vector<InstanceGroup> by_type;  // by name, "unknown" last; empty without types
  std::vector<InstanceGroup> by_size;  // the four size bins, every bin listed
  FrameGroup paired, unpaired;
  // {"by_type": [{type, instances, found, itpr}]? (only with types),
  //  "by_size": [{size, instances, found, itpr}],
  //  "paired"/"unpaired": {frames, gt_instances, itpr, mifp, tpr, fpr}}
  nlohmann::json ToJson() const;
  // Three small tables: by type (with types), by size, paired / unpaired.
  std::string Table() const;
};

class InstanceBreakdown {
 public:
  explicit InstanceBreakdown(const EvaluationOptions& options = {});
  // One frame: its map and label (as for MetricsAccumulator::AddFrame), the
  // obstacle types of its label values (nullptr: none known), whether it has
  // a partner frame, and its MeasureFrame(map, label, options) measurement.
  void AddFrame(const cv::Mat& map, const cv::Mat& label, const LabelTypes* types, bool paired,
                const FrameMetrics& metrics);
  // The same, measuring the frame itself.
  void AddFrame(const cv::Mat& map, const cv::Mat& label, const LabelTypes* types, bool paired);
  // The breakdown at threshold t_i, i = threshold_index (a variant's
  // operating_index). Throws org::Error when i is out of range.
  BreakdownSummary Finish(size_t threshold_index) const;
  size_t frames() const { return paired_.frames() + unpaired_.frames(); }

 private:
  struct Instance {
    float decisive = 0;  // found at t iff decisive > t (see above)
    int area_px = 0;
    int type = -1;       // index into type_names_; -1 = unknown
  };
  int TypeIndex(const std::string& name);

  EvaluationOptions options_;
  std::vector<double> thresholds_;
  std::vector<Instance> instances_;
  std::vector<std::string> type_names_;
  bool has_types_ = false;
  MetricsAccumulator paired_, unpaired_;
};

// The label value most pixels of each GT component have (index 0 unused;
// ties to the smaller value), for components `ids` (CV_32S, 0 = none) of `n`
// labels, as cv::connectedComponents numbers them over `label` (CV_8U).
std::vector<int> MajorityLabels(const cv::Mat& label, const cv::Mat& ids, int n);

}  // namespace org::eval
