#include "sim/shapes.h"

#include <algorithm>
#include <cmath>

namespace org::sim {

void Shape::Prepare() {
  r_world_local = world_from_local.RotationMatrix();
  r_local_world = r_world_local.transpose();
}

Aabb Shape::Bounds() const {
  Aabb box;
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();
  switch (type) {
    case ShapeType::kBox: extent = half_extents; break;
    case ShapeType::kSphere: extent = Eigen::Vector3d::Constant(radius); break;
    case ShapeType::kCylinder:
    case ShapeType::kCapsule:
      extent = Eigen::Vector3d(radius, radius, half_height + (type == ShapeType::kCapsule ? radius : 0.0));
      break;
  }
  // World extent of a rotated box: |R| * extent.
  const Eigen::Vector3d world_extent = r_world_local.cwiseAbs() * extent;
  box.Extend(world_from_local.translation - world_extent);
  box.Extend(world_from_local.translation + world_extent);
  return box;
}

namespace {

constexpr double kPi = 3.14159265358979323846;

std::optional<ShapeHit> IntersectBox(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                     double t_min, double t_max) {
  double t0 = t_min, t1 = t_max;
  int axis0 = -1;
  double sign0 = 0;
  for (int i = 0; i < 3; ++i) {
    const double h = s.half_extents[i];
    if (std::abs(d[i]) < 1e-15) {
      if (o[i] < -h || o[i] > h) return std::nullopt;
      continue;
    }
    const double inv = 1.0 / d[i];
    double ta = (-h - o[i]) * inv, tb = (h - o[i]) * inv;
    double sign = -1.0;  // entering through the -h face when d > 0
    if (ta > tb) {
      std::swap(ta, tb);
      sign = 1.0;
    }
    if (ta > t0) {
      t0 = ta;
      axis0 = i;
      sign0 = sign;
    }
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::nullopt;
  }
  if (axis0 < 0) return std::nullopt;  // origin inside the box: no entry hit
  ShapeHit hit;
  hit.t = t0;
  hit.local_point = o + t0 * d;
  Eigen::Vector3d n_local = Eigen::Vector3d::Zero();
  n_local[axis0] = sign0;
  hit.normal = s.r_world_local * n_local;
  const Eigen::Vector3d& p = hit.local_point;
  const Eigen::Vector3d& h = s.half_extents;
  hit.tex.face = axis0 * 2 + (sign0 > 0 ? 1 : 0);
  if (axis0 == 0) {
    hit.tex = {p.y() + h.y(), p.z() + h.z(), 2 * h.y(), 2 * h.z(), hit.tex.face};
  } else if (axis0 == 1) {
    hit.tex = {p.x() + h.x(), p.z() + h.z(), 2 * h.x(), 2 * h.z(), hit.tex.face};
  } else {
    hit.tex = {p.x() + h.x(), p.y() + h.y(), 2 * h.x(), 2 * h.y(), hit.tex.face};
  }
  return hit;
}

std::optional<ShapeHit> IntersectSphere(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                        double t_min, double t_max) {
  const double b = o.dot(d);
  const double c = o.squaredNorm() - s.radius * s.radius;
  const double disc = b * b - c;
  if (disc < 0) return std::nullopt;
  const double t = -b - std::sqrt(disc);
  if (t <= t_min || t >= t_max) return std::nullopt;
  ShapeHit hit;
  hit.t = t;
  hit.local_point = o + t * d;
  const Eigen::Vector3d n = hit.local_point / s.radius;
  hit.normal = s.r_world_local * n;
  const double lon = std::atan2(n.y(), n.x()), lat = std::asin(std::clamp(n.z(), -1.0, 1.0));
  hit.tex = {(lon + kPi) * s.radius, (lat + kPi / 2) * s.radius, 2 * kPi * s.radius, kPi * s.radius, 0};
  return hit;
}

// Where the ray enters the lateral surface x^2 + y^2 = r^2, |z| <= hh (local
// frame) of a cylinder or a capsule, within (t_min, t_max):
//   (dx^2 + dy^2) t^2 + 2 (ox dx + oy dy) t + ox^2 + oy^2 - r^2 = 0, the smaller root.
std::optional<double> LateralEntry(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, double hh,
                                   double t_min, double t_max) {
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a <= 1e-15) return std::nullopt;
  const double b = o.x() * d.x() + o.y() * d.y();
  const double c = o.x() * o.x() + o.y() * o.y() - r * r;
  const double disc = b * b - a * c;
  if (disc < 0) return std::nullopt;
  const double t = (-b - std::sqrt(disc)) / a;
  if (!(t > t_min && t < t_max) || std::abs(o.z() + t * d.z()) > hh) return std::nullopt;
  return t;
}

ShapeHit LateralHit(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t) {
  const double r = s.radius;
  ShapeHit hit;
  hit.t = t;
  hit.local_point = o + t * d;
  const Eigen::Vector3d& p = hit.local_point;
  hit.normal = s.r_world_local * Eigen::Vector3d(p.x() / r, p.y() / r, 0);
  return hit;
}

std::optional<ShapeHit> IntersectCylinder(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                          double t_min, double t_max) {
  const double r = s.radius, hh = s.half_height;
  std::optional<ShapeHit> best;
  double best_t = t_max;
  if (const std::optional<double> t = LateralEntry(o, d, r, hh, t_min, best_t)) {
    ShapeHit hit = LateralHit(s, o, d, *t);
    const Eigen::Vector3d& p = hit.local_point;
    hit.tex = {(std::atan2(p.y(), p.x()) + kPi) * r, p.z() + hh, 2 * kPi * r, 2 * hh, 0};
    best = hit;
    best_t = *t;
  }
  // Caps.
  if (std::abs(d.z()) > 1e-15) {
    for (double zc : {-hh, hh}) {
      const double t = (zc - o.z()) / d.z();
      if (t <= t_min || t >= best_t) continue;
      const Eigen::Vector3d p = o + t * d;
      if (p.x() * p.x() + p.y() * p.y() > r * r) continue;
      // Only the face the ray enters through (outward normal against d).
      const double nz = zc > 0 ? 1.0 : -1.0;
      if (nz * d.z() > 0) continue;
      ShapeHit hit;
      hit.t = t;
      hit.local_point = p;
      hit.normal = s.r_world_local * Eigen::Vector3d(0, 0, nz);
      hit.tex = {p.x() + r, p.y() + r, 2 * r, 2 * r, zc > 0 ? 1 : 2};
      best = hit;
      best_t = t;
    }
  }
  return best;
}

std::optional<ShapeHit> IntersectCapsule(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                         double t_min, double t_max) {
  const double r = s.radius, hh = s.half_height;
  std::optional<ShapeHit> best;
  double best_t = t_max;
  if (const std::optional<double> t = LateralEntry(o, d, r, hh, t_min, best_t)) {
    ShapeHit hit = LateralHit(s, o, d, *t);
    const Eigen::Vector3d& p = hit.local_point;
    hit.tex = {p.z() + hh + r, (std::atan2(p.y(), p.x()) + kPi) * r, 2 * (hh + r), 2 * kPi * r, 0};
    best = hit;
    best_t = *t;
  }
  for (double zc : {-hh, hh}) {
    const Eigen::Vector3d oc = o - Eigen::Vector3d(0, 0, zc);
    const double b = oc.dot(d);
    const double c = oc.squaredNorm() - r * r;
    const double disc = b * b - c;
    if (disc < 0) continue;
    const double t = -b - std::sqrt(disc);
    if (t <= t_min || t >= best_t) continue;
    const Eigen::Vector3d p = o + t * d;
    // The hemisphere beyond the end only.
    if ((zc > 0 && p.z() < hh) || (zc < 0 && p.z() > -hh)) continue;
    ShapeHit hit;
    hit.t = t;
    hit.local_point = p;
    hit.normal = s.r_world_local * ((p - Eigen::Vector3d(0, 0, zc)) / r);
    const double ang = std::atan2(p.y(), p.x());
    hit.tex = {p.z() + hh + r, (ang + kPi) * r, 2 * (hh + r), 2 * kPi * r, 0};
    best = hit;
    best_t = t;
  }
  return best;
}

Rigid3 FrameAlong(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d axis = (b - a).normalized();
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis);
  return Rigid3(q, 0.5 * (a + b));
}

}  // namespace

std::optional<ShapeHit> IntersectShape(const Shape& shape, const Ray& ray, double t_min, double t_max) {
  const Eigen::Vector3d o = shape.r_local_world * (ray.origin - shape.world_from_local.translation);
  const Eigen::Vector3d d = shape.r_local_world * ray.direction;
  switch (shape.type) {
    case ShapeType::kBox: return IntersectBox(shape, o, d, t_min, t_max);
    case ShapeType::kSphere: return IntersectSphere(shape, o, d, t_min, t_max);
    case ShapeType::kCylinder: return IntersectCylinder(shape, o, d, t_min, t_max);
    case ShapeType::kCapsule: return IntersectCapsule(shape, o, d, t_min, t_max);
  }
  return std::nullopt;
}

Shape MakeBox(const Rigid3& world_from_local, const Eigen::Vector3d& half_extents, int material, int label) {
  Shape s;
  s.type = ShapeType::kBox;
  s.world_from_local = world_from_local;
  s.half_extents = half_extents;
  s.material = material;
  s.label = label;
  s.Prepare();
  return s;
}

Shape MakeGroundBox(double x, double y, double yaw, double sx, double sy, double sz, double z0, int material,
                    int label) {
  Rigid3 pose = PlanarPose(x, y, yaw);
  pose.translation.z() = z0 + 0.5 * sz;
  return MakeBox(pose, Eigen::Vector3d(0.5 * sx, 0.5 * sy, 0.5 * sz), material, label);
}

Shape MakeSphere(const Eigen::Vector3d& centre, double radius, int material, int label) {
  Shape s;
  s.type = ShapeType::kSphere;
  s.world_from_local = Rigid3(Eigen::Quaterniond::Identity(), centre);
  s.radius = radius;
  s.material = material;
  s.label = label;
  s.Prepare();
  return s;
}

Shape MakeCylinder(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, int material, int label) {
  Shape s;
  s.type = ShapeType::kCylinder;
  s.world_from_local = FrameAlong(a, b);
  s.radius = radius;
  s.half_height = 0.5 * (b - a).norm();
  s.material = material;
  s.label = label;
  s.Prepare();
  return s;
}

Shape MakeCapsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, int material, int label) {
  Shape s = MakeCylinder(a, b, radius, material, label);
  s.type = ShapeType::kCapsule;
  return s;
}

}  // namespace org::sim
