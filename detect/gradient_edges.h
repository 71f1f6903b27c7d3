#pragma once

// The model-free edge detector (EdgeMethod::kGradient), the default stage 1.
//
// For each Gaussian scale sigma: the image (CIE Lab by default, scaled to about
// [0, 1] per channel, or RGB in [0, 1]) is smoothed, differentiated (Sobel), and at
// each pixel the channel with the largest gradient kept. The magnitude is
// scale-normalised, m_sigma = sqrt(2 pi) sigma |grad|, which makes a step
// edge of contrast c give m_sigma ~= c at every scale, and averaged over the
// scales: fine texture (floor grain, specular speckle) is strong only at the
// finest scale, object outlines at all of them. Strength = 1 - exp(-m / s0),
// orientation from the smoothed strength's second derivatives
// (ComputeEdgeOrientation), thinned by non-maximum suppression along the
// image gradient (doubled-angle mean over scales and the chosen channels,
// which keeps corners clean; the smoothed-strength orientation makes short
// spurs leave corners along the diagonal), weak edges zeroed. Optionally (EdgeAggregation::kFragments) each fragment between
// junctions is pulled towards its mean strength, which makes whole
// boundaries uniformly strong or weak, like a ucm.

#include <string>

#include "detect/edge_map.h"

namespace org::detect {

class GradientEdgeDetector : public EdgeDetector {
 public:
  explicit GradientEdgeDetector(GradientEdgeOptions options);
  EdgeMap Detect(const cv::Mat& bgr) const override;
  std::string Name() const override { return "gradient"; }

  // Before thinning: the [0, 1] strength of every pixel (for tests and
  // plots) and, optionally, the gradient normal (CV_32F, [0, pi)) from the
  // scale-summed structure tensor of the chosen channels, computed where the
  // strength exceeds normal_above (0 elsewhere; the default: everywhere).
  cv::Mat DenseStrength(const cv::Mat& bgr, cv::Mat* normal = nullptr, float normal_above = -1.f) const;

 private:
  GradientEdgeOptions options_;
};

}  // namespace org::detect
