#pragma once

// The floor plane in the camera frame from floor point pairs marked in two
// images (the paper's pre-calibration, section 3.2; formats.md s.6).
//
// Camera a and camera b are the same camera at two robot poses, with
// cam_b_from_cam_a = [R | t]. A floor point X_a (camera a frame) lies on
// n . X + d = 0 (formats.md s.3: n up, d > 0 the camera height), so its
// normalised image in b is
//
//   x_b ~ G x_a,   G = R - t n^T / d           (pixels: H = K G K^-1).
//
// Steps:
//  1. Undistort the pixels; refuse collinear points (G is undetermined).
//  2. H from the pairs: DLT for 4, RANSAC on the transfer error for > 4,
//     least squares on the inliers (cv::findHomography).
//  3. Decompose (Malis & Vargas 2007, cv::decomposeHomographyMat): up to 4
//     (R, t/d, n); near-pure rotation (t/d ~ 0) is refused, the robot must
//     translate. Keep those in front of both cameras
//     (cv::filterHomographyDecompByVisibleRefpoints on normalised undistorted
//     CV_32FC2 points); usually two survive.
//  4. Pick one: with the motion known from odometry, the decomposition whose
//     R and t direction agree with it (a planar robot also has the rotation
//     axis parallel to n and t perpendicular to n); else the stated
//     assumption that the normal is the one closest to `prior_normal`
//     (default: camera -y, i.e. a camera looking ahead with its image y down).
//  5. d: from the known motion, d = |t|^2 / (t . (t/d)); else a given distance.
//  6. With the motion known, refine n (unit sphere) and d by minimising the
//     transfer error a -> b of the inlier pairs in undistorted pixels,
//     whitened by the covariance that the marking noise gives it (Ceres,
//     Huber loss; the weights are recomputed once at the solution):
//       r_i = h(G u_a) - u_b,   Cov(r_i) = s^2 A_i A_i^T,
//       A_i = d r_i / d(marked pixels a_i, b_i)   (2 x 4, numerically),
//     s the noise of every marked coordinate (uniform +-1 px: 1/sqrt(3)).
//  7. Sigma: the whitened residuals are 2 independent ones per pair, so
//       s^2 = sum_i r_i^T (A_i A_i^T)^-1 r_i / (2 N - 3)
//     (3 unknowns: n's 2 tangent directions and d), and
//       Cov(n, d) = s^2 (J^T J)^-1,  J of the whitened residuals.
//     The reported normal sigma is the RMS angle, sqrt of the trace of n's
//     2 x 2 tangent block. The motion from odometry is taken as exact: its
//     error is not in these sigmas. (The symmetric transfer error, reported
//     per pair, counts every pair's noise twice: a and b errors are the
//     same error seen from both sides, so it must not be used for sigma.)
//
// Errors (org::Error, nothing to write): fewer than 4 pairs, collinear
// points, identical poses, near-pure rotation, no decomposition agreeing
// with the odometry.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "capture/dataset/ground_pairs.h"
#include "core/camera_model.h"
#include "core/ground_plane.h"
#include "core/rigid3.h"

namespace org::calib {

struct GroundFromPairsOptions {
  // RANSAC inlier threshold on the transfer error a -> b (undistorted px).
  double ransac_threshold_px = 3.0;
  // RANSAC iterations (OpenCV's maxIters) for more than 4 pairs.
  int ransac_iterations = 2000;
  // Known camera translation below this (m) means the two poses are the same.
  double min_translation_m = 0.02;
  // |t/d| below this: near-pure rotation, no normal can be recovered.
  double min_translation_over_distance = 0.01;
  // A decomposition whose R differs from the odometry's by more than this
  // (deg), or whose t direction by more than `max_translation_angle_deg`,
  // does not agree with the odometry.
  double max_rotation_disagreement_deg = 5.0;
  double max_translation_angle_deg = 30.0;
  // Points whose spread across the line through them is below this fraction
  // of their spread along it are collinear.
  double min_spread_ratio = 0.02;
  // Huber scale of the refinement (px).
  double huber_px = 2.0;
  // Refine n and d by transfer error (needs the motion).
  bool refine = true;
  // Without odometry: pick the normal closest to this (camera frame, up).
  Eigen::Vector3d prior_normal = Eigen::Vector3d(0, -1, 0);

  bool Check(std::string* why) const;
};

// Pairs are org::GroundPointPair (capture/dataset/ground_pairs.h): distorted
// pixels in image a and image b, as marked.

struct GroundFromPairsInput {
  CameraModel camera;
  std::vector<GroundPointPair> pairs;
  // The camera motion between the two images when the robot poses are known
  // (odometry + T_base_camera): cam_b_from_cam_a.
  std::optional<Rigid3> cam_b_from_cam_a;
  // Without the motion, d cannot be recovered: the caller gives it (e.g.
  // measured by hand, as the paper does).
  std::optional<double> known_distance;
};

// One decomposition of the homography, in the suite's convention.
struct HomographyDecomposition {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // R of cam_b_from_cam_a
  Eigen::Vector3d translation_over_distance = Eigen::Vector3d::Zero();  // t / d
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // n in camera a, up (towards the camera)
  bool visible = false;         // passed the visibility test
  double rotation_error_deg = -1;     // vs odometry (-1: no odometry)
  double translation_angle_deg = -1;  // vs odometry
};

struct GroundFromPairsResult {
  GroundPlane ground;                 // in the camera frame (camera a)
  Eigen::Matrix3d homography = Eigen::Matrix3d::Identity();  // undistorted px, a -> b
  std::vector<double> residual_px;    // per pair: symmetric transfer error (px)
  std::vector<bool> inlier;           // per pair
  int num_inliers = 0;
  double rms_px = 0.0;                // over inliers
  std::vector<HomographyDecomposition> decompositions;
  int chosen = -1;                    // index into decompositions
  std::string selection;              // how it was chosen, for the report
  bool distance_from_motion = false;  // d recovered from the known motion
  bool refined = false;
  double normal_sigma_deg = -1;       // 1 sigma (RMS angle) of the normal's direction (-1: unknown)
  double distance_sigma_m = -1;       // 1 sigma of d
  double pixel_sigma_px = -1;         // marking noise per coordinate estimated from the residuals
  int sigma_dof = 0;                  // its degrees of freedom, 2 * inliers - 3
  std::vector<std::string> warnings;
};

// Throws org::Error on degenerate input (see above); never returns a plane
// that failed its own checks.
GroundFromPairsResult EstimateGroundFromPairs(const GroundFromPairsInput& input, const GroundFromPairsOptions& options);

// The symmetric transfer error (px) of one pair under homography H (undistorted
// pixels a -> b): sqrt((|H a - b|^2 + |H^-1 b - a|^2) / 2).
double SymmetricTransferError(const Eigen::Matrix3d& H, const Eigen::Vector2d& undistorted_a,
                              const Eigen::Vector2d& undistorted_b);

}  // namespace org::calib
