#pragma once

// The classical baseline for the ground homography: estimate H (frame t ->
// frame s, undistorted pixels) from feature matches between the two images
// instead of from odometry and the calibrated ground plane.
//
//   1. keypoints + descriptors (SIFT by default, ORB optional) in both images,
//      only where the floor can be: below the horizon of the calibrated
//      ground plane (rays with n . r < 0 hitting the floor within
//      `max_floor_distance_m`) or, without a calibration, the lower
//      `lower_fraction` of the image;
//   2. 2-nearest-neighbour matching with Lowe's ratio test;
//   3. undistortion of the matched pixels (when a camera model is given);
//   4. cv::findHomography with RANSAC (reprojection threshold in pixels).
//
// On a matte textured floor this recovers the ground homography. On a glossy
// floor many matches lie on reflections (which move like points below the
// floor, not on it) and on obstacles, and texture-poor floors give few
// matches: RANSAC then locks on a wrong plane or fails — the paper's reason
// to take H from odometry. Failures are returned, not thrown.

#include <optional>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/camera_model.h"
#include "core/ground_plane.h"

namespace org::eval {

enum class FeatureType { kSift, kOrb };

struct FeatureHomographyOptions {
  FeatureType features = FeatureType::kSift;
  int max_features = 3000;             // per image
  double ratio = 0.75;                 // Lowe's ratio test
  double ransac_threshold_px = 3.0;    // at full resolution
  int ransac_max_iterations = 2000;
  double ransac_confidence = 0.995;
  int min_inliers = 12;                // fewer: failure
  int max_width = 960;                 // images wider are downscaled for detection (0 = never)
  double max_floor_distance_m = 8.0;   // floor region: rays hitting the floor closer than this
  double lower_fraction = 0.5;         // floor region without a calibration: the lower part
  bool Check(std::string* why) const;
};

struct FeatureHomographyResult {
  bool ok = false;
  std::string failure;                   // why not, when !ok
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();  // undistorted full-size px, t -> s
  int keypoints_t = 0, keypoints_s = 0;
  int matches = 0;                       // after the ratio test
  int inliers = 0;                       // RANSAC inliers
  double milliseconds = 0;
};

// The floor region mask (CV_8U, 255 = may be floor) for an image of `size`.
cv::Mat FloorRegionMask(cv::Size size, const FeatureHomographyOptions& options,
                        const CameraModel* camera, const GroundPlane* ground);

// `camera` and `ground` may be null (then: lower part of the image, no undistortion).
FeatureHomographyResult EstimateHomographyFromFeatures(const cv::Mat& bgr_t, const cv::Mat& bgr_s,
                                                       const FeatureHomographyOptions& options = {},
                                                       const CameraModel* camera = nullptr,
                                                       const GroundPlane* ground = nullptr);

// Mean distance (px) between where two homographies send the pixels of a
// grid over `region` (CV_8U mask; empty = whole image of `size`): how far an
// estimate is from the true ground homography where it matters.
double HomographyDiscrepancy(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b, cv::Size size,
                             const cv::Mat& region = cv::Mat(), int grid_step = 8);

}  // namespace org::eval
