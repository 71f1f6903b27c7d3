#include "sim/image_effects.h"

#include <cmath>

#include <gtest/gtest.h>

namespace org::sim {
namespace {

TEST(MotionBlur, KernelIsNormalisedLineInTheGivenDirection) {
  const cv::Mat k = LineKernel(7, 0.0);
  EXPECT_NEAR(cv::sum(k)[0], 1.0, 1e-6);
  // Horizontal: all weight on the middle row.
  EXPECT_NEAR(cv::sum(k.row(3))[0], 1.0, 1e-6);
  const cv::Mat v = LineKernel(7, M_PI / 2);
  EXPECT_NEAR(cv::sum(v.col(3))[0], 1.0, 1e-6);
}

TEST(MotionBlur, BlursAlongTheLineOnly) {
  cv::Mat img(21, 21, CV_8UC3, cv::Scalar(0, 0, 0));
  img.at<cv::Vec3b>(10, 10) = cv::Vec3b(210, 210, 210);
  const cv::Mat out = MotionBlur(img, 7, 0.0);
  EXPECT_NEAR(out.at<cv::Vec3b>(10, 13)[0], 30, 1);  // 210 / 7
  EXPECT_EQ(out.at<cv::Vec3b>(12, 10)[0], 0);
  EXPECT_EQ(cv::norm(MotionBlur(img, 1, 0.3), img, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace org::sim
