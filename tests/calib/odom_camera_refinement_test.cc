#include "calib/odom_camera_refinement.h"

#include <gtest/gtest.h>

#include "tests/calib/rig_synthetic.h"

namespace org::calib {
namespace {

using testing::DriveOptions;
using testing::kDeg;
using testing::SimulateDrive;
using testing::SyntheticRig;

OdomCameraRefinementResult Calibrate(const SyntheticRig& rig, const DriveOptions& o,
                                     const OdomCameraRefinementOptions& refine = {}) {
  const auto drive = SimulateDrive(rig, o);
  const MotionPairSelection sel = SelectMotionPairs(drive.frames, MotionPairOptions{});
  const PlanarHandEyeResult init = SolvePlanarHandEye(sel.pairs, rig.translation.z(), PlanarHandEyeOptions{});
  return RefineOdomCamera(rig.camera, drive.frames, init, WheelOdometryParams{}, refine);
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

// The noise rounds find the corners' true noise: 0.3 px against the assumed
// 0.5 px (factor 0.6), and 0.9 px (factor 1.8) when the assumption is low.
TEST(OdomCameraRefinement, NoiseRoundsFindTheCornerNoise) {
  SyntheticRig rig;
  DriveOptions d;
  d.frames = 150;
  for (const double assumed : {0.5, 0.3 / 1.8}) {
    OdomCameraRefinementOptions o;
    o.pixel_sigma = assumed;
    const OdomCameraRefinementResult r = Calibrate(rig, d, o);
    EXPECT_NEAR(r.noise_scale.corners * assumed, d.pixel_noise, 0.03) << "assumed " << assumed;
    EXPECT_GE(r.noise_rounds, 1);
    EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  }
  OdomCameraRefinementOptions off;
  off.noise_rounds = 0;
  const OdomCameraRefinementResult r = Calibrate(rig, d, off);
  EXPECT_EQ(r.noise_rounds, 0);
  EXPECT_DOUBLE_EQ(r.noise_scale.corners, 1.0);
}

// The wheel base's sigma follows the odometry's own noise, not the corners':
// with the wheel-angle noise 4x the default, the reported sigma grows about
// 4x and still covers the error. (One variance factor for the whole problem
// is set by the thousands of corners; it reported the sigma of the default
// noise for both.)
TEST(OdomCameraRefinement, WheelSigmaFollowsTheOdometryNoise) {
  SyntheticRig rig;
  DriveOptions quiet, noisy;
  quiet.record_wheels = noisy.record_wheels = true;
  quiet.frames = noisy.frames = 100;
  noisy.wheel_noise_abs = 4 * quiet.wheel_noise_abs;
  noisy.wheel_noise_rel = 4 * quiet.wheel_noise_rel;
  const OdomCameraRefinementResult a = Calibrate(rig, quiet);
  const OdomCameraRefinementResult b = Calibrate(rig, noisy);
  ASSERT_TRUE(a.wheels && b.wheels && a.covariance_ok && b.covariance_ok);
  const double ratio = b.sigma_wheels_m(2) / a.sigma_wheels_m(2);
  EXPECT_GT(ratio, 2.5);
  EXPECT_LT(ratio, 6.0);
  EXPECT_LT(std::abs(b.wheels->wheel_base - rig.true_wheels.wheel_base), 3 * b.sigma_wheels_m(2));
  EXPECT_GT(b.noise_scale.rotation, 2.0 * a.noise_scale.rotation);
}

}  // namespace
}  // namespace org::calib
