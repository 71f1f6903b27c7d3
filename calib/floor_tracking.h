#pragma once

// Floor correspondences between two frames, for `org calib check`
// (calib/bundle_check.h): what the images show the floor doing.
//
// 1. The floor of frame t: the label image's floor pixels (1) when the frame
//    is labelled, eroded so that the rims of obstacles are left out; else
//    every pixel whose ray meets the bundle's ground plane in front of the
//    camera within max_range_m (the image below the horizon).
// 2. Corners on that floor with enough texture: Shi-Tomasi's smaller
//    eigenvalue of the structure tensor must exceed min_texture_snr times
//    what sensor noise alone gives (the noise sigma is estimated from the
//    image: Immerkaer's Laplacian-difference operator, median instead of
//    mean so that texture edges do not inflate it). An untextured floor has
//    no such corners, whatever its noise.
// 3. Frame s is warped into t by the predicted floor homography H
//    (W(x) = I_s(H x), through the lens model), so that the floor of a
//    nearly right bundle lines up and keeps its scale however far the robot
//    drove. Pyramidal Lucas-Kanade tracks each corner x from t into W to
//    x + dx, then back; tracks whose round trip misses by more than
//    max_forward_backward_px are dropped. The floor point went to
//    x_s = H (x + dx) in s (undistorted pixels).
// Reflections are tracked too: they move like points below the floor; the
// caller separates them (calib/bundle_check.h fits one homography robustly).

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/camera_model.h"
#include "core/ground_plane.h"

namespace org::calib {

struct FloorTrackingOptions {
  // At most this many corners per frame.
  int max_features = 1000;
  // Minimum distance between corners (px).
  double min_distance_px = 4.0;
  // Structure tensor window (px).
  int block_size = 5;
  // A corner's smaller eigenvalue must exceed this many times the noise's.
  double min_texture_snr = 25.0;
  // Lucas-Kanade window (px) and pyramid levels.
  int window_px = 21;
  int pyramid_levels = 3;
  // Forward-backward round trip limit (px).
  double max_forward_backward_px = 1.0;
  // Without labels: floor within this distance of the camera (m).
  double max_range_m = 8.0;
  // Pixels this close to the image border are not used.
  int border_px = 8;
  // Erosion of the labelled floor (px).
  int label_erosion_px = 3;

  bool Check(std::string* why) const;
};

// 8-bit mask (255 = floor) of frame t; `labels` may be empty.
cv::Mat FloorMask(const CameraModel& camera, const GroundPlane& ground, const cv::Mat& labels,
                  const FloorTrackingOptions& options);

// Sensor noise sigma (grey levels) of an 8-bit grey image.
double EstimateNoiseSigma(const cv::Mat& gray);

// Undistorted pixel of every pixel of the camera (CV_32FC2), computed once
// per camera (undistortion is iterative).
cv::Mat UndistortedPixelGrid(const CameraModel& camera);

struct WarpedFrame {
  cv::Mat image;  // like image_s, seen from t through H
  cv::Mat valid;  // 8-bit, 255 where H x falls inside image s
};
// out(x) = image_s(Distort(H Undistort(x))) for every pixel x of t.
WarpedFrame WarpByHomography(const cv::Mat& image_s, const CameraModel& camera, const cv::Mat& undistorted_grid,
                             const Eigen::Matrix3d& h);

struct FloorTracks {
  std::vector<Eigen::Vector2d> in_t, in_s;  // undistorted pixels, one pair per track
  std::vector<Eigen::Vector2d> raw_t;       // the same tracks in t, as seen (distorted) pixels
  int corners = 0;                          // textured floor corners found in t
  double noise_sigma = 0;                   // of frame t (grey levels)
};

// Tracks floor corners of gray_t into `warped_s` (frame s warped by
// `h_pred`, which maps undistorted pixels of t to s: core/ground_homography.h).
FloorTracks TrackFloor(const cv::Mat& gray_t, const WarpedFrame& warped_s, const cv::Mat& floor_mask_t,
                       const CameraModel& camera, const Eigen::Matrix3d& h_pred, const FloorTrackingOptions& options);

}  // namespace org::calib
