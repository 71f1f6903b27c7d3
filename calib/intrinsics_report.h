#pragma once

// What a person reads after `org calib intrinsics`: a console summary and
// diagnostic images.
//
// Summary: overall RMS, per-view RMS (true RMS of the 2D error norm over the
// view's inlier corners), parameters +- 1 sigma, dropped views and rejected
// corners, initialisation, warnings.
//
// Images (PNG, in the report folder):
//   reprojection_errors.png  scatter of every corner's error vector (inliers by
//                            view colour, rejected corners red), RMS circle;
//   per_view_errors.png      bar chart of per-view RMS, overall RMS line;
//   coverage.png             where corners fell in the image, 3x3 zone counts;
//   undistorted.png          an input frame and its undistortion side by side;
//   uncertainty.png          projection uncertainty heat map
//                            (calib/projection_uncertainty.h).
//
// Coverage checks (warnings): every image corner zone (the outer 15 % of
// width and height at each of the four image corners) must hold corners,
// and the views must include tilt: at least one view with the target's
// normal more than 25 degrees from the optical axis, and tilts about both
// image axes.

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "calib/corner_observations.h"
#include "calib/intrinsics_solver.h"
#include "calib/projection_uncertainty.h"

namespace org::calib {

struct CoverageCheck {
  int zone_counts[3][3] = {{0}};     // inlier corners per 3x3 zone of the image
  bool image_corners_covered = true;
  double max_tilt_deg = 0;           // largest angle between target normal and optical axis
  double max_tilt_x_deg = 0;         // about the image x axis
  double max_tilt_y_deg = 0;         // about the image y axis
  std::vector<std::string> warnings;
};

CoverageCheck CheckCoverage(const IntrinsicsSolution& solution, const std::vector<TargetView>& views);

// The console summary (several lines, no trailing newline).
std::string FormatIntrinsicsSummary(const IntrinsicsSolution& solution, const CoverageCheck& coverage,
                                    const ProjectionUncertainty* uncertainty);

// Diagnostic images.
cv::Mat DrawReprojectionScatter(const IntrinsicsSolution& solution, int size_px = 800);
cv::Mat DrawPerViewErrors(const IntrinsicsSolution& solution, int width = 1000, int height = 500);
cv::Mat DrawCoverage(const IntrinsicsSolution& solution, const std::vector<TargetView>& views);
// `image` (gray or BGR) next to its undistortion with `camera` (same K).
cv::Mat DrawUndistorted(const cv::Mat& image, const CameraModel& camera);

// Writes the five images into `dir` (created); returns their paths.
// `example` may be empty (then no undistorted.png), `uncertainty` null.
std::vector<std::filesystem::path> WriteIntrinsicsReport(const std::filesystem::path& dir,
                                                         const IntrinsicsSolution& solution,
                                                         const std::vector<TargetView>& views,
                                                         const cv::Mat& example,
                                                         const ProjectionUncertainty* uncertainty);

}  // namespace org::calib
