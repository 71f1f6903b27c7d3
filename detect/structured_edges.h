#pragma once

// Structured-forest edges (EdgeMethod::kStructuredForest), the detector's
// learned first stage: a forest of `org train edges` (or any OpenCV-format
// structured edge model) gives dense edge probabilities
// (StructuredEdgeForest::PredictDense, or OpenCV's
// cv::ximgproc::StructuredEdgeDetection reading the same file); like the
// authors' pipeline, the orientation comes from their second derivatives
// (ComputeEdgeOrientation) and the toolbox's non-maximum suppression
// (radius 2, margin 1) thins them, in [0, 1].

#include <string>

#include <opencv2/ximgproc/structured_edge_detection.hpp>

#include "detect/edge_map.h"
#include "detect/structured_edge_forest.h"

namespace org::detect {

class StructuredEdgeDetector : public EdgeDetector {
 public:
  // Throws org::Error naming `model_path` when the file is missing or not a model.
  explicit StructuredEdgeDetector(const std::string& model_path, bool use_opencv = false);
  EdgeMap Detect(const cv::Mat& bgr) const override;
  std::string Name() const override { return "structured-forest"; }
  const StructuredEdgeForest& forest() const { return forest_; }

 private:
  std::string model_path_;
  StructuredEdgeForest forest_;
  cv::Ptr<cv::ximgproc::StructuredEdgeDetection> opencv_;  // set when use_opencv
};

}  // namespace org::detect
