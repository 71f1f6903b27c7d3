#pragma once

// Camera intrinsics from views of a planar target: Zhang initialisation,
// then a Ceres bundle adjustment over the intrinsics and every view's pose.
//
// Objective (pixels): sum over inlier corners c of view v of
//   rho(|Project(K, d; camera_from_target_v * P_c) - u_c|^2)
// with rho the robust loss (none, Huber or Cauchy with scale s px). After
// each solve, corners whose error norm exceeds k * sigma are rejected and the
// problem is solved again (at most max_rejection_rounds), where sigma is the
// robust per-axis standard deviation of the inlier errors, median(|e|) /
// sqrt(2 ln 2) (the median of a Rayleigh distribution).
//
// Parameter uncertainty: ceres::Covariance of the final problem (inliers),
// scaled by the residual variance sigma^2 = sum |e|^2 / (2 N - P), so the
// 1-sigma values are those of the fitted noise level.
//
// RMS figures are true RMS: sqrt(mean over corners of |e|^2), |e| the 2D
// error norm in pixels (OpenCV's calibrateCamera return value is the same
// figure; Kalibr prints the mean and std of the per-axis errors instead).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "calib/corner_observations.h"
#include "calib/zhang_initialization.h"
#include "core/camera_model.h"
#include "core/rigid3.h"

namespace org::calib {

enum class RobustLoss { kNone, kHuber, kCauchy };
std::string RobustLossToString(RobustLoss loss);
// "none", "huber", "cauchy"; throws UsageError otherwise.
RobustLoss RobustLossFromString(const std::string& name);

struct IntrinsicsSolverOptions {
  // Camera model to fit.
  CameraModelType model = CameraModelType::kPinholeRadtan;
  // pinhole-radtan only: also estimate k3 (5 coefficients instead of 4).
  bool radtan_k3 = false;
  // Robust loss on each corner's squared error, and its scale (pixels).
  RobustLoss loss = RobustLoss::kHuber;
  double loss_scale_px = 1.0;
  // Iterative k-sigma rejection of corners.
  bool reject_outliers = true;
  double outlier_k_sigma = 5.0;
  int max_rejection_rounds = 5;
  // Warn when more than this fraction of corners is rejected.
  double outlier_warn_fraction = 0.03;
  // Views left with fewer inlier corners are dropped from the solution.
  int min_corners_per_view = 8;
  // Levenberg-Marquardt iterations per solve.
  int max_iterations = 200;
  // Parameter standard deviations from the covariance.
  bool compute_covariance = true;
  // Threads for Ceres.
  int num_threads = 2;

  bool Check(std::string* why) const;
  // Number of distortion coefficients fitted (radtan 4 or 5, equidistant 4).
  int NumDistortion() const;
};

struct ViewSolution {
  std::string name;
  bool used = false;              // false: dropped (see drop_reason)
  std::string drop_reason;
  Rigid3 camera_from_target;
  int num_corners = 0;            // detected
  int num_rejected = 0;           // removed as outliers
  double rms_px = 0.0;            // true RMS over the view's inlier corners
  double max_error_px = 0.0;
};

struct CornerResidual {
  int view = 0;                   // index into the input views
  int corner = 0;                 // index into the view's corners
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // observed
  Eigen::Vector2d error = Eigen::Vector2d::Zero();  // projected - observed
  bool inlier = true;
};

struct IntrinsicsSolution {
  CameraModel camera;
  CameraModel initial_camera;     // from the closed-form initialisation
  ZhangMethod init_method = ZhangMethod::kGuess;
  // [fx fy cx cy distortion...], their names, 1-sigma and covariance.
  std::vector<std::string> parameter_names;
  std::vector<double> parameters;
  std::vector<double> sigmas;     // empty when the covariance failed
  Eigen::MatrixXd covariance;     // of the intrinsics block
  bool covariance_ok = false;
  std::vector<ViewSolution> views;
  std::vector<CornerResidual> residuals;  // every corner of the used views
  double rms_px = 0.0;            // true RMS over all inlier corners
  double residual_sigma_px = 0.0; // per-axis noise level used to scale the covariance
  int num_corners = 0;            // in used views
  int num_rejected = 0;
  int num_views_used = 0;
  int rejection_rounds = 0;
  int iterations = 0;             // LM iterations, all solves together
  std::vector<std::string> warnings;
};

// Throws org::Error when fewer than 1 view can be used (no view with enough
// corners or no pose could be initialised).
IntrinsicsSolution SolveIntrinsics(const std::vector<TargetView>& views, int width, int height,
                                   const IntrinsicsSolverOptions& options);

}  // namespace org::calib
