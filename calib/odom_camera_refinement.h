#pragma once

// Joint refinement of the odometry-camera calibration over all frames (Ceres).
//
// Unknowns: X = base_from_camera (rotation + x, y; z is the given camera
// height, not observable from planar motion), odom_from_target (6 DoF), the
// planar base pose (x, y, yaw) of every frame that saw the target (the first
// one fixed to its odometry value: the gauge), and optionally the wheel radii
// and wheel base (when the recording has wheel angles).
//
// Residuals, whitened by their assumed sigma and under a robust loss:
//  - every detected corner: Project(inv(X) inv(B_i) odom_from_target P) - pixel
//    (core's camera model, intrinsics fixed), sigma pixel_sigma;
//  - consecutive observed frames i < j: the base motion inv(B_i) B_j against
//    the odometry (from the odometry file, or integrated from the wheel
//    angles with the wheel parameters), in x, y of frame i and yaw, with
//    sigma = floor + relative part of each frame-to-frame step, summed in
//    quadrature over the steps from i to j (lateral y much tighter).
//    Optionally (wheel_rotation_in_wheel_units) with wheel angles the yaw
//    residual is (b / r) (th_base - th_wheels) (times the initial r / b),
//    i.e. in wheel-angle units: the noise is in the wheel angles, not in the
//    camera-pinned base yaw (otherwise b is biased high, see the .cc).
// Odometry enters only through relative motions, so its drift over a long
// drive does not bias the extrinsic.
//
// The assumed sigmas only set the shape of each group's noise: after a
// solve, every group (corners; odometry along, across, rotation) has its
// sigma multiplied by the robust scale of its whitened residuals
// (1.4826 median |r|) and the problem is solved again, until the scales
// settle (variance components, noise_rounds). The weight of the camera
// against the odometry then follows the data, and the parameter sigmas
// from ceres::Covariance are those of each group's own noise. (One variance
// factor chi^2 / dof for the whole problem would be set by the thousands
// of corners and shrink the wheel sigmas when the odometry is noisier than
// assumed.)

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "calib/motion_pairs.h"
#include "calib/planar_hand_eye.h"
#include "core/calibration_bundle.h"
#include "core/camera_model.h"
#include "core/rigid3.h"

namespace org::calib {

struct OdomCameraRefinementOptions {
  // Assumed corner noise (px).
  double pixel_sigma = 0.5;
  // Huber scale of the corner residuals, in sigmas.
  double huber_corners = 3.0;
  // Odometry noise per frame-to-frame step along the base's heading (x of
  // frame i): sigma = floor + rel * step length (m),
  double odom_sigma_translation_m = 0.0005;
  double odom_sigma_translation_rel = 0.01;
  // ... and across it (y of frame i): a wheeled base barely slips sideways,
  // so its odometry's lateral error per step is much smaller.
  double odom_sigma_lateral_m = 0.0001;
  double odom_sigma_lateral_rel = 0.002;
  // rotation sigma = floor + rel * |step rotation| (rad).
  double odom_sigma_rotation_rad = 0.001;
  double odom_sigma_rotation_rel = 0.01;
  // Huber scale of the odometry residuals, in sigmas.
  double huber_odometry = 3.0;
  // Estimate the wheel radii and base (only when every frame has wheel angles).
  bool estimate_wheels = true;
  // Weigh the wheel odometry's rotation residual in wheel-angle units, (b / r)
  // (th_base - th_wheels): right when the per-step rotation noise of the
  // wheels is large against the rotation per step and the camera's is small.
  // A drive without spins in place (sim calib-odom --spins 0): the wheel
  // base +3.0 % -> +0.4 %. With spins the plain residual is as good (their
  // 0.15 rad per frame dwarfs the noise; sim: -0.22 % plain, -0.40 % with
  // this), and on the synthetic drives of the tests this puts the yaw at
  // 0.11 deg instead of < 0.1 deg, so it is off by default.
  bool wheel_rotation_in_wheel_units = false;
  int max_iterations = 100;
  // Noise rounds: re-estimate each group's sigma from its residuals and
  // solve again, at most this often (0: the assumed sigmas, and the
  // covariance scaled by chi^2 / dof), until no scale moves more than
  // noise_tolerance (relative).
  // Each round is a Ceres solve (warm-started); a group whose assumed sigma
  // is far off may need several (sim drives: 3).
  int noise_rounds = 6;
  double noise_tolerance = 0.05;
  // Compute parameter sigmas (ceres::Covariance).
  bool compute_covariance = true;

  bool Check(std::string* why) const;
};

// Factors on the assumed sigmas of the residual groups.
struct NoiseScale {
  double corners = 1.0;
  double along = 1.0;     // odometry along the heading
  double across = 1.0;    // odometry across it
  double rotation = 1.0;  // odometry rotation
  NoiseScale operator*(const NoiseScale& o) const;
  double MaxRelativeChange() const;  // max |factor - 1|
};

struct OdomCameraRefinementResult {
  Rigid3 base_from_camera;
  MountAngles angles;                         // of base_from_camera
  Rigid3 odom_from_target;
  std::optional<WheelOdometryParams> wheels;  // when estimated
  std::vector<size_t> frames_used;            // indices of the frames with target poses
  std::vector<Rigid3> odom_from_base;         // refined, per used frame
  int num_corners = 0;
  double reprojection_rms_px = 0.0;
  double odometry_rms_translation_m = 0.0;    // per step, inv(B_i) B_j vs odometry
  double odometry_rms_rotation_deg = 0.0;
  bool covariance_ok = false;
  // 1 sigma: yaw, pitch, roll (deg); x, y (m); wheels rl, rr, b (m).
  Eigen::Vector3d sigma_angles_deg = Eigen::Vector3d::Constant(-1);
  Eigen::Vector2d sigma_xy_m = Eigen::Vector2d::Constant(-1);
  Eigen::Vector3d sigma_wheels_m = Eigen::Vector3d::Constant(-1);
  // The factors the noise rounds found on the assumed sigmas (the noise the
  // residuals show is the assumed sigma times this), and how many rounds ran.
  NoiseScale noise_scale;
  int noise_rounds = 0;
  int iterations = 0;                         // Ceres iterations, all rounds
  std::string solver_report;                  // Ceres' brief report
  std::vector<std::string> warnings;
};

// `frames` as for SelectMotionPairs (all frames, in order; cam_from_target
// and view set where the target was seen). `initial` from SolvePlanarHandEye.
OdomCameraRefinementResult RefineOdomCamera(const CameraModel& camera, const std::vector<RigFrame>& frames,
                                            const PlanarHandEyeResult& initial,
                                            const std::optional<WheelOdometryParams>& nominal_wheels,
                                            const OdomCameraRefinementOptions& options);

}  // namespace org::calib
