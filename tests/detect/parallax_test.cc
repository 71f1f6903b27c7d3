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

// The tracker's start: a floor point's prediction is where it is seen in s;
// a point above the horizon (a wall far ahead) starts where it is.
TEST(Parallax, FloorPredictionsForTheTrackerStart) {
  const Rig rig;
  const Rigid3 odom_s;                                                       // identity
  const Rigid3 odom_t(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.2, 0, 0));  // 20 cm ahead
  const Eigen::Vector3d floor_point(1.8, 0.3, 0.0);
  const Eigen::Vector2d x = rig.See(odom_t, floor_point), a = rig.See(odom_s, floor_point);
  const cv::Point2f sky(320.f, 10.f);  // 20 deg pitch: the horizon is ~182 px above the centre
  const Eigen::Matrix3d H = GroundHomographyFromOdometry(rig.camera.K(), odom_t, odom_s, rig.base_from_camera, rig.ground);
  const std::vector<cv::Point2f> starts = FloorPredictions({cv::Point2f(x.x(), x.y()), sky}, rig.camera, H, rig.ground,
                                                           cv::Size(640, 480));
  ASSERT_EQ(starts.size(), 2u);
  EXPECT_NEAR(starts[0].x, a.x(), 1e-3);
  EXPECT_NEAR(starts[0].y, a.y(), 1e-3);
  EXPECT_GT(std::hypot(a.x() - x.x(), a.y() - x.y()), 5.0);  // the motion is not trivial
  EXPECT_EQ(starts[1], sky);
}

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
  // fb is measured in pixels of a 1920-wide image: 0.25 working px at 640 px.
  EXPECT_NEAR(forward.fb_error, 0.25 * 1920.0 / 640.0, 1e-6);
  const auto backward = ComputeParallax({track}, camera, Eigen::Matrix3d::Identity(), -1).front();
  EXPECT_NEAR(backward.angle, -std::asin(-4.0 / 5.0), 1e-6);
  const TrackedPoint lost{cv::Point2f(5, 5), cv::Point2f(0, 0), INFINITY, false};
  const auto l = ComputeParallax({lost}, camera, Eigen::Matrix3d::Identity(), 1).front();
  EXPECT_FALSE(l.tracked);
  EXPECT_EQ(l.fb_error, ParallaxOptions().lost_fb_error);
}

// tau_gc = 0.1 must be reachable: a box whose points were all lost by the
// tracker, or whose points drift by ~34 working px at 640 px, goes to AR.
TEST(Parallax, LostOrDriftingBoxesFallBelowTheRoutingCut) {
  const Rig rig;
  std::vector<TrackedPoint> tracks;
  for (int i = 0; i < 4; ++i) tracks.push_back({cv::Point2f(10.f + i, 10.f), cv::Point2f(0, 0), INFINITY, false});
  for (int i = 0; i < 4; ++i) tracks.push_back({cv::Point2f(100.f + i, 100.f), cv::Point2f(100.f + i, 100.f), 34.f, true});
  for (int i = 0; i < 4; ++i) tracks.push_back({cv::Point2f(200.f + i, 200.f), cv::Point2f(200.f + i, 200.f), 0.3f, true});
  const auto points = ComputeParallax(tracks, rig.camera, Eigen::Matrix3d::Identity(), 1);
  const BoxGeometryIndex index(points, cv::Size(640, 480));
  EXPECT_LT(index.Of(cv::Rect(5, 5, 20, 10)).confidence, 0.1f);
  EXPECT_LT(index.Of(cv::Rect(95, 95, 20, 10)).confidence, 0.1f);
  EXPECT_GT(index.Of(cv::Rect(195, 195, 20, 10)).confidence, 0.5f);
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

namespace org::detect {
namespace {

TEST(Parallax, BoxGeometrySameAsBruteForceOnRandomBoxes) {
  cv::RNG rng(3);
  const cv::Size size(120, 90);
  std::vector<PointParallax> points(800);
  for (PointParallax& p : points) {
    p.x = cv::Point2f(rng.uniform(-2.f, 122.f), rng.uniform(-2.f, 92.f));
    p.error = rng.uniform(0.f, 5.f);
    p.angle = rng.uniform(-1.5f, 1.5f);
    p.fb_error = rng.uniform(0.f, 3.f);
    p.tracked = rng.uniform(0, 4) != 0;
  }
  const BoxGeometryIndex index(points, size);
  for (int k = 0; k < 200; ++k) {
    const cv::Rect box(rng.uniform(-5, 110), rng.uniform(-5, 80), rng.uniform(1, 60), rng.uniform(1, 60));
    const cv::Rect clipped = box & cv::Rect(cv::Point(0, 0), size);
    int n = 0, nt = 0;
    double err = 0, ang = 0, fb = 0;
    for (const PointParallax& p : points) {
      const cv::Point q(static_cast<int>(std::lround(p.x.x)), static_cast<int>(std::lround(p.x.y)));
      if (!clipped.contains(q)) continue;
      ++n;
      fb += p.fb_error;
      if (p.tracked) ++nt, err += p.error, ang += p.angle;
    }
    const BoxGeometry g = index.Of(box);
    ASSERT_EQ(g.num_points, n) << box;
    ASSERT_EQ(g.num_tracked, nt) << box;
    if (n > 0) {
      EXPECT_NEAR(g.mean_fb_error, fb / n, 1e-5);
    }
    if (nt > 0) {
      EXPECT_NEAR(g.homography_error, err / nt, 1e-5);
      EXPECT_NEAR(g.deviation_angle, ang / nt, 1e-5);
    }
  }
}

}  // namespace
}  // namespace org::detect
