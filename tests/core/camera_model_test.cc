#include "core/camera_model.h"

#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "core/error.h"
#include "tests/support/test_dir.h"

namespace org {
namespace {

CameraModel Radtan() {
  CameraModel c;
  c.type = CameraModelType::kPinholeRadtan;
  c.width = 1920;
  c.height = 1080;
  c.fx = 1415.31;
  c.fy = 1416.2;
  c.cx = 986.48;
  c.cy = 543.15;
  c.distortion = {-0.28, 0.09, 0.0012, -0.0007, -0.012};
  return c;
}

CameraModel Equidistant() {
  CameraModel c;
  c.type = CameraModelType::kPinholeEquidistant;
  c.width = 1280;
  c.height = 800;
  c.fx = 460.5;
  c.fy = 461.2;
  c.cx = 640.3;
  c.cy = 398.7;
  c.distortion = {-0.012, 0.041, -0.038, 0.011};
  return c;
}

// Points in front of the camera that project into the image.
std::vector<Eigen::Vector3d> PointsInView(const CameraModel& cam, int n) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.02, 0.98), z(0.5, 8.0);
  std::vector<Eigen::Vector3d> points;
  while (static_cast<int>(points.size()) < n) {
    // Pick an undistorted direction inside the image's undistorted footprint.
    const Eigen::Vector3d ray = cam.Unproject(Eigen::Vector2d(u(rng) * cam.width, u(rng) * cam.height));
    points.push_back(ray * z(rng));
  }
  return points;
}

class CameraModelRoundTrip : public ::testing::TestWithParam<CameraModel> {};

TEST_P(CameraModelRoundTrip, ProjectUnprojectAndUndistortInvertEachOther) {
  const CameraModel cam = GetParam();
  ASSERT_TRUE(cam.HasDistortion());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(0, cam.width - 1), uy(0, cam.height - 1);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector2d pixel(ux(rng), uy(rng));
    const Eigen::Vector3d ray = cam.Unproject(pixel);
    EXPECT_DOUBLE_EQ(ray.z(), 1.0);
    EXPECT_THAT(cam.Project(ray * 3.7), EigenNear(pixel, 1e-9));
    const Eigen::Vector2d undistorted = cam.UndistortPixel(pixel);
    EXPECT_THAT(cam.DistortPixel(undistorted), EigenNear(pixel, 1e-9));
    // The distortion is real: corners move by pixels.
    if (i == 0) {
      EXPECT_GT((cam.UndistortPixel(Eigen::Vector2d(0, 0)) - Eigen::Vector2d(0, 0)).norm(), 5.0);
    }
  }
  for (const Eigen::Vector3d& p : PointsInView(cam, 200)) {
    const Eigen::Vector3d ray = cam.Unproject(cam.Project(p));
    EXPECT_THAT(ray, EigenNear(Eigen::Vector3d(p / p.z()), 1e-12));
  }
}

INSTANTIATE_TEST_SUITE_P(BothModels, CameraModelRoundTrip, ::testing::Values(Radtan(), Equidistant()),
                         [](const auto& info) { return info.index == 0 ? "Radtan" : "Equidistant"; });

std::vector<cv::Point3d> ToCv(const std::vector<Eigen::Vector3d>& points) {
  std::vector<cv::Point3d> out;
  for (const auto& p : points) out.emplace_back(p.x(), p.y(), p.z());
  return out;
}

cv::Mat CvK(const CameraModel& cam) {
  return (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
}

TEST(CameraModel, RadtanMatchesOpenCvProjectPoints) {
  const CameraModel cam = Radtan();
  const auto points = PointsInView(cam, 300);
  std::vector<cv::Point2d> expected;
  cv::projectPoints(ToCv(points), cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), CvK(cam), cam.distortion, expected);
  for (size_t i = 0; i < points.size(); ++i) {
    EXPECT_THAT(cam.Project(points[i]), EigenNear(Eigen::Vector2d(expected[i].x, expected[i].y), 1e-9));
  }
  // OpenCV's undistortPoints agrees with Unproject (to its iteration accuracy).
  std::vector<cv::Point2d> distorted = expected, normalized;
  cv::undistortPoints(distorted, normalized, CvK(cam), cam.distortion, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-14));
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d ray = cam.Unproject(Eigen::Vector2d(distorted[i].x, distorted[i].y));
    EXPECT_NEAR(ray.x(), normalized[i].x, 1e-6);
    EXPECT_NEAR(ray.y(), normalized[i].y, 1e-6);
  }
}

TEST(CameraModel, EquidistantMatchesOpenCvFisheye) {
  const CameraModel cam = Equidistant();
  const auto points = PointsInView(cam, 300);
  std::vector<cv::Point3d> object = ToCv(points);
  std::vector<cv::Point2d> expected;
  cv::fisheye::projectPoints(object, expected, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), CvK(cam), cam.distortion);
  for (size_t i = 0; i < points.size(); ++i) {
    EXPECT_THAT(cam.Project(points[i]), EigenNear(Eigen::Vector2d(expected[i].x, expected[i].y), 1e-9));
  }
}

TEST(CameraModel, WithoutDistortionIsAPinhole) {
  CameraModel cam = Radtan();
  cam.distortion.clear();
  EXPECT_FALSE(cam.HasDistortion());
  const Eigen::Vector3d p(0.3, -0.2, 2.0);
  const Eigen::Vector3d Kp = cam.K() * p;
  EXPECT_THAT(cam.Project(p), EigenNear(Eigen::Vector2d(Kp.head<2>() / Kp.z()), 1e-12));
  EXPECT_THAT(cam.UndistortPixel(Eigen::Vector2d(10, 20)), EigenNear(Eigen::Vector2d(10, 20), 1e-12));
}

TEST(CameraModel, ScaledKeepsPixelCentres) {
  const CameraModel cam = Radtan();
  const CameraModel half = cam.Scaled(0.5);
  EXPECT_EQ(half.width, 960);
  EXPECT_EQ(half.height, 540);
  const Eigen::Vector3d p(0.1, 0.05, 1.0);
  // A point's pixel scales about the image's outer corner (-0.5, -0.5).
  const Eigen::Vector2d full = cam.Project(p);
  EXPECT_THAT(half.Project(p), EigenNear(Eigen::Vector2d(0.5 * (full.array() + 0.5) - 0.5), 1e-9));
}

TEST(CameraModel, ValidateAndNames) {
  EXPECT_EQ(Radtan().Validate(), "");
  CameraModel bad = Radtan();
  bad.distortion = {0.1, 0.2, 0.3};
  EXPECT_THAT(bad.Validate(), ::testing::HasSubstr("4 or 5"));
  bad = Equidistant();
  bad.distortion = {0.1, 0.2, 0.3, 0.4, 0.5};
  EXPECT_THAT(bad.Validate(), ::testing::HasSubstr("4 distortion"));
  bad = Radtan();
  bad.fx = -1;
  EXPECT_NE(bad.Validate(), "");
  EXPECT_EQ(CameraModelTypeFromString(CameraModelTypeToString(CameraModelType::kPinholeEquidistant)),
            CameraModelType::kPinholeEquidistant);
  EXPECT_THROW(CameraModelTypeFromString("kannala-brandt"), Error);
}

}  // namespace
}  // namespace org
