#pragma once

// Pose of a planar target in one view (PnP), shared by the intrinsics solver
// and the odometry-camera calibration.
//
// Given a calibrated camera and a view's corners (target points with z = 0),
// returns camera_from_target such that p_in_cam = camera_from_target * p_in_target.
// The corners are undistorted to normalised coordinates first, then solved
// with OpenCV's iterative PnP (from the homography's pose, or from `guess`),
// and refined by Levenberg-Marquardt on the reprojection error.

#include <optional>

#include "calib/corner_observations.h"
#include "core/camera_model.h"
#include "core/rigid3.h"

namespace org::calib {

// nullopt when the view has fewer than 4 corners or PnP fails or puts the
// target behind the camera.
std::optional<Rigid3> EstimateCameraFromTarget(const CameraModel& camera, const TargetView& view,
                                               const std::optional<Rigid3>& guess = std::nullopt);

// RMS (pixels, sqrt of the mean squared 2D error) of the view's corners
// reprojected with `camera` at `camera_from_target`.
double ViewReprojectionRms(const CameraModel& camera, const TargetView& view, const Rigid3& camera_from_target);

}  // namespace org::calib
