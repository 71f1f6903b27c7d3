#include "calib/ground_cross_check.h"

#include <cmath>
#include <sstream>

namespace org::calib {

bool GroundCrossCheckOptions::Check(std::string* why) const {
  if (!(max_angle_deg > 0) || !(max_distance_m > 0)) {
    if (why) *why = "cross-check limits max_angle_deg and max_distance_m must be > 0";
    return false;
  }
  return true;
}

GroundCrossCheck CrossCheckGround(const GroundPlane& measured, const Rigid3& base_from_camera,
                                  const GroundCrossCheckOptions& options) {
  const GroundPlane from_extrinsic = GroundPlaneFromExtrinsics(base_from_camera);
  GroundCrossCheck c;
  c.angle_deg = NormalAngle(measured, from_extrinsic) * 180.0 / M_PI;
  c.distance_diff_m = measured.distance - from_extrinsic.distance;
  c.ok = c.angle_deg <= options.max_angle_deg && std::abs(c.distance_diff_m) <= options.max_distance_m;
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(3);
  s << "ground plane vs T_base_camera (floor = base z = 0): normals " << c.angle_deg << " deg apart (limit "
    << options.max_angle_deg << "), distance " << measured.distance << " m vs camera z " << from_extrinsic.distance
    << " m (" << c.distance_diff_m * 1000 << " mm, limit " << options.max_distance_m * 1000 << " mm)";
  if (!c.ok) s << ": DISAGREE - recalibrate one of them or check the camera mount";
  c.message = s.str();
  return c;
}

}  // namespace org::calib
