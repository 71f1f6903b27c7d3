#include "calib/planar_hand_eye.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/calib/rig_synthetic.h"

namespace org::calib {
namespace {

using testing::DriveOptions;
using testing::kDeg;
using testing::SimulateDrive;
using testing::SyntheticRig;

TEST(MountAngles, RoundTrip) {
  const MountAngles a{0.3, 0.2, -0.1};
  const MountAngles b = MountAnglesOf(BaseFromCameraRotation(a));
  EXPECT_NEAR(a.yaw, b.yaw, 1e-12);
  EXPECT_NEAR(a.pitch, b.pitch, 1e-12);
  EXPECT_NEAR(a.roll, b.roll, 1e-12);
  // Zero angles: camera z along base x, image y down.
  const Eigen::Matrix3d r = BaseFromCameraRotation({});
  EXPECT_NEAR((r * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(), 0, 1e-12);
  EXPECT_NEAR((r * Eigen::Vector3d::UnitY() + Eigen::Vector3d::UnitZ()).norm(), 0, 1e-12);
  // Positive pitch looks down.
  EXPECT_LT((BaseFromCameraRotation({0, 0.2, 0}) * Eigen::Vector3d::UnitZ()).z(), 0);
}

TEST(PlanarHandEye, ExactMotionGivesExactAnswer) {
  SyntheticRig rig;
  DriveOptions o;
  o.frames = 150;
  o.pixel_noise = 0;
  o.wheel_noise_rel = 0;
  o.wheel_noise_abs = 0;
  const auto drive = SimulateDrive(rig, o);
  const MotionPairSelection sel = SelectMotionPairs(drive.frames, MotionPairOptions{});
  ASSERT_GT(sel.pairs.size(), 20u) << sel.Summary(drive.frames.size());
  const PlanarHandEyeResult r = SolvePlanarHandEye(sel.pairs, rig.translation.z(), PlanarHandEyeOptions{});
  const MountAngles a = MountAnglesOf(r.base_from_camera.RotationMatrix());
  EXPECT_NEAR(a.yaw, rig.angles.yaw, 1e-4);
  EXPECT_NEAR(a.pitch, rig.angles.pitch, 1e-4);
  EXPECT_NEAR(a.roll, rig.angles.roll, 1e-4);
  EXPECT_LT((r.base_from_camera.translation - rig.translation).norm(), 1e-4);
}

TEST(PlanarHandEye, NoisyOdometryCloseEnoughToRefine) {
  SyntheticRig rig;
  const auto drive = SimulateDrive(rig, DriveOptions{});
  const MotionPairSelection sel = SelectMotionPairs(drive.frames, MotionPairOptions{});
  const PlanarHandEyeResult r = SolvePlanarHandEye(sel.pairs, rig.translation.z(), PlanarHandEyeOptions{});
  const MountAngles a = MountAnglesOf(r.base_from_camera.RotationMatrix());
  EXPECT_NEAR(a.yaw, rig.angles.yaw, 1.0 * kDeg);
  EXPECT_NEAR(a.pitch, rig.angles.pitch, 0.5 * kDeg);
  EXPECT_NEAR(a.roll, rig.angles.roll, 0.5 * kDeg);
  EXPECT_LT((r.base_from_camera.translation.head<2>() - rig.translation.head<2>()).norm(), 0.03);
  EXPECT_GT(r.num_inliers, static_cast<int>(sel.pairs.size() * 0.7));
}

TEST(PlanarHandEye, WheelParametersFromExactWheelAngles) {
  SyntheticRig rig;
  DriveOptions o;
  o.frames = 200;
  o.pixel_noise = 0;
  o.wheel_noise_rel = 0;
  o.wheel_noise_abs = 0;
  o.record_wheels = true;
  o.odometry_wheels = WheelOdometryParams{};  // odometry file from nominal constants
  const auto drive = SimulateDrive(rig, o);
  const MotionPairSelection sel = SelectMotionPairs(drive.frames, MotionPairOptions{});
  const PlanarHandEyeResult r = SolvePlanarHandEye(sel.pairs, rig.translation.z(), PlanarHandEyeOptions{});
  ASSERT_TRUE(r.wheels.has_value());
  EXPECT_NEAR(r.wheels->wheel_radius_left, rig.true_wheels.wheel_radius_left, 1e-3 * rig.true_wheels.wheel_radius_left);
  EXPECT_NEAR(r.wheels->wheel_radius_right, rig.true_wheels.wheel_radius_right, 1e-3 * rig.true_wheels.wheel_radius_right);
  EXPECT_NEAR(r.wheels->wheel_base, rig.true_wheels.wheel_base, 1e-3 * rig.true_wheels.wheel_base);
  EXPECT_NEAR(MountAnglesOf(r.base_from_camera.RotationMatrix()).yaw, rig.angles.yaw, 0.01 * kDeg);
}

TEST(PlanarHandEye, StraightLineDriveIsRefused) {
  SyntheticRig rig;
  DriveOptions o;
  o.frames = 120;
  o.straight_only = true;
  const auto drive = SimulateDrive(rig, o);
  const MotionPairSelection sel = SelectMotionPairs(drive.frames, MotionPairOptions{});
  try {
    SolvePlanarHandEye(sel.pairs, rig.translation.z(), PlanarHandEyeOptions{});
    FAIL() << "straight-line drive accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("straight line"), std::string::npos) << e.what();
  }
}

TEST(MotionPairs, DropsFramesWithoutTargetAndSaysWhy) {
  SyntheticRig rig;
  DriveOptions o;
  o.frames = 60;
  auto drive = SimulateDrive(rig, o);
  int without = 0;
  for (const RigFrame& f : drive.frames) without += f.cam_from_target ? 0 : 1;
  for (int k = 10; k < 20; ++k) {
    without += drive.frames[k].cam_from_target ? 1 : 0;
    drive.frames[k].cam_from_target.reset();
  }
  const MotionPairSelection sel = SelectMotionPairs(drive.frames, MotionPairOptions{});
  EXPECT_EQ(sel.dropped.at("frames without a target pose"), without);
  EXPECT_NE(sel.Summary(drive.frames.size()).find("without a target pose"), std::string::npos);
  for (const MotionPair& p : sel.pairs) {
    EXPECT_TRUE(drive.frames[p.i].cam_from_target.has_value());
    EXPECT_TRUE(drive.frames[p.j].cam_from_target.has_value());
  }
}

// Weak motion is reported: pairs that all turn one way, and too little
// rotation in all; a drive with both and enough has no warning.
TEST(PlanarHandEye, WarnsOfTurningOneWayAndOfLittleRotation) {
  SyntheticRig rig;
  const auto drive = SimulateDrive(rig, DriveOptions{});
  const MotionPairSelection sel = SelectMotionPairs(drive.frames, MotionPairOptions{});
  const PlanarHandEyeResult both = SolvePlanarHandEye(sel.pairs, rig.translation.z(), PlanarHandEyeOptions{});
  EXPECT_TRUE(both.warnings.empty()) << both.warnings.front();

  std::vector<MotionPair> left;
  for (const MotionPair& p : sel.pairs) {
    if (p.odom_rotation_rad > 0) left.push_back(p);
  }
  ASSERT_GT(left.size(), 20u);
  const PlanarHandEyeResult one_way = SolvePlanarHandEye(left, rig.translation.z(), PlanarHandEyeOptions{});
  ASSERT_EQ(one_way.warnings.size(), 1u);
  EXPECT_NE(one_way.warnings[0].find("turned one way only (left)"), std::string::npos) << one_way.warnings[0];

  PlanarHandEyeOptions demanding;
  demanding.min_total_rotation_deg = 1e5;
  const PlanarHandEyeResult little = SolvePlanarHandEye(sel.pairs, rig.translation.z(), demanding);
  ASSERT_EQ(little.warnings.size(), 1u);
  EXPECT_NE(little.warnings[0].find("little rotation"), std::string::npos) << little.warnings[0];
}

}  // namespace
}  // namespace org::calib
