#pragma once

// The floor plane in the camera frame (formats.md s.3, the paper's pi):
//
//   n . X + d = 0   for every floor point X in the camera frame,
//
// with n the unit normal pointing up (from the floor towards the camera) and
// d > 0 the height of the camera centre above the floor. For a camera on a
// robot base with pose base_from_camera, the floor is the base's z = 0 plane:
//   n = R_camera_base * e_z,  d = z of the camera centre in the base frame.

#include <optional>
#include <string>

#include <Eigen/Core>

#include "core/rigid3.h"

namespace org {

struct GroundPlane {
  Eigen::Vector3d normal = Eigen::Vector3d(0, -1, 0);
  double distance = 0.0;

  // Signed height of a camera-frame point above the floor (> 0 above).
  double HeightOf(const Eigen::Vector3d& p_in_cam) const { return normal.dot(p_in_cam) + distance; }
  // Intersection of the ray through the origin with direction `ray` and the
  // floor; nullopt when the ray does not hit the floor in front (t <= 0).
  std::optional<Eigen::Vector3d> IntersectRay(const Eigen::Vector3d& ray) const;
  // Empty when valid (unit normal within 1e-6, d > 0, finite), else the problem.
  std::string Validate() const;
};

// The floor (base z = 0) as seen from a camera at base_from_camera.
GroundPlane GroundPlaneFromExtrinsics(const Rigid3& base_from_camera);

// Angle between two planes' normals (radians) and difference of distances (m).
double NormalAngle(const GroundPlane& a, const GroundPlane& b);

}  // namespace org
