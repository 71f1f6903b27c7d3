#pragma once

// ROC curves as a PNG, drawn with OpenCV (no plotting library needed):
// axes with "nice" ticks (1-2-5 steps) and labels, one polyline per curve
// (pixel FPR on x, pixel TPR on y, as the paper's Fig. 8-10), a marker at each
// curve's operating point, a legend with the operating point's numbers, and a
// dashed vertical line at the target FPR. The x range defaults to the largest
// FPR any curve reaches (detector maps are sparse: FPR stays far below 1).

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "eval/evaluation.h"

namespace org::eval {

struct RocSeries {
  std::string name;
  RocCurve curve;
  std::optional<size_t> operating_index;  // marked when set
  bool dashed = false;                    // e.g. a reference curve
  std::optional<cv::Scalar> color;        // BGR; default from a palette
};

struct RocPlotOptions {
  int width = 1000;          // px
  int height = 750;          // px
  double x_max = 0;          // FPR range [0, x_max]; 0 = automatic
  double y_min = 0;          // TPR range [y_min, 1]
  double target_fpr = 0.02;  // the dashed line (0 = none)
  std::string title = "Pixel ROC";
  std::string x_label = "pixel false positive rate (FPR)";
  std::string y_label = "pixel true positive rate (TPR)";
  bool Check(std::string* why) const;
};

// The plot as an 8-bit BGR image.
cv::Mat DrawRocPlot(const std::vector<RocSeries>& series, const RocPlotOptions& options = {});

// Tick positions in [lo, hi] at a 1-2-5 step giving about `target` ticks.
std::vector<double> NiceTicks(double lo, double hi, int target = 6);

}  // namespace org::eval
