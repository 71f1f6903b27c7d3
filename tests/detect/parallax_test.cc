#include "detect/parallax.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/ground_homography.h"
#include "core/ground_plane.h"
#include "detect/frame_pairing.h"
#include "sim/rig.h"

namespace org::detect {
namespace {

// A 640x480 pinhole 0.6 m above the floor, pitched 20 degrees down.
struct Rig {
  CameraModel camera;
  Rigid3 base_from_camera = sim::BaseFromCamera(0.6, 20.0 * M_PI / 180.0, 0.0);
  GroundPlane ground;
  Rig() {
    camera.width = 640;
    camera.height = 480;
    camera.fx = camera.fy = 500;
    camera.cx = 319.5;
    camera.cy = 239.5;
    ground = GroundPlaneFromExtrinsics(base_from_camera);
  }
  Eigen::Vector2d See(const Rigid3& odom_from_base, const Eigen::Vector3d& p_in_odom) const {
    return camera.Project((odom_from_base * base_from_camera).Inverse() * p_in_odom);
  }
  // Parallax of a world point seen from t (tracked exactly into s).
  PointParallax Of(const Rigid3& odom_t, const Rigid3& odom_s, const Eigen::Vector3d& p) const {
    const Eigen::Vector2d x = See(odom_t, p), a = See(odom_s, p);
    TrackedPoint track{cv::Point2f(x.x(), x.y()), cv::Point2f(a.x(), a.y()), 0.04f, true};
    const Eigen::Matrix3d H = GroundHomographyFromOdometry(camera.K(), odom_t, odom_s, base_from_camera, ground);
    return ComputeParallax({track}, camera, H, TravelDirection(odom_t, odom_s)).front();
  }
};

TEST(Parallax, FloorPointsHaveZeroHomographyErrorWithExactOdometry) {
  const Rig rig;
  const Rigid3 s = PlanarPose(0, 0, 0), t = PlanarPose(0.1, 0.02, 0.05);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(2, 0.1, 0), Eigen::Vector3d(1.5, -0.4, 0),
                                   Eigen::Vector3d(3, 0.6, 0)}) {
    EXPECT_NEAR(rig.Of(t, s, p).error, 0.0, 1e-3);
  }
}

TEST(Parallax, AboveTheFloorIsNegativeBelowIsPositiveMovingForward) {
  const Rig rig;
  const Rigid3 s = PlanarPose(0, 0, 0), t = PlanarPose(0.1, 0, 0);
  const PointParallax above = rig.Of(t, s, Eigen::Vector3d(2, 0.1, 0.1));
  const PointParallax below = rig.Of(t, s, Eigen::Vector3d(2, 0.1, -0.1));  // a reflection
  EXPECT_GT(above.error, 0.5);
  EXPECT_GT(below.error, 0.5);
  EXPECT_LT(above.angle, -0.5);
  EXPECT_GT(below.angle, 0.5);
}

TEST(Parallax, SignIsKeptMovingBackward) {
  const Rig rig;
  const Rigid3 s = PlanarPose(0.1, 0, 0), t = PlanarPose(0, 0, 0);
  EXPECT_EQ(TravelDirection(t, s), -1);
  EXPECT_LT(rig.Of(t, s, Eigen::Vector3d(2, 0.1, 0.1)).angle, -0.5);
  EXPECT_GT(rig.Of(t, s, Eigen::Vector3d(2, 0.1, -0.1)).angle, 0.5);
}

TEST(Parallax, ConstructedFlowGivesExactErrorAndAngle) {
  const Rig rig;
  CameraModel camera = rig.camera;
  const TrackedPoint track{cv::Point2f(100, 100), cv::Point2f(103, 96), 0.25f, true};
  const auto forward = ComputeParallax({track}, camera, Eigen::Matrix3d::Identity(), 1).front();
  EXPECT_NEAR(forward.error, 5.0, 1e-5);
  EXPECT_NEAR(forward.angle, std::asin(-4.0 / 5.0), 1e-6);
  EXPECT_NEAR(forward.fb_error, 0.25, 1e-6);
  const auto backward = ComputeParallax({track}, camera, Eigen::Matrix3d::Identity(), -1).front();
  EXPECT_NEAR(backward.angle, -std::asin(-4.0 / 5.0), 1e-6);
  const TrackedPoint lost{cv::Point2f(5, 5), cv::Point2f(0, 0), INFINITY, false};
  const auto l = ComputeParallax({lost}, camera, Eigen::Matrix3d::Identity(), 1).front();
  EXPECT_FALSE(l.tracked);
  EXPECT_EQ(l.fb_error, ParallaxOptions().lost_fb_error);
}

TEST(Parallax, BoxMeansAndConfidence) {
  std::vector<PointParallax> points(3);
  points[0] = {cv::Point2f(2, 2), 1.f, 0.2f, 1.f, true};
  points[1] = {cv::Point2f(4, 4), 3.f, -0.4f, 3.f, true};
  points[2] = {cv::Point2f(8, 8), 9.f, 1.f, 100.f, false};
  const BoxGeometryIndex index(points, cv::Size(10, 10));
  const BoxGeometry g = index.Of(cv::Rect(0, 0, 6, 6));
  EXPECT_EQ(g.num_points, 2);
  EXPECT_EQ(g.num_tracked, 2);
  EXPECT_NEAR(g.homography_error, 2.0, 1e-6);
  EXPECT_NEAR(g.deviation_angle, -0.1, 1e-6);
  EXPECT_NEAR(g.confidence, 1.0 / std::sqrt(2.0), 1e-6);
  const BoxGeometry lost = index.Of(cv::Rect(7, 7, 3, 3));
  EXPECT_EQ(lost.num_points, 1);
  EXPECT_FALSE(lost.valid());
  EXPECT_NEAR(lost.confidence, 0.1, 1e-6);
  EXPECT_FALSE(index.Of(cv::Rect(0, 6, 3, 3)).valid());
}

}  // namespace
}  // namespace org::detect
