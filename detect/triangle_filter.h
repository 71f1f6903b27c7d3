#pragma once

// Dollar's triangle filter (convTri) of integer radius r: the separable
// kernel (1, 2, .., r + 1, .., 2, 1) / (r + 1)^2 applied along x and y, on
// every channel; r = 0 returns the input. The edge orientation (edge_map.h)
// smooths with it, and the structured edge features
// (structured_edge_features.h) with OpenCV's border rule (reflect-101), so
// that they equal OpenCV's own.

#include <opencv2/core.hpp>

namespace org::detect {

cv::Mat TriangleSmooth(const cv::Mat& src, int radius, int border = cv::BORDER_REFLECT_101);

}  // namespace org::detect
