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
  // `gain`: the dense probabilities are multiplied by it (then clipped to
  // [0, 1] after thinning), so that the proposals' absolute edge thresholds
  // (ProposalOptions::edge_min_mag, cluster_min_mag) see strengths in the
  // range they were set for.
  // `fragment_weight` > 0: BlendWithFragmentMeans (edge_fragments.h) on the thin edges.
  explicit StructuredEdgeDetector(const std::string& model_path, bool use_opencv = false, float gain = 1.f,
                                  float fragment_weight = 0.f);
  EdgeMap Detect(const cv::Mat& bgr) const override;
  std::string Name() const override { return "structured-forest"; }
  const StructuredEdgeForest& forest() const { return forest_; }

 private:
  std::string model_path_;
  float gain_ = 1.f;
  float fragment_weight_ = 0.f;
  StructuredEdgeForest forest_;
  cv::Ptr<cv::ximgproc::StructuredEdgeDetection> opencv_;  // set when use_opencv
};

}  // namespace org::detect
