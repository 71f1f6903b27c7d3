#pragma once

// Cross-check of the floor plane against the odometry-camera extrinsic.
//
// The floor is the base's z = 0 plane (formats.md s.1), so T_base_camera
// alone gives a ground plane in the camera frame (core's
// GroundPlaneFromExtrinsics: n = R_camera_base e_z, d = z of the camera in
// the base). `org calib ground` measures the plane from floor point pairs;
// the two should agree. Above max_angle_deg between the normals or
// max_distance_m between the distances, the check warns: one of the two
// calibrations (or the camera mount) is off.

#include <string>

#include "core/ground_plane.h"
#include "core/rigid3.h"

namespace org::calib {

struct GroundCrossCheckOptions {
  // Warn above this angle between the two normals (deg).
  double max_angle_deg = 0.5;
  // Warn above this difference of the two distances (m).
  double max_distance_m = 0.01;

  bool Check(std::string* why) const;
};

struct GroundCrossCheck {
  double angle_deg = 0.0;         // between the normals
  double distance_diff_m = 0.0;   // measured d minus the extrinsic's z
  bool ok = true;                 // both within the limits
  std::string message;            // one line for the report (a warning when !ok)
};

GroundCrossCheck CrossCheckGround(const GroundPlane& measured, const Rigid3& base_from_camera,
                                  const GroundCrossCheckOptions& options);

}  // namespace org::calib
