#pragma once

// Image degradations applied after rendering, for the robustness tests of
// the paper (section 5.5): motion blur with a k x k line kernel.
//
// The kernel is a line through the centre of a k x k grid at angle theta,
// drawn with anti-aliased weights (each cell weighted by max(0, 1 - its
// distance to the line) along the segment) and normalised to sum 1; the
// image is convolved with it (borders reflected). Labels stay as rendered.

#include <opencv2/core.hpp>

namespace org::sim {

// The normalised k x k (k odd >= 1) line kernel at angle theta (rad), CV_32F.
cv::Mat LineKernel(int k, double theta);
// Blurs an 8-bit image with LineKernel(k, theta); k <= 1 returns a copy.
cv::Mat MotionBlur(const cv::Mat& image, int k, double theta);

}  // namespace org::sim
