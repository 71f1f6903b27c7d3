#pragma once

// Pictures of the rig calibrations, for people to look at (PNG):
//  - the odometry-camera drive seen from above: the base path from odometry
//    against the refined path (camera-consistent), the camera centres and
//    the target, with a metre grid;
//  - the ground pairs: image a and image b side by side, each marked point,
//    its transfer into the other image by the estimated homography, the
//    residual in pixels, and RANSAC outliers in red.

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "capture/dataset/ground_pairs.h"
#include "core/camera_model.h"
#include "core/rigid3.h"

namespace org::calib {

// Top-down plot (x right, y up in the picture = odometry x, y), size x size px.
cv::Mat DrawDrivePlot(const std::vector<Rigid3>& odometry_path, const std::vector<Rigid3>& refined_path,
                      const Rigid3& base_from_camera, const Rigid3& odom_from_target, int size = 800);

// Side-by-side picture of the pairs. `image_a`/`image_b` may be empty (a grey
// canvas of the camera's size is used). H maps undistorted pixels a -> b.
cv::Mat DrawGroundPairs(const cv::Mat& image_a, const cv::Mat& image_b, const CameraModel& camera,
                        const std::vector<GroundPointPair>& pairs, const Eigen::Matrix3d& H,
                        const std::vector<bool>& inlier, const std::vector<double>& residual_px);

}  // namespace org::calib
