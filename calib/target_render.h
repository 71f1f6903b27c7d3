#pragma once

// Drawing calibration targets (capture/dataset/calibration_target.h):
// printable boards at true scale (PDF, vector; PNG at a given DPI) and
// synthetic camera views of a board, for tests and benchmarks.
//
// Board drawing: the black pattern (tags' 10x10 bits with Kalibr's 2-bit
// border and tag36h11 data, corner squares; or checkerboard squares) on
// white, plus a white margin. Target frame x right, y up (the printed face).
//
// Synthetic view: for every pixel (supersampled), the ray of the camera
// model is intersected with the board plane z = 0 (target_from_camera) and
// the board texture is sampled bilinearly; pixels that miss the board are
// background grey. The supersampled image is area-averaged to the camera's
// resolution, so edges are anti-aliased as a real lens and sensor would.

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "capture/dataset/calibration_target.h"
#include "core/camera_model.h"
#include "core/rigid3.h"

namespace org::calib {

// A raster of the board: pixel (u, v) centre is at target
// x = x_min + (u + 0.5) / px_per_m, y = y_max - (v + 0.5) / px_per_m.
struct TargetRaster {
  cv::Mat image;  // 8-bit gray
  double px_per_m = 0;
  double x_min = 0, y_max = 0;
};

// The board with a white margin of `margin_m` around Extent().
TargetRaster RasterizeTarget(const CalibrationTarget& target, double px_per_m, double margin_m);

// Black rectangles of the pattern, in target coordinates (m).
std::vector<TargetRect> TargetBlackRects(const CalibrationTarget& target);

struct TargetPrintOptions {
  // White margin around the pattern (m).
  double margin_m = 0.02;
  // PNG only: resolution (dots per inch).
  double dpi = 300;
  bool Check(std::string* why) const;
};

// Writes a printable board: .pdf (vector, page = pattern + margin, true
// scale) or .png (at options.dpi). Atomic; throws UsageError on another
// extension.
void WriteTargetPrintout(const CalibrationTarget& target, const std::filesystem::path& path,
                         const TargetPrintOptions& options = {});
// The PDF document as bytes (for tests).
std::string TargetPdf(const CalibrationTarget& target, double margin_m);

struct TargetViewRenderOptions {
  int supersample = 2;        // per axis
  int background = 128;       // grey where the rays miss the board
  double blur_sigma_px = 0;   // Gaussian blur after downsampling
  double noise_sigma = 0;     // additive Gaussian noise (grey levels)
  unsigned seed = 1;          // noise seed
};

// 8-bit gray image of the board seen by `camera` at camera_from_target.
cv::Mat RenderTargetView(const CalibrationTarget& target, const CameraModel& camera,
                         const Rigid3& camera_from_target, const TargetViewRenderOptions& options = {});

}  // namespace org::calib
