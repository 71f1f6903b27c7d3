#pragma once

// Analytic ray-shape intersection for the renderer's primitives.
//
// A ray is o + t d (d unit length, world frame). Each shape returns the
// smallest t in (t_min, t_max) where the ray enters it, the outward unit
// normal there, the hit in the shape's local frame, and a surface coordinate
// (TexCoord, metres) for its texture:
//
//   box       local frame world_from_local, |x_i| <= half_extents_i; slab test.
//             Faces +-x: (u, v) = (y, z); +-y: (x, z); +-z: (x, y), measured
//             from the face's corner, so a wall decoration whose local x runs
//             along the wall and z up shows its picture upright.
//   sphere    centre (local origin), radius r: |o + t d|^2 = r^2.
//   cylinder  axis local z, |z| <= half_height, x^2 + y^2 <= r^2, with caps.
//   capsule   segment local z in [-half_height, half_height], radius r
//             (a cylinder with hemispherical ends).
//
// Every shape carries a material index and a label (0 = background, >= 2 =
// obstacle instance); the floor itself is not a shape (see Scene).

#include <optional>

#include <Eigen/Core>

#include "core/rigid3.h"
#include "sim/textures.h"

namespace org::sim {

enum class ShapeType { kBox, kSphere, kCylinder, kCapsule };

struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;  // unit length
};

struct Aabb {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(1e30);
  Eigen::Vector3d max = Eigen::Vector3d::Constant(-1e30);
  void Extend(const Eigen::Vector3d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void Extend(const Aabb& b) {
    min = min.cwiseMin(b.min);
    max = max.cwiseMax(b.max);
  }
  Eigen::Vector3d Centre() const { return 0.5 * (min + max); }
  bool Overlaps(const Aabb& b) const {
    return (min.array() <= b.max.array()).all() && (b.min.array() <= max.array()).all();
  }
};

struct Shape {
  ShapeType type = ShapeType::kBox;
  Rigid3 world_from_local;
  Eigen::Vector3d half_extents = Eigen::Vector3d::Constant(0.5);  // box
  double radius = 0.5;        // sphere, cylinder, capsule
  double half_height = 0.5;   // cylinder, capsule: half length of the axis
  int material = 0;
  int label = 0;              // 0 background, >= 2 obstacle instance id

  // Cached by Prepare(): rotation matrices of world_from_local and inverse.
  Eigen::Matrix3d r_world_local = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d r_local_world = Eigen::Matrix3d::Identity();
  void Prepare();
  Aabb Bounds() const;
};

struct ShapeHit {
  double t = 0;
  Eigen::Vector3d normal;       // world, unit, outward
  Eigen::Vector3d local_point;  // hit in the shape's local frame
  TexCoord tex;
};

// Nearest entry hit with t in (t_min, t_max), or nullopt.
std::optional<ShapeHit> IntersectShape(const Shape& shape, const Ray& ray, double t_min, double t_max);

// Convenience constructors (Prepare() already called).
Shape MakeBox(const Rigid3& world_from_local, const Eigen::Vector3d& half_extents, int material, int label = 0);
// Axis-aligned box standing on z = z0 with yaw about z.
Shape MakeGroundBox(double x, double y, double yaw, double sx, double sy, double sz, double z0, int material,
                    int label = 0);
Shape MakeSphere(const Eigen::Vector3d& centre, double radius, int material, int label = 0);
// Cylinder/capsule between two points.
Shape MakeCylinder(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, int material, int label = 0);
Shape MakeCapsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, int material, int label = 0);

}  // namespace org::sim
