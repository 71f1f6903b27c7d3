#pragma once

// `org calib intrinsics` and `org calib target-pdf` as library calls
// (apps/calib_intrinsics_commands.cc binds the flags; tests call these).
//
// Intrinsics pipeline: read target.yaml -> enumerate the input (image
// folder, video, ORG sequence) -> per frame: skip near-duplicates, detect
// (AprilGrid or checkerboard), keep or drop (too few corners, too similar)
// -> SolveIntrinsics -> projection uncertainty -> report (console summary,
// PNGs) -> camera section of calibration.yaml (+ provenance) -> optional ROS
// / Kalibr exports. Nothing is written when any step before the output
// fails (no target found, wrong target.yaml, solver failure).

#include <filesystem>
#include <string>
#include <vector>

#include "calib/aprilgrid_detector.h"
#include "calib/checkerboard_detector.h"
#include "calib/intrinsics_report.h"
#include "calib/intrinsics_solver.h"
#include "calib/projection_uncertainty.h"
#include "calib/target_render.h"
#include "calib/view_selection.h"

namespace org::calib {

struct CalibIntrinsicsOptions {
  std::filesystem::path input;         // images folder, video, or ORG dataset / sequence folder
  std::filesystem::path target;        // Kalibr target.yaml
  std::filesystem::path output;        // calibration.yaml, created or updated
  // Report images; empty: "<output folder>/intrinsics_report".
  std::filesystem::path report_dir;
  std::filesystem::path export_ros;    // optional ROS camera_info YAML
  std::filesystem::path export_kalibr; // optional Kalibr camchain YAML
  std::string camera_name = "camera";  // ROS camera_name / Kalibr topic "/<name>/image_raw"
  std::string model = "pinhole-radtan";
  IntrinsicsSolverOptions solver;
  AprilgridDetectorOptions aprilgrid;
  CheckerboardDetectorOptions checkerboard;
  ViewSelectionOptions selection;
  ProjectionUncertaintyOptions uncertainty;
  // Fail (write nothing) when the final RMS exceeds this (px): a wrong
  // target.yaml (tagCols, tagSize) or a wrong model shows up here.
  double max_rms_px = 3.0;
  bool quiet = false;                  // no progress lines

  bool Check(std::string* why) const;
};

struct CalibIntrinsicsResult {
  IntrinsicsSolution solution;
  CoverageCheck coverage;
  ProjectionUncertainty uncertainty;   // empty grid when no covariance
  size_t frames_read = 0;
  size_t frames_skipped_similar = 0;
  std::vector<std::pair<std::string, std::string>> frames_dropped;  // name, why
  std::vector<TargetView> views;       // kept, in input order
  std::vector<std::filesystem::path> files_written;
  double detection_seconds = 0, solve_seconds = 0;
  std::string summary;                 // the console summary
};

// Throws UsageError for bad options, FormatError for a bad target.yaml or
// bundle, org::Error when no target is found; writes nothing then.
CalibIntrinsicsResult RunCalibIntrinsicsImpl(const CalibIntrinsicsOptions& options);

struct TargetPdfOptions {
  std::filesystem::path target;  // Kalibr target.yaml
  std::filesystem::path output;  // .pdf or .png
  TargetPrintOptions print;
  bool Check(std::string* why) const;
};
// Returns a one-line summary ("wrote board.pdf: aprilgrid ..., 0.70 x 0.70 m").
std::string RunTargetPdfImpl(const TargetPdfOptions& options);

}  // namespace org::calib
