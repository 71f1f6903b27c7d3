#pragma once

// Stage 6c: per-pixel evidence that what a pixel shows lies below the floor
// (a reflection on a glossy floor), from a plane sweep of the pair, for the
// map: an obstacle's box that spills onto its mirror image paints those
// pixels too, as their colour is the obstacle's (map_refinement.h).
//
// The homography of the plane parallel to the floor at height h is the
// floor's with the camera's height c replaced by c - h (ground_plane.h: the
// plane n . X + (d - h) = 0). Warping frame s onto frame t by it aligns
// whatever lies at that height. For each height the absolute grey-level
// difference between t and the warped s is averaged over a window; at each
// pixel
//   r_below = min over the heights h < 0 of that residual,
//   r_other = min over the heights h >= 0 (the floor and above),
//   e = clamp((r_other - r_below) / tau, 0, 1),
// box-smoothed over `smoothing` px: e ~ 1 where the pixel's texture moves
// as if it lay below the floor, 0 where it moves like the floor or an
// obstacle, and 0 where there is no texture to tell (a flat reflection
// keeps its weights). The map multiplies each box's weights by 1 - e
// before the area opening, so the cut does not leave specks.
//
// Distorted cameras: the pixels are undistorted, mapped and distorted back
// (cv::remap through the camera model); without distortion a perspective
// warp does the same.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/camera_model.h"

namespace org::detect {

struct PlaneSweepOptions {
  // On by default (MapOptions): chosen on validation renders (issue 15
  // note, session 12); the map's colour refinement applies it.
  bool enabled = true;
  // Heights of the planes (m above the floor; < 0 below it). At least one
  // below and one at or above.
  std::vector<double> heights = {-0.3, -0.15, -0.08, -0.04, 0.0, 0.04, 0.08, 0.15, 0.3};
  int window = 9;      // px (odd): the residuals' box filter
  float tau = 6.f;     // grey levels: r_other - r_below giving full evidence
  int smoothing = 15;  // px (odd; 1 = none): the evidence's box filter
  bool Check(std::string* why) const;
};

// A plane's height and its homography (undistorted pixels of t -> s).
struct PlaneHomography {
  double height = 0;
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
};

// The undistorted pixel of every pixel of an image of `size` (CV_32FC2),
// computed once per frame for all the planes; empty without distortion.
cv::Mat UndistortedGrid(const CameraModel& camera, cv::Size size);

// Frame s sampled where `H` maps each pixel of t (8-bit or float gray in,
// CV_32F out, t's size), through `camera`'s distortion when it has one
// (`undistorted`: UndistortedGrid(camera, size_t), computed here if empty).
cv::Mat WarpByPlane(const cv::Mat& gray_s, const Eigen::Matrix3d& H, const CameraModel& camera, cv::Size size_t,
                    const cv::Mat& undistorted = cv::Mat());

// e in [0, 1] (CV_32F, t's size) from the two frames' gray images (working
// resolution) and the planes' homographies.
cv::Mat BelowFloorEvidence(const cv::Mat& gray_t, const cv::Mat& gray_s, const std::vector<PlaneHomography>& planes,
                           const CameraModel& camera, const PlaneSweepOptions& options);

}  // namespace org::detect
