#pragma once

// Expected pixel error of the calibrated projection across the image, from
// the intrinsics' covariance (what mrcal calls projection uncertainty).
//
// For a pixel u, take the ray r = Unproject(u) of the calibrated camera,
// fixed in the camera frame. Its projection with perturbed intrinsics
// theta + dtheta moves by J dtheta, J = d Project(r) / d theta (2 x P,
// autodiff, calib/reprojection_cost.h). With the parameter covariance
// Sigma, the pixel displacement has covariance C = J Sigma J^T; we report
// sigma_px(u) = sqrt(lambda_max(C)), the 1-sigma error along its worst
// direction. This ignores the freedom of the camera's rotation relative to
// the target (which absorbs part of the principal point's uncertainty), so
// it is conservative near the image centre.

#include <filesystem>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/camera_model.h"

namespace org::calib {

struct ProjectionUncertaintyOptions {
  // Grid cells across the image width (height follows the aspect ratio).
  int grid_cols = 64;
  bool Check(std::string* why) const;
};

struct ProjectionUncertainty {
  cv::Mat sigma_px;          // CV_64FC1, grid_rows x grid_cols, cell centres
  double cell_size_px = 0;   // image pixels per grid cell
  double min_px = 0, max_px = 0, centre_px = 0, corner_px = 0;  // summary
};

// `covariance`: P x P covariance of [fx fy cx cy distortion...] (pixel units
// for fx..cy), P = 4 + camera.distortion.size().
ProjectionUncertainty ComputeProjectionUncertainty(const CameraModel& camera, const Eigen::MatrixXd& covariance,
                                                   const ProjectionUncertaintyOptions& options = {});

// A colour heat map of the uncertainty at the camera's resolution (turbo
// colour map, 0 .. max), with a legend of the scale in pixels.
cv::Mat DrawProjectionUncertainty(const ProjectionUncertainty& u, int width, int height);

}  // namespace org::calib
