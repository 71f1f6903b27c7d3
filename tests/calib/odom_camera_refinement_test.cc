#include "calib/odom_camera_refinement.h"

#include <gtest/gtest.h>

#include "tests/calib/rig_synthetic.h"

namespace org::calib {
namespace {

using testing::DriveOptions;
using testing::kDeg;
using testing::SimulateDrive;
using testing::SyntheticRig;

OdomCameraRefinementResult Calibrate(const SyntheticRig& rig, const DriveOptions& o) {
  const auto drive = SimulateDrive(rig, o);
  const MotionPairSelection sel = SelectMotionPairs(drive.frames, MotionPairOptions{});
  const PlanarHandEyeResult init = SolvePlanarHandEye(sel.pairs, rig.translation.z(), PlanarHandEyeOptions{});
  return RefineOdomCamera(rig.camera, drive.frames, init, WheelOdometryParams{}, OdomCameraRefinementOptions{});
}

// Realistic odometry noise (1% per wheel increment + 0.002 rad) and 0.3 px corners.
TEST(OdomCameraRefinement, ExtrinsicWithinTolerance) {
  SyntheticRig rig;
  const OdomCameraRefinementResult r = Calibrate(rig, DriveOptions{});
  EXPECT_NEAR(r.angles.yaw / kDeg, rig.angles.yaw / kDeg, 0.1);
  EXPECT_NEAR(r.angles.pitch / kDeg, rig.angles.pitch / kDeg, 0.1);
  EXPECT_NEAR(r.angles.roll / kDeg, rig.angles.roll / kDeg, 0.1);
  EXPECT_NEAR(r.base_from_camera.translation.x(), rig.translation.x(), 0.005);
  EXPECT_NEAR(r.base_from_camera.translation.y(), rig.translation.y(), 0.005);
  EXPECT_DOUBLE_EQ(r.base_from_camera.translation.z(), rig.translation.z());
  EXPECT_LT(r.reprojection_rms_px, 0.6);
  ASSERT_TRUE(r.covariance_ok);
  EXPECT_GT(r.sigma_angles_deg.minCoeff(), 0.0);
  EXPECT_LT(r.sigma_angles_deg.maxCoeff(), 0.1);
  EXPECT_LT(r.sigma_xy_m.maxCoeff(), 0.005);
}

TEST(OdomCameraRefinement, TwoRecordingsAgreeWithinSigma) {
  SyntheticRig rig;
  DriveOptions a, b;
  a.seed = 11;
  b.seed = 12;
  const OdomCameraRefinementResult ra = Calibrate(rig, a);
  const OdomCameraRefinementResult rb = Calibrate(rig, b);
  ASSERT_TRUE(ra.covariance_ok && rb.covariance_ok);
  auto within = [](double x, double y, double sx, double sy) {
    return std::abs(x - y) <= 3.0 * std::hypot(sx, sy);
  };
  EXPECT_TRUE(within(ra.angles.yaw / kDeg, rb.angles.yaw / kDeg, ra.sigma_angles_deg(0), rb.sigma_angles_deg(0)));
  EXPECT_TRUE(within(ra.angles.pitch / kDeg, rb.angles.pitch / kDeg, ra.sigma_angles_deg(1), rb.sigma_angles_deg(1)));
  EXPECT_TRUE(within(ra.angles.roll / kDeg, rb.angles.roll / kDeg, ra.sigma_angles_deg(2), rb.sigma_angles_deg(2)));
  EXPECT_TRUE(within(ra.base_from_camera.translation.x(), rb.base_from_camera.translation.x(), ra.sigma_xy_m(0), rb.sigma_xy_m(0)));
  EXPECT_TRUE(within(ra.base_from_camera.translation.y(), rb.base_from_camera.translation.y(), ra.sigma_xy_m(1), rb.sigma_xy_m(1)));
}

TEST(OdomCameraRefinement, WheelParametersWithinHalfPercent) {
  SyntheticRig rig;
  DriveOptions o;
  o.record_wheels = true;
  o.odometry_wheels = WheelOdometryParams{};  // the odometry file used the nominal constants
  const OdomCameraRefinementResult r = Calibrate(rig, o);
  ASSERT_TRUE(r.wheels.has_value());
  EXPECT_NEAR(r.wheels->wheel_radius_left, rig.true_wheels.wheel_radius_left, 0.005 * rig.true_wheels.wheel_radius_left);
  EXPECT_NEAR(r.wheels->wheel_radius_right, rig.true_wheels.wheel_radius_right, 0.005 * rig.true_wheels.wheel_radius_right);
  EXPECT_NEAR(r.wheels->wheel_base, rig.true_wheels.wheel_base, 0.005 * rig.true_wheels.wheel_base);
  EXPECT_NEAR(r.angles.yaw / kDeg, rig.angles.yaw / kDeg, 0.1);
  EXPECT_NEAR(r.base_from_camera.translation.x(), rig.translation.x(), 0.005);
  EXPECT_GT(r.sigma_wheels_m.minCoeff(), 0.0);
}

}  // namespace
}  // namespace org::calib
