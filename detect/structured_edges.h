#pragma once

// Structured-forest edges (EdgeMethod::kStructuredForest) from a user's
// OpenCV-format model (cv::ximgproc::createStructuredEdgeDetection, e.g.
// opencv_extra's model.yml.gz). Like the authors' pipeline: the forest's
// edge probabilities, orientation from their second derivatives
// (ComputeEdgeOrientation), and the toolbox's non-maximum suppression
// (radius 2, no border suppression, margin 1), in [0, 1].

#include <string>

#include <opencv2/ximgproc/structured_edge_detection.hpp>

#include "detect/edge_map.h"

namespace org::detect {

class StructuredEdgeDetector : public EdgeDetector {
 public:
  // Throws org::Error naming `model_path` when the file is missing or not a model.
  explicit StructuredEdgeDetector(const std::string& model_path);
  EdgeMap Detect(const cv::Mat& bgr) const override;
  std::string Name() const override { return "structured-forest"; }

 private:
  std::string model_path_;
  cv::Ptr<cv::ximgproc::StructuredEdgeDetection> forest_;
};

}  // namespace org::detect
