#include "detect/triangle_filter.h"

#include <vector>

#include <opencv2/imgproc.hpp>

namespace org::detect {

cv::Mat TriangleSmooth(const cv::Mat& src, int radius, int border) {
  if (radius <= 0) return src;
  const float norm = static_cast<float>((radius + 1) * (radius + 1));
  std::vector<float> kernel(2 * radius + 1);
  for (int i = 0; i <= radius; ++i) kernel[i] = kernel[2 * radius - i] = (i + 1) / norm;
  cv::Mat dst;
  cv::sepFilter2D(src, dst, -1, kernel, kernel, cv::Point(-1, -1), 0, border);
  return dst;
}

}  // namespace org::detect
