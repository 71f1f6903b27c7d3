#pragma once

// The paper's evaluation metrics (Xue et al. 2023, sec. 4; reference_notes,
// "Evaluation as the authors run it"), computed exactly and efficiently.
//
// Inputs per test frame: a probability map P in [0, 1] and the label image L
// (0 unlabelled, 1 floor, >= 2 obstacle). For each threshold t_i = 0.005 i,
// i = 0..200, the prediction is P > t_i.
//
//   pixel TPR(t) = sum_frames TP / sum_frames #(L >= 2)       (pooled)
//   pixel FPR(t) = sum_frames FP / sum_frames #(L == 1)
//   instances: predicted pixels with L == 0 are dropped; the GT obstacles are
//     the 8-connected components of L > 1; the predicted instances the
//     8-connected blobs of the remaining prediction.
//   ITPR(t) = #(GT components with > 50% of their pixels predicted) / #GT components
//   MIFP(t) = #(blobs with < 50% of their pixels on GT obstacles) / #frames
//   operating point: the threshold whose FPR is nearest 2% (first on ties).
//
// Efficiency: each pixel is binned once by the number of thresholds it
// exceeds, so TP/FP for all 201 thresholds come from two cumulative
// histograms. Instances are exact for every threshold too: the predictions
// are nested (P > t_i shrinks as i grows), so the pixels are added bucket by
// bucket from the highest threshold down into a union-find over 8-neighbours
// that keeps, per blob, its size and its pixels on GT; the number of false
// blobs and of detected GT components is updated at each union. One pass per
// frame: O(pixels * alpha) for all thresholds.
//
// MifpRule::kAuthorsCode reproduces the released MATLAB evaluation
// (evaluation_ROC.m): there the per-blob share is formed from a column-wise
// sum (a 1 x W vector) and tested with `if vector < 0.5`, which is true only
// when every column's share is below 0.5. So a blob counts as false unless
// one single image column holds at least half of its pixels on GT — nearly
// every blob is false, which inflates the published MIFP. That rule needs
// per-column counts, so it is computed per threshold with connected
// components (skipping thresholds whose prediction did not change).

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace org::eval {

enum class MifpRule {
  kPaper,       // a blob is false when < 50% of it lies on GT obstacles
  kAuthorsCode  // the released code's behaviour (see above)
};
std::string MifpRuleToString(MifpRule rule);   // "paper" / "authors"
MifpRule MifpRuleFromString(const std::string& name);  // throws UsageError

struct EvaluationOptions {
  // Thresholds t_i = threshold_step * i, i = 0 .. num_thresholds - 1.
  int num_thresholds = 201;     // the paper's 0, 0.005, ..., 1
  double threshold_step = 0.005;
  // FPR of the operating point (the paper's tables: 2%).
  double target_fpr = 0.02;
  MifpRule mifp_rule = MifpRule::kPaper;
  bool Check(std::string* why) const;
  std::vector<double> Thresholds() const;
};

// One row of a ROC curve (the authors' CSV columns).
struct RocPoint {
  double threshold = 0;
  double tpr = 0;   // pixel true positive rate
  double fpr = 0;   // pixel false positive rate
  double itpr = 0;  // instance true positive (detection) rate
  double mifp = 0;  // mean false instances per frame
};

struct RocCurve {
  std::vector<RocPoint> points;  // by increasing threshold
  size_t frames = 0;
  long long obstacle_pixels = 0;  // label >= 2, pooled
  long long floor_pixels = 0;     // label 1, pooled
  long long gt_instances = 0;     // 8-connected components of label > 1
};

// Per-frame instance counts for every threshold (exposed for tests).
struct FrameInstanceCounts {
  std::vector<int> detected_gt;      // GT components > 50% covered, per threshold
  std::vector<int> false_instances;  // per threshold
  int gt_instances = 0;
};

// Instance counts of one frame under `options.mifp_rule`. map: CV_32F (or
// CV_64F, CV_16U scaled by 1/65535, CV_8U by 1/255); label: CV_8U, same size.
FrameInstanceCounts CountInstances(const cv::Mat& map, const cv::Mat& label,
                                   const EvaluationOptions& options);
// The same by the straightforward method: connected components per
// threshold (the reference for tests of the union-find, and the route of the
// authors' rule).
FrameInstanceCounts CountInstancesPerThreshold(const cv::Mat& map, const cv::Mat& label,
                                               const EvaluationOptions& options);

// One frame's share of the pooled metrics, for every threshold t_i.
struct FrameMetrics {
  std::vector<long long> tp, fp;        // obstacle / floor pixels with P > t_i
  long long obstacle_pixels = 0;        // label >= 2
  long long floor_pixels = 0;           // label 1
  FrameInstanceCounts instances;
};

// The frame's share (same inputs as CountInstances).
FrameMetrics MeasureFrame(const cv::Mat& map, const cv::Mat& label, const EvaluationOptions& options);

// Pools the metrics over test frames (add them in any order). AddFrame(map,
// label) is Add(MeasureFrame(map, label, options())); Add lets one frame's
// measurement go to several pools (all frames, and a subset of them).
class MetricsAccumulator {
 public:
  explicit MetricsAccumulator(const EvaluationOptions& options = {});
  void AddFrame(const cv::Mat& map, const cv::Mat& label);
  // `frame` must come from MeasureFrame with this accumulator's options.
  void Add(const FrameMetrics& frame);
  RocCurve Curve() const;
  size_t frames() const { return frames_; }
  const EvaluationOptions& options() const { return options_; }

 private:
  EvaluationOptions options_;
  std::vector<double> thresholds_;
  std::vector<long long> tp_, fp_, detected_, false_instances_;
  long long obstacle_pixels_ = 0, floor_pixels_ = 0, gt_instances_ = 0;
  size_t frames_ = 0;
};

// The map as CV_32F in [0, 1] (see CountInstances for accepted types).
cv::Mat MapAsFloat(const cv::Mat& map);

// The row whose FPR is nearest `target_fpr` (first on ties, as the authors'
// min(abs(FPR - 0.02))). Throws org::Error on an empty curve.
RocPoint OperatingPoint(const RocCurve& curve, double target_fpr = 0.02);
size_t OperatingPointIndex(const RocCurve& curve, double target_fpr = 0.02);

// The authors' CSV: header "thresh,TPR,FPR,ITPR_IDR,MIFP_IFP", one row per
// threshold. Read throws FormatError naming the file and line.
std::string RocCurveToCsv(const RocCurve& curve);
void WriteRocCsv(const std::filesystem::path& path, const RocCurve& curve);
RocCurve ReadRocCsv(const std::filesystem::path& path);

}  // namespace org::eval
