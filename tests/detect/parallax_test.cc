#include "detect/parallax.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/ground_homography.h"
#include "core/ground_plane.h"
#include "detect/frame_pairing.h"
#include "tests/support/pinhole_rig.h"

namespace org::detect {
namespace {

// The test camera 0.6 m above the floor, pitched 20 degrees down.
struct Rig : testing::PinholeRig {
  Rig() : PinholeRig(0.6, 20.0 * M_PI / 180.0) {}
  // Parallax of a world point seen from t (tracked exactly into s).
  PointParallax Of(const Rigid3& odom_t, const Rigid3& odom_s, const Eigen::Vector3d& p) const {
    const Eigen::Vector2d x = See(odom_t, p), a = See(odom_s, p);
    TrackedPoint track{cv::Point2f(x.x(), x.y()), cv::Point2f(a.x(), a.y()), 0.04f, true};
    const Eigen::Matrix3d H = GroundHomographyFromOdometry(camera.K(), odom_t, odom_s, base_from_camera, ground);
    return ComputeParallax({track}, camera, H, TravelDirection(odom_t, odom_s), RotationHomography(odom_t, odom_s)).front();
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

// The parallax ratio is h / (c - h) whatever the point's depth, the
// baseline, the turn or the direction of travel: so the box's parallax
// height is the point's height above the floor, in metres, and a reflection
// (a mirror image below the floor) comes out below it.
TEST(Parallax, RatioGivesTheHeightAboveTheFloorAtAnyDepthAndBaseline) {
  const Rig rig;
  const double c = rig.ground.distance;
  ASSERT_NEAR(c, 0.6, 1e-9);
  struct Motion {
    Rigid3 t, s;
  };
  const std::vector<Motion> motions = {{PlanarPose(0.05, 0, 0), PlanarPose(0, 0, 0)},
                                       {PlanarPose(0.2, 0.01, 0), PlanarPose(0, 0, 0)},
                                       {PlanarPose(0.08, 0.02, 0.1), PlanarPose(0, 0, 0)},   // turning
                                       {PlanarPose(0, 0, 0), PlanarPose(0.1, 0, 0)}};       // backward
  for (const Motion& m : motions) {
    for (double depth : {1.2, 2.0, 3.5}) {
      for (double h : {0.02, 0.1, 0.25, -0.1}) {
        const PointParallax p = rig.Of(m.t, m.s, Eigen::Vector3d(depth, 0.2, h));
        ASSERT_TRUE(p.tracked);
        ASSERT_GT(p.ratio_weight, 0.f);
        // First order in the motion: off by about the baseline over the
        // depth (17% at 20 cm from 1.2 m); the tolerance is 1% per cm.
        const double tolerance = std::max(0.05, (m.t.translation - m.s.translation).norm());
        EXPECT_NEAR(ParallaxHeight(p.ratio, c), h, tolerance * std::abs(h) + 0.002)
            << "depth " << depth << " h " << h << " motion " << m.t.translation.transpose();
      }
      EXPECT_NEAR(rig.Of(m.t, m.s, Eigen::Vector3d(depth, 0.2, 0)).ratio, 0.0, 1e-4);  // the floor
    }
  }
  // Without the rotation (H_inf = I) a turn's own image motion dilutes the ratio.
  const Motion turn = motions[2];
  const Eigen::Vector3d p(2.0, 0.2, 0.1);
  const Eigen::Vector2d x = rig.See(turn.t, p), a = rig.See(turn.s, p);
  const TrackedPoint track{cv::Point2f(x.x(), x.y()), cv::Point2f(a.x(), a.y()), 0.04f, true};
  const Eigen::Matrix3d H = GroundHomographyFromOdometry(rig.camera.K(), turn.t, turn.s, rig.base_from_camera, rig.ground);
  const float no_rotation = ComputeParallax({track}, rig.camera, H, 1, Eigen::Matrix3d::Identity()).front().ratio;
  EXPECT_LT(ParallaxHeight(no_rotation, c), 0.5 * 0.1);
}

TEST(Parallax, BoxRatioIsTheWeightedLeastSquaresOne) {
  std::vector<PointParallax> points(3);
  points[0] = {cv::Point2f(2, 2), 1.f, 0.2f, 1.f, true, 0.5f, 4.f};
  points[1] = {cv::Point2f(4, 4), 3.f, -0.4f, 3.f, true, -0.25f, 1.f};
  points[2] = {cv::Point2f(5, 5), 9.f, 1.f, 100.f, false, 3.f, 0.f};  // lost: no weight
  const BoxGeometryIndex index(points, cv::Size(10, 10));
  EXPECT_NEAR(index.Of(cv::Rect(0, 0, 6, 6)).parallax_ratio, (4 * 0.5 - 0.25) / 5.0, 1e-6);
  EXPECT_EQ(index.Of(cv::Rect(6, 6, 4, 4)).parallax_ratio, 0.f);
  EXPECT_NEAR(ParallaxHeight(1.f, 0.3), 0.15, 1e-6);
  EXPECT_NEAR(ParallaxHeight(-10.f, 0.3), 0.3 * kMinParallaxRatio / (1 + kMinParallaxRatio), 1e-6);  // clipped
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
  const auto forward = ComputeParallax({track}, camera, Eigen::Matrix3d::Identity(), 1, Eigen::Matrix3d::Identity()).front();
  EXPECT_NEAR(forward.error, 5.0, 1e-5);
  EXPECT_NEAR(forward.angle, std::asin(-4.0 / 5.0), 1e-6);
  // fb is measured in pixels of a 1920-wide image: 0.25 working px at 640 px.
  EXPECT_NEAR(forward.fb_error, 0.25 * 1920.0 / 640.0, 1e-6);
  const auto backward = ComputeParallax({track}, camera, Eigen::Matrix3d::Identity(), -1, Eigen::Matrix3d::Identity()).front();
  EXPECT_NEAR(backward.angle, -std::asin(-4.0 / 5.0), 1e-6);
  const TrackedPoint lost{cv::Point2f(5, 5), cv::Point2f(0, 0), INFINITY, false};
  const auto l = ComputeParallax({lost}, camera, Eigen::Matrix3d::Identity(), 1, Eigen::Matrix3d::Identity()).front();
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
  const auto points = ComputeParallax(tracks, rig.camera, Eigen::Matrix3d::Identity(), 1, Eigen::Matrix3d::Identity());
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
    p.ratio = rng.uniform(-0.5f, 4.f);
    p.ratio_weight = p.tracked ? rng.uniform(0.f, 9.f) : 0.f;
  }
  const BoxGeometryIndex index(points, size);
  for (int k = 0; k < 200; ++k) {
    const cv::Rect box(rng.uniform(-5, 110), rng.uniform(-5, 80), rng.uniform(1, 60), rng.uniform(1, 60));
    const cv::Rect clipped = box & cv::Rect(cv::Point(0, 0), size);
    int n = 0, nt = 0;
    double err = 0, ang = 0, fb = 0, wr = 0, w = 0;
    for (const PointParallax& p : points) {
      const cv::Point q(static_cast<int>(std::lround(p.x.x)), static_cast<int>(std::lround(p.x.y)));
      if (!clipped.contains(q)) continue;
      ++n;
      fb += p.fb_error;
      if (p.tracked) ++nt, err += p.error, ang += p.angle, wr += p.ratio_weight * p.ratio, w += p.ratio_weight;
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
      EXPECT_NEAR(g.parallax_ratio, w > 0 ? wr / w : 0.0, 1e-4);
    }
  }
}

// The epipolar check: a point at any height stays on its epipolar line and
// is kept; a track pushed 5 px across the line is lost with a 2 px limit
// (its fb error becomes the lost one) and kept without the check.
TEST(Parallax, TracksOffTheirEpipolarLineAreLostWhenChecked) {
  const Rig rig;
  const Rigid3 s = PlanarPose(0, 0, 0), t = PlanarPose(0.1, 0.01, 0.03);
  const Eigen::Matrix3d H = GroundHomographyFromOdometry(rig.camera.K(), t, s, rig.base_from_camera, rig.ground);
  const Eigen::Matrix3d H_inf = rig.RotationHomography(t, s);
  ParallaxOptions checked;
  checked.max_epipolar_residual = 2.f;
  for (double h : {0.0, 0.15, -0.15}) {
    const Eigen::Vector3d p(2.0, 0.2, h);
    const Eigen::Vector2d x = rig.See(t, p), a = rig.See(s, p);
    const TrackedPoint on{cv::Point2f(x.x(), x.y()), cv::Point2f(a.x(), a.y()), 0.04f, true};
    EXPECT_TRUE(ComputeParallax({on}, rig.camera, H, 1, H_inf, checked).front().tracked) << "height " << h;
    // Across the line: perpendicular to v = H x - H_inf x.
    const Eigen::Vector2d v = ApplyHomography(H, x) - ApplyHomography(H_inf, x);
    const Eigen::Vector2d across = Eigen::Vector2d(-v.y(), v.x()).normalized() * 5.0;
    TrackedPoint off = on;
    off.a += cv::Point2f(static_cast<float>(across.x()), static_cast<float>(across.y()));
    const PointParallax lost = ComputeParallax({off}, rig.camera, H, 1, H_inf, checked).front();
    EXPECT_FALSE(lost.tracked) << "height " << h;
    EXPECT_EQ(lost.fb_error, checked.lost_fb_error);
    EXPECT_EQ(lost.ratio_weight, 0.f);
    EXPECT_TRUE(ComputeParallax({off}, rig.camera, H, 1, H_inf).front().tracked) << "height " << h;
  }
  ParallaxOptions bad;
  bad.max_epipolar_residual = -1.f;
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("max_epipolar_residual"), std::string::npos);
}

}  // namespace
}  // namespace org::detect
