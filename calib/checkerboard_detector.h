#pragma once

// Detection of checkerboards (capture/dataset/calibration_target.h) with
// OpenCV's cv::findChessboardCornersSB (sector-based, sub-pixel accurate
// by construction), for a targetCols x targetRows grid of inner corners.
// Corners come back in OpenCV's order for cv::Size(targetCols, targetRows),
// which is Kalibr's point index r * targetCols + c. A view is all or
// nothing: findChessboardCornersSB only accepts complete boards.

#include <string>

#include <opencv2/core.hpp>

#include "calib/corner_observations.h"
#include "capture/dataset/calibration_target.h"

namespace org::calib {

struct CheckerboardDetectorOptions {
  // Let OpenCV normalise the image's contrast first.
  bool normalize_image = true;
  // OpenCV's CALIB_CB_EXHAUSTIVE (slower, finds boards in hard images).
  bool exhaustive = false;
  // OpenCV's CALIB_CB_ACCURACY (upsampled search, more accurate).
  bool accuracy = true;
  // Boards with a corner closer to the image border than this are dropped (px).
  double border_margin_px = 2.0;

  bool Check(std::string* why) const;
};

// Empty view (no corners) when the board is not found.
TargetView DetectCheckerboard(const cv::Mat& image, const CalibrationTarget& target,
                              const CheckerboardDetectorOptions& options = {}, const std::string& name = "");

}  // namespace org::calib
