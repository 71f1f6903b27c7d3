#include "detect/plane_sweep.h"

#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace org::detect {
namespace {

// Smooth random texture (8-bit), 200 x 120.
cv::Mat Texture(uint64_t seed) {
  cv::Mat noise(120, 200, CV_32F);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 255.f);
  for (int y = 0; y < noise.rows; ++y) {
    for (int x = 0; x < noise.cols; ++x) noise.at<float>(y, x) = u(rng);
  }
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  cv::Mat out;
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  noise.convertTo(out, CV_8U);
  return out;
}

CameraModel Pinhole() {
  CameraModel c;
  c.width = 200;
  c.height = 120;
  c.fx = c.fy = 150;
  c.cx = 99.5;
  c.cy = 59.5;
  return c;
}

Eigen::Matrix3d Shift(double dx, double dy) {
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  H(0, 2) = dx;
  H(1, 2) = dy;
  return H;
}

// The planes' homographies here are shifts: the floor moves the texture by
// 3 px, a plane below it by 6 px, one above by 0 px. Frame t shows the
// left half as if below the floor, the right half as the floor, and the
// bottom rows untextured; the evidence must tell them apart.
TEST(PlaneSweep, TextureMovingAsIfBelowTheFloorGetsTheEvidence) {
  const CameraModel camera = Pinhole();
  const cv::Mat s = Texture(5);
  const std::vector<PlaneHomography> planes = {{-0.1, Shift(0, 6)}, {0.0, Shift(0, 3)}, {0.1, Shift(0, 0)}};
  cv::Mat t(s.size(), CV_8U);
  for (int y = 0; y < t.rows; ++y) {
    for (int x = 0; x < t.cols; ++x) {
      const int shift = x < t.cols / 2 ? 6 : 3;
      t.at<uchar>(y, x) = s.at<uchar>(std::min(s.rows - 1, y + shift), x);
    }
  }
  t.rowRange(90, 120).setTo(128);
  cv::Mat flat_s = s.clone();
  flat_s.rowRange(80, 120).setTo(128);
  PlaneSweepOptions options;
  const cv::Mat e = BelowFloorEvidence(t, flat_s, planes, camera, options);
  ASSERT_EQ(e.size(), t.size());
  ASSERT_EQ(e.type(), CV_32F);
  EXPECT_GT(cv::mean(e(cv::Rect(20, 20, 60, 40)))[0], 0.8);   // below the floor
  EXPECT_LT(cv::mean(e(cv::Rect(120, 20, 60, 40)))[0], 0.05);  // the floor
  EXPECT_LT(cv::mean(e(cv::Rect(20, 105, 160, 15)))[0], 0.05); // no texture: no evidence
  double lo = 0, hi = 0;
  cv::minMaxLoc(e, &lo, &hi);
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 1.0);
}

// With distortion the warp goes through the camera model: the identity
// homography gives the frame back, and a shift of the undistorted pixels is
// not a shift of the distorted ones.
TEST(PlaneSweep, WarpGoesThroughTheDistortion) {
  CameraModel camera = Pinhole();
  camera.distortion = {-0.2, 0.05, 0, 0, 0};
  ASSERT_TRUE(camera.HasDistortion());
  const cv::Mat s = Texture(6);
  cv::Mat s32;
  s.convertTo(s32, CV_32F);
  const cv::Mat same = WarpByPlane(s, Eigen::Matrix3d::Identity(), camera, s.size());
  EXPECT_LT(cv::norm(same(cv::Rect(5, 5, 190, 110)), s32(cv::Rect(5, 5, 190, 110)), cv::NORM_INF), 0.05 * 255);
  const cv::Mat through = WarpByPlane(s, Shift(4, 0), camera, s.size());
  const CameraModel pinhole = Pinhole();
  const cv::Mat direct = WarpByPlane(s, Shift(4, 0), pinhole, s.size());
  // The grid computed once for all the planes gives the same warp.
  EXPECT_TRUE(UndistortedGrid(pinhole, s.size()).empty());
  const cv::Mat grid = UndistortedGrid(camera, s.size());
  ASSERT_EQ(grid.type(), CV_32FC2);
  EXPECT_EQ(cv::norm(WarpByPlane(s, Shift(4, 0), camera, s.size(), grid), through, cv::NORM_INF), 0.0);
  // The centre moves about the same, the corners do not.
  const double centre = cv::mean(cv::abs(through(cv::Rect(90, 50, 20, 20)) - direct(cv::Rect(90, 50, 20, 20))))[0];
  const double corner = cv::mean(cv::abs(through(cv::Rect(2, 2, 30, 20)) - direct(cv::Rect(2, 2, 30, 20))))[0];
  EXPECT_LT(centre, 3.0);
  EXPECT_GT(corner, 3 * centre + 3.0) << "centre " << centre;
}

TEST(PlaneSweep, OptionsAreChecked) {
  std::string why;
  EXPECT_TRUE(PlaneSweepOptions().Check(&why)) << why;
  PlaneSweepOptions o;
  o.heights = {0.0, 0.1};
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("heights"), std::string::npos);
  o = PlaneSweepOptions();
  o.window = 4;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("window"), std::string::npos);
}

}  // namespace
}  // namespace org::detect
