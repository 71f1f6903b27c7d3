#include "sim/image_effects.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace org::sim {

cv::Mat LineKernel(int k, double theta) {
  ORG_CHECK(k >= 1 && k % 2 == 1) << "motion blur kernel size must be odd and >= 1, got " << k;
  cv::Mat kernel(k, k, CV_32F, cv::Scalar(0));
  const double c = std::cos(theta), s = std::sin(theta), half = 0.5 * (k - 1);
  double sum = 0;
  for (int y = 0; y < k; ++y) {
    for (int x = 0; x < k; ++x) {
      const double dx = x - half, dy = y - half;
      const double along = dx * c + dy * s, across = -dx * s + dy * c;
      if (std::abs(along) > half + 0.5) continue;
      const double w = std::max(0.0, 1.0 - std::abs(across));
      kernel.at<float>(y, x) = static_cast<float>(w);
      sum += w;
    }
  }
  kernel /= sum;
  return kernel;
}

cv::Mat MotionBlur(const cv::Mat& image, int k, double theta) {
  if (k <= 1) return image.clone();
  cv::Mat out;
  cv::filter2D(image, out, -1, LineKernel(k % 2 == 1 ? k : k + 1, theta), cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  return out;
}

}  // namespace org::sim
