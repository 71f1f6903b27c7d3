#pragma once

// Closed-form odometry-camera calibration for a robot moving on a plane.
//
// Hand-eye equation per motion pair: A X = X B, A = base_i_from_base_j (a
// rotation by th about z plus an xy translation), B = cam_i_from_cam_j (PnP),
// X = base_from_camera = [R_X | t_X].
//
// 1. Roll and pitch (as CamOdoCal's planar hand-eye): B's rotation vector is
//    R_X^T (th e_z), so every camera rotation axis is u = R_X^T e_z, the floor
//    normal in the camera frame. u is the principal direction of the rotation
//    vectors of the pairs that turn (sign from the odometry's turning sense);
//    R_X = Rz(yaw) R_0 with R_0 the smallest rotation taking u to e_z.
// 2. Yaw, x, y (Guo, Mirzaei & Roumeliotis 2012; Censi et al. 2013): the xy
//    part of the translation equation,
//       (R_A - I) [x; y] + t_A = Rz(yaw) (R_0 t_B)_xy,
//    is linear in (x, y) for a fixed yaw; (x, y) is eliminated by least
//    squares and the yaw minimises the remaining quadratic in (cos, sin) on
//    the unit circle (dense scan + golden-section refinement).
// 3. Wheel parameters, when the pairs carry wheel angles (Censi et al. 2013):
//    th = J21 sum(dl) + J22 sum(dr) with J21 = -rl/b, J22 = rr/b, fitted to
//    the camera's rotation angles by linear least squares; then for fixed J
//    the odometry translation is b m_k (m_k integrated with b = 1), so b joins
//    (x, y) as a linear unknown of step 2: the sign of b resolves yaw.
// 4. Outlying pairs (beyond trim_k robust sigmas of the rotation-axis or the
//    translation residual) are trimmed and the solve repeated.
//
// The camera height (z of t_X) is not observable from planar motion: it is
// given (from `org calib ground` or --camera-height).
//
// Mount angles: R_X = Rz(yaw) Ry(pitch) Rx(roll) R_nominal, where R_nominal is
// a camera looking along base x with image x to the base's right (-y) and
// image y down (-z); pitch > 0 looks down, yaw > 0 looks left.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "calib/motion_pairs.h"
#include "core/calibration_bundle.h"
#include "core/rigid3.h"

namespace org::calib {

struct MountAngles {
  double yaw = 0, pitch = 0, roll = 0;  // rad
};

// R_X from mount angles and back.
Eigen::Matrix3d BaseFromCameraRotation(const MountAngles& angles);
MountAngles MountAnglesOf(const Eigen::Matrix3d& base_from_camera_rotation);

struct PlanarHandEyeOptions {
  // Rounds of trimming outlying pairs (0: none).
  int trim_iterations = 3;
  // Pairs beyond this many robust sigmas (1.4826 MAD) are trimmed.
  double trim_k = 3.0;
  // Pairs turning less than this (deg) do not vote on the rotation axis.
  double min_axis_rotation_deg = 3.0;
  // At least this many turning pairs are needed (else: straight-line drive).
  int min_turning_pairs = 5;
  // Warn when the pairs' rotations add up to less than this (deg).
  double min_total_rotation_deg = 90.0;
  // Estimate the wheel parameters when every pair has wheel angles.
  bool estimate_wheels = true;

  bool Check(std::string* why) const;
};

struct PlanarHandEyeResult {
  Rigid3 base_from_camera;                 // translation z = the given height
  Eigen::Vector3d up_in_camera = Eigen::Vector3d(0, -1, 0);  // u = R_X^T e_z
  std::optional<WheelOdometryParams> wheels;
  std::vector<bool> inlier;                // per pair
  int num_inliers = 0;
  double rms_axis_deg = 0.0;               // rotation-axis residual of inliers
  double rms_translation_m = 0.0;          // translation residual of inliers
  std::vector<std::string> warnings;       // weak motion, one turning sense, ...
};

// Throws org::Error when the motion cannot determine the answer (a
// straight-line drive: no turning pairs; no translation: yaw undetermined).
PlanarHandEyeResult SolvePlanarHandEye(const std::vector<MotionPair>& pairs, double camera_height,
                                       const PlanarHandEyeOptions& options);

}  // namespace org::calib
