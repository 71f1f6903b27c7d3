#include "detect/yaw_refinement.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/ground_homography.h"
#include "core/ground_plane.h"
#include "detect/parallax.h"
#include "detect/frame_pairing.h"
#include "tests/support/pinhole_rig.h"

namespace org::detect {
namespace {

// The test camera 0.4 m above the floor, pitched 15 degrees down.
struct Rig : testing::PinholeRig {
  Rig() : PinholeRig(0.4, 15.0 * M_PI / 180.0) {}
};

// Exact tracks (frame t -> frame s) of a scene: floor texture, obstacles up
// to 20 cm high and their reflections (mirror images below the floor), all in
// front of the robot.
std::vector<TrackedPoint> SceneTracks(const Rig& rig, const Rigid3& odom_t, const Rigid3& odom_s, int n,
                                      std::mt19937* rng) {
  std::uniform_real_distribution<double> ahead(1.0, 4.0), side(-1.0, 1.0), height(0.0, 0.2);
  std::vector<TrackedPoint> tracks;
  for (int i = 0; i < n; ++i) {
    const double h = i % 3 == 0 ? 0.0 : (i % 3 == 1 ? height(*rng) : -height(*rng));
    const Eigen::Vector3d p = odom_t * Eigen::Vector3d(ahead(*rng), side(*rng), h);
    const Eigen::Vector2d x = rig.See(odom_t, p), a = rig.See(odom_s, p);
    if (x.x() < 0 || x.x() >= 640 || x.y() < 0 || x.y() >= 480) continue;
    tracks.push_back({cv::Point2f(x.x(), x.y()), cv::Point2f(a.x(), a.y()), 0.1f, true});
  }
  return tracks;
}

// The correction that undoes a yaw error of the odometry's step is found
// whatever the points' heights, for straight, turning and backing-up steps.
TEST(YawRefinement, UndoesTheStepsYawErrorWhateverThePointsHeights) {
  const Rig rig;
  std::mt19937 rng(7);
  const Rigid3 s = PlanarPose(1.0, 0.5, 0.3);
  for (const Rigid3& step : {PlanarPose(0.05, 0, 0), PlanarPose(0.2, 0.01, 0.08), PlanarPose(-0.08, 0, -0.03)}) {
    const Rigid3 t = s * step;
    const std::vector<TrackedPoint> tracks = SceneTracks(rig, t, s, 900, &rng);
    for (double error : {-0.011, -0.004, 0.0, 0.007, 0.02}) {
      const Rigid3 reported = TurnStep(s, t, error);  // what the odometry says
      const YawRefinement r =
          RefineStepYaw(tracks, rig.camera, reported, s, rig.base_from_camera, rig.ground, YawRefinementOptions{});
      ASSERT_TRUE(r.applied) << "error " << error;
      EXPECT_NEAR(r.correction, -error, 2e-5) << "error " << error << ", step x " << step.translation.x();
      EXPECT_GE(r.points, 500);
      // The corrected pose is the true one.
      const Rigid3 corrected = TurnStep(s, reported, r.correction);
      EXPECT_NEAR(AngleBetween(corrected.rotation, t.rotation), 0.0, 2e-5);
      EXPECT_NEAR((corrected.translation - t.translation).norm(), 0.0, 1e-9);
    }
  }
}

// Mistracked points (a fifth of them, anywhere within 15 px) do not move
// the fit much: it is an L1 one.
TEST(YawRefinement, IsRobustToMistrackedPoints) {
  const Rig rig;
  std::mt19937 rng(11);
  const Rigid3 s = PlanarPose(0, 0, 0), t = PlanarPose(0.06, 0, 0.01);
  std::vector<TrackedPoint> tracks = SceneTracks(rig, t, s, 900, &rng);
  std::uniform_real_distribution<float> off(-15.f, 15.f);
  for (size_t i = 0; i < tracks.size(); i += 5) tracks[i].a += cv::Point2f(off(rng), off(rng));
  const Rigid3 reported = TurnStep(s, t, 0.01);
  const YawRefinement r =
      RefineStepYaw(tracks, rig.camera, reported, s, rig.base_from_camera, rig.ground, YawRefinementOptions{});
  ASSERT_TRUE(r.applied);
  EXPECT_NEAR(r.correction, -0.01, 5e-4);
}

// With the yaw refined, a 10 cm obstacle's parallax height comes back right
// although the odometry's yaw is 0.011 rad off; without, it does not.
TEST(YawRefinement, GivesBackTheParallaxHeightUnderAYawError) {
  const Rig rig;
  std::mt19937 rng(3);
  const Rigid3 s = PlanarPose(0, 0, 0), t = PlanarPose(0.05, 0, 0);
  const std::vector<TrackedPoint> tracks = SceneTracks(rig, t, s, 900, &rng);
  const Rigid3 reported = TurnStep(s, t, 0.011);
  const YawRefinement r =
      RefineStepYaw(tracks, rig.camera, reported, s, rig.base_from_camera, rig.ground, YawRefinementOptions{});
  ASSERT_TRUE(r.applied);
  const Eigen::Vector3d obstacle(2.0, 0.3, 0.1);
  const Eigen::Vector2d x = rig.See(t, obstacle), a = rig.See(s, obstacle);
  const TrackedPoint track{cv::Point2f(x.x(), x.y()), cv::Point2f(a.x(), a.y()), 0.1f, true};
  auto height = [&](const Rigid3& odom_t) {
    const Rigid3 motion = RelativeCameraMotion(odom_t, s, rig.base_from_camera);
    const Eigen::Matrix3d H = GroundHomography(rig.camera.K(), motion, rig.ground);
    const Eigen::Matrix3d H_inf = rig.camera.K() * motion.RotationMatrix() * rig.camera.K().inverse();
    const PointParallax p = ComputeParallax({track}, rig.camera, H, TravelDirection(odom_t, s), H_inf).front();
    return ParallaxHeight(p.ratio, rig.ground.distance);
  };
  EXPECT_NEAR(height(TurnStep(s, reported, r.correction)), 0.1, 0.005);
  EXPECT_GT(std::abs(height(reported) - 0.1), 0.05);
}

TEST(YawRefinement, NotAppliedWithTooFewPointsOrAnImplausibleFit) {
  const Rig rig;
  std::mt19937 rng(5);
  const Rigid3 s = PlanarPose(0, 0, 0), t = PlanarPose(0.05, 0, 0);
  std::vector<TrackedPoint> tracks = SceneTracks(rig, t, s, 900, &rng);
  YawRefinementOptions options;
  options.min_points = static_cast<int>(tracks.size()) + 1;
  YawRefinement r = RefineStepYaw(tracks, rig.camera, TurnStep(s, t, 0.01), s, rig.base_from_camera, rig.ground, options);
  EXPECT_FALSE(r.applied);
  EXPECT_EQ(r.correction, 0.0);
  // Points tracked badly (forward-backward error over the cap) do not vote.
  for (TrackedPoint& p : tracks) p.fb_error = 2.f;
  r = RefineStepYaw(tracks, rig.camera, TurnStep(s, t, 0.01), s, rig.base_from_camera, rig.ground, {});
  EXPECT_FALSE(r.applied);
  EXPECT_EQ(r.points, 0);
  // A yaw error beyond max_correction is refused rather than applied.
  for (TrackedPoint& p : tracks) p.fb_error = 0.1f;
  options = YawRefinementOptions{};
  options.max_correction = 0.005;
  r = RefineStepYaw(tracks, rig.camera, TurnStep(s, t, 0.01), s, rig.base_from_camera, rig.ground, options);
  EXPECT_FALSE(r.applied);
  EXPECT_EQ(r.correction, 0.0);
}

TEST(YawRefinement, OptionsCheckNamesTheBadField) {
  YawRefinementOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why));
  o.max_correction = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("max_correction"), std::string::npos);
}

}  // namespace
}  // namespace org::detect
