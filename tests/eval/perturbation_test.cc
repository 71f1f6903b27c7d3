#include "eval/perturbation.h"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "detect/yaw_refinement.h"

namespace org::eval {
namespace {

TEST(Perturbation, OdometryNoiseIsDeterministicAndInBand) {
  PerturbationOptions options;
  options.odom_noise_translation = 0.10;
  options.odom_noise_translation_min = 0.05;
  options.odom_noise_rotation = 0.016;
  options.odom_noise_rotation_min = 0.011;
  const Rigid3 s = PlanarPose(1.0, 2.0, 0.3);
  const Rigid3 t = s * PlanarPose(0.2, 0.01, 0.02);  // a 20 cm step
  int positive = 0;
  for (uint64_t key = 0; key < 200; ++key) {
    const Rigid3 a = PerturbOdometry(s, t, options, key);
    const Rigid3 b = PerturbOdometry(s, t, options, key);
    EXPECT_EQ(a.translation, b.translation);
    const Rigid3 step = s.Inverse() * a, true_step = s.Inverse() * t;
    const double rel = step.translation.norm() / true_step.translation.norm() - 1.0;
    EXPECT_GE(std::abs(rel), 0.05 - 1e-12);
    EXPECT_LE(std::abs(rel), 0.10 + 1e-12);
    // Direction of the step is kept, only its length changes.
    EXPECT_NEAR(step.translation.normalized().dot(true_step.translation.normalized()), 1.0, 1e-12);
    const double yaw_error = YawOf(step.rotation) - YawOf(true_step.rotation);
    EXPECT_GE(std::abs(yaw_error), 0.011 - 1e-12);
    EXPECT_LE(std::abs(yaw_error), 0.016 + 1e-12);
    positive += rel > 0;
  }
  EXPECT_GT(positive, 60);   // both signs occur
  EXPECT_LT(positive, 140);
  options.seed = 2;
  EXPECT_NE(PerturbOdometry(s, t, options, 3).translation, PerturbOdometry(s, t, PerturbationOptions{}, 3).translation);
}

// The detector's yaw refinement models the error the way the perturbation
// makes it: turning the perturbed step back by e_r gives the true pose.
TEST(Perturbation, YawRefinementsTurnUndoesTheYawNoise) {
  PerturbationOptions options;
  options.odom_noise_rotation = 0.016;
  options.odom_noise_rotation_min = 0.011;
  const Rigid3 s = PlanarPose(1.0, 2.0, 0.3);
  const Rigid3 t = s * PlanarPose(0.2, 0.01, 0.02);
  for (uint64_t key = 0; key < 20; ++key) {
    const Rigid3 noisy = PerturbOdometry(s, t, options, key);
    const Rigid3 back = detect::TurnStep(s, noisy, -DrawOdometryNoise(options, key).yaw_offset);
    EXPECT_NEAR(AngleBetween(back.rotation, t.rotation), 0.0, 1e-12);
    EXPECT_NEAR((back.translation - t.translation).norm(), 0.0, 1e-12);
  }
}

TEST(Perturbation, NoNoiseIsIdentity) {
  const Rigid3 s = PlanarPose(0, 0, 0), t = PlanarPose(0.3, 0.1, 0.2);
  const Rigid3 p = PerturbOdometry(s, t, PerturbationOptions{}, 5);
  EXPECT_EQ(p.translation, t.translation);
}

TEST(Perturbation, KernelIsALineOfLengthK) {
  const cv::Mat horizontal = MotionBlurKernel(9, 0.0);
  ASSERT_EQ(horizontal.size(), cv::Size(9, 9));
  EXPECT_NEAR(cv::sum(horizontal)[0], 1.0, 1e-5);
  EXPECT_NEAR(cv::sum(horizontal.row(4))[0], 1.0, 1e-5);  // all weight on the middle row
  EXPECT_GT(horizontal.at<float>(4, 0), 0.f);
  EXPECT_GT(horizontal.at<float>(4, 8), 0.f);
  const cv::Mat vertical = MotionBlurKernel(9, M_PI / 2);
  EXPECT_NEAR(cv::sum(vertical.col(4))[0], 1.0, 1e-5);
  const cv::Mat diagonal = MotionBlurKernel(5, M_PI / 4);
  EXPECT_GT(diagonal.at<float>(1, 1), 0.1f);  // length k: the diagonal stops short of the corners
  EXPECT_NEAR(diagonal.at<float>(4, 0), 0.f, 1e-6);
  EXPECT_NEAR(diagonal.at<float>(0, 4), 0.f, 1e-6);
}

TEST(Perturbation, BlurSpreadsAnEdgeByK) {
  cv::Mat image = cv::Mat::zeros(40, 40, CV_8UC3);
  image.colRange(20, 40).setTo(cv::Scalar(200, 200, 200));
  PerturbationOptions options;
  options.motion_blur_kernel = 9;
  const cv::Mat a = ApplyMotionBlur(image, options, 11), b = ApplyMotionBlur(image, options, 11);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);  // deterministic
  // Seek a key whose direction is near horizontal: the edge spreads over ~k columns.
  for (uint64_t key = 0; key < 1000; ++key) {
    if (std::abs(std::cos(MotionBlurDirection(options, key))) < 0.99) continue;
    const cv::Mat blurred = ApplyMotionBlur(image, options, key);
    int ramp = 0;
    for (int x = 0; x < 40; ++x) {
      const int v = blurred.at<cv::Vec3b>(20, x)[0];
      ramp += v > 5 && v < 195;
    }
    EXPECT_GE(ramp, 6);
    EXPECT_LE(ramp, 9);
    return;
  }
  FAIL() << "no near-horizontal direction drawn";
}

TEST(Perturbation, CheckRejectsBadOptions) {
  std::string why;
  PerturbationOptions options;
  EXPECT_TRUE(options.Check(&why));
  EXPECT_EQ(options.Describe(), "none");
  options.odom_noise_translation_min = 0.2;
  options.odom_noise_translation = 0.1;
  EXPECT_FALSE(options.Check(&why));
  options = {};
  options.motion_blur_kernel = -3;
  EXPECT_FALSE(options.Check(&why));
}

}  // namespace
}  // namespace org::eval
