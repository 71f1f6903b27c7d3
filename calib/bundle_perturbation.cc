#include "calib/bundle_perturbation.h"

#include <cmath>
#include <cstdio>

#include "calib/planar_hand_eye.h"
#include "core/error.h"

namespace org::calib {

std::vector<BundleParameter> AllBundleParameters() {
  return {BundleParameter::kPitch, BundleParameter::kRoll, BundleParameter::kYaw,
          BundleParameter::kHeight, BundleParameter::kX, BundleParameter::kY};
}

std::string BundleParameterName(BundleParameter parameter) {
  switch (parameter) {
    case BundleParameter::kPitch: return "pitch";
    case BundleParameter::kRoll: return "roll";
    case BundleParameter::kYaw: return "yaw";
    case BundleParameter::kHeight: return "height";
    case BundleParameter::kX: return "x";
    case BundleParameter::kY: return "y";
  }
  return "?";
}

bool IsAngle(BundleParameter parameter) {
  return parameter == BundleParameter::kPitch || parameter == BundleParameter::kRoll ||
         parameter == BundleParameter::kYaw;
}

std::string FormatParameterChange(BundleParameter parameter, double delta) {
  char buf[64];
  if (IsAngle(parameter)) {
    std::snprintf(buf, sizeof(buf), "%+.2f deg", delta * 180.0 / M_PI);
  } else {
    std::snprintf(buf, sizeof(buf), "%+.1f mm", delta * 1000.0);
  }
  return buf;
}

CalibrationBundle PerturbBundle(const CalibrationBundle& bundle, BundleParameter parameter, double delta) {
  ORG_CHECK(bundle.has_extrinsics && bundle.has_ground) << "PerturbBundle needs T_base_camera and ground";
  CalibrationBundle out = bundle;
  const Eigen::Matrix3d r = bundle.base_from_camera.RotationMatrix();
  if (IsAngle(parameter)) {
    MountAngles a = MountAnglesOf(r);
    if (parameter == BundleParameter::kPitch) a.pitch += delta;
    if (parameter == BundleParameter::kRoll) a.roll += delta;
    if (parameter == BundleParameter::kYaw) a.yaw += delta;
    const Eigen::Matrix3d r_new = BaseFromCameraRotation(a);
    out.base_from_camera = Rigid3(r_new, bundle.base_from_camera.translation);
    out.ground.normal = (r_new.transpose() * r * bundle.ground.normal).normalized();
  } else if (parameter == BundleParameter::kHeight) {
    out.base_from_camera.translation.z() += delta;
    out.ground.distance += delta;
  } else if (parameter == BundleParameter::kX) {
    out.base_from_camera.translation.x() += delta;
  } else {
    out.base_from_camera.translation.y() += delta;
  }
  return out;
}

}  // namespace org::calib
