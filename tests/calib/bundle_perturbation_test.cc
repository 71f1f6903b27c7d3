#include "calib/bundle_perturbation.h"

#include <cmath>

#include <gtest/gtest.h>

#include "calib/planar_hand_eye.h"
#include "tests/calib/rig_synthetic.h"

namespace org::calib {
namespace {

using testing::kDeg;

CalibrationBundle RigBundle() {
  const testing::SyntheticRig rig;
  CalibrationBundle b;
  b.camera = rig.camera;
  b.base_from_camera = rig.BaseFromCamera();
  b.ground = GroundPlaneFromExtrinsics(b.base_from_camera);
  return b;
}

TEST(BundlePerturbation, AnglesTurnTheMountAndTheFloorWithIt) {
  const CalibrationBundle b = RigBundle();
  const MountAngles a0 = MountAnglesOf(b.base_from_camera.RotationMatrix());
  for (BundleParameter p : {BundleParameter::kPitch, BundleParameter::kRoll, BundleParameter::kYaw}) {
    const CalibrationBundle c = PerturbBundle(b, p, 1.0 * kDeg);
    const MountAngles a = MountAnglesOf(c.base_from_camera.RotationMatrix());
    EXPECT_NEAR(a.pitch - a0.pitch, p == BundleParameter::kPitch ? kDeg : 0.0, 1e-9) << BundleParameterName(p);
    EXPECT_NEAR(a.roll - a0.roll, p == BundleParameter::kRoll ? kDeg : 0.0, 1e-9) << BundleParameterName(p);
    EXPECT_NEAR(a.yaw - a0.yaw, p == BundleParameter::kYaw ? kDeg : 0.0, 1e-9) << BundleParameterName(p);
    // The floor stays the base's z = 0 plane.
    const GroundPlane g = GroundPlaneFromExtrinsics(c.base_from_camera);
    EXPECT_NEAR((c.ground.normal - g.normal).norm(), 0.0, 1e-12);
    EXPECT_NEAR(c.ground.distance, b.ground.distance, 1e-12);
    EXPECT_TRUE((c.base_from_camera.translation - b.base_from_camera.translation).isZero(1e-12));
  }
  // Yaw about the base's vertical leaves the floor normal (in the camera) alone.
  EXPECT_NEAR(NormalAngle(PerturbBundle(b, BundleParameter::kYaw, 2 * kDeg).ground, b.ground), 0.0, 1e-9);
  EXPECT_NEAR(NormalAngle(PerturbBundle(b, BundleParameter::kPitch, 2 * kDeg).ground, b.ground), 2 * kDeg, 1e-6);
}

TEST(BundlePerturbation, LengthsMoveTheCamera) {
  const CalibrationBundle b = RigBundle();
  const CalibrationBundle h = PerturbBundle(b, BundleParameter::kHeight, 0.05);
  EXPECT_NEAR(h.ground.distance, b.ground.distance + 0.05, 1e-12);
  EXPECT_NEAR(h.base_from_camera.translation.z(), b.base_from_camera.translation.z() + 0.05, 1e-12);
  const CalibrationBundle x = PerturbBundle(b, BundleParameter::kX, -0.02);
  EXPECT_NEAR(x.base_from_camera.translation.x(), b.base_from_camera.translation.x() - 0.02, 1e-12);
  EXPECT_EQ(x.ground.distance, b.ground.distance);
  const CalibrationBundle y = PerturbBundle(b, BundleParameter::kY, 0.03);
  EXPECT_NEAR(y.base_from_camera.translation.y(), b.base_from_camera.translation.y() + 0.03, 1e-12);
  EXPECT_EQ(FormatParameterChange(BundleParameter::kPitch, -1.0 * kDeg), "-1.00 deg");
  EXPECT_EQ(FormatParameterChange(BundleParameter::kHeight, 0.0425), "+42.5 mm");
}

}  // namespace
}  // namespace org::calib
