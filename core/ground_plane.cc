#include "core/ground_plane.h"

#include <cmath>

namespace org {

std::optional<Eigen::Vector3d> GroundPlane::IntersectRay(const Eigen::Vector3d& ray) const {
  const double denom = normal.dot(ray);
  if (std::abs(denom) < 1e-12) return std::nullopt;
  const double t = -distance / denom;
  if (t <= 0) return std::nullopt;
  return t * ray;
}

std::string GroundPlane::Validate() const {
  if (!normal.allFinite() || !std::isfinite(distance)) return "normal and distance must be finite";
  if (std::abs(normal.norm() - 1.0) > 1e-6) {
    return "normal must be a unit vector (|n| = " + std::to_string(normal.norm()) + ")";
  }
  if (!(distance > 0)) return "distance must be positive (camera height above the floor in m), got " + std::to_string(distance);
  return "";
}

GroundPlane GroundPlaneFromExtrinsics(const Rigid3& base_from_camera) {
  GroundPlane plane;
  plane.normal = base_from_camera.rotation.conjugate() * Eigen::Vector3d::UnitZ();
  plane.distance = base_from_camera.translation.z();
  return plane;
}

double NormalAngle(const GroundPlane& a, const GroundPlane& b) {
  const double c = std::clamp(a.normal.normalized().dot(b.normal.normalized()), -1.0, 1.0);
  return std::acos(c);
}

}  // namespace org
