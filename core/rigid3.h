#pragma once

// Rigid transforms in 3D, with the suite's naming convention (formats.md s.1).
//
// A Rigid3 named `a_from_b` is the pose of frame b in frame a (formats.md's
// T_a_b): it maps a point expressed in b into a,
//
//   p_in_a = a_from_b * p_in_b = R_a_b p_in_b + t_a_b.
//
// Composition reads right to left: a_from_c = a_from_b * b_from_c.
// Rotations are unit Hamilton quaternions; on disk they are written
// qx qy qz qw.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace org {

struct Rigid3 {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Rigid3() = default;
  Rigid3(const Eigen::Quaterniond& r, const Eigen::Vector3d& t) : rotation(r.normalized()), translation(t) {}
  Rigid3(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) : rotation(Eigen::Quaterniond(r).normalized()), translation(t) {}

  Eigen::Matrix3d RotationMatrix() const { return rotation.toRotationMatrix(); }
  // The 3x4 matrix [R | t].
  Eigen::Matrix<double, 3, 4> Matrix3x4() const;
  Eigen::Matrix4d Matrix4() const;

  Rigid3 Inverse() const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return rotation * p + translation; }
  Rigid3 operator*(const Rigid3& other) const {
    return Rigid3(rotation * other.rotation, rotation * other.translation + translation);
  }
};

// A planar pose (x, y, yaw) of the robot base in the odometry frame, as a Rigid3.
Rigid3 PlanarPose(double x, double y, double yaw);
// Yaw (rotation about z) of a rotation, in radians, in (-pi, pi].
double YawOf(const Eigen::Quaterniond& q);
// Angle of the rotation between two rotations, radians in [0, pi].
double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

}  // namespace org
