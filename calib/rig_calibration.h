#pragma once

// `org calib odom-camera` and `org calib ground` as library calls
// (apps/calib_rig_commands.cc binds the flags; tests call these).
//
// odom-camera: open the ORG sequence -> per frame detect the target
// (target.yaml: AprilGrid or checkerboard) and solve PnP with the bundle's
// intrinsics -> motion pairs (calib/motion_pairs.h) -> closed-form planar
// hand-eye (calib/planar_hand_eye.h) -> joint Ceres refinement
// (calib/odom_camera_refinement.h) -> T_base_camera (and the wheel
// parameters, when the recording has wheel angles) into calibration.yaml.
// The camera height is not observable from planar motion: it is
// --camera-height or the bundle's ground.distance (from `org calib ground`),
// and the summary says which. When the bundle's ground plane was measured by
// `org calib ground` it is kept and cross-checked; otherwise it is set from
// the new extrinsic (floor = base z = 0) so that the bundle stays consistent.
//
// ground: read ground_pairs.yaml -> camera motion from pose_a, pose_b and
// the bundle's T_base_camera -> calib/ground_from_pairs.h -> the ground
// section, cross-checked against T_base_camera (calib/ground_cross_check.h).
//
// Either order works from a bundle that has only the camera (formats.md
// s.3): ground first from pairs without poses (or before T_base_camera
// exists) needs --camera-height, and odom-camera then takes its height from
// ground.distance; odom-camera first needs --camera-height and derives the
// ground from T_base_camera, which a later `org calib ground` replaces by
// the measured plane. A tool that lacks a section says which one and which
// command writes it.
//
// Both write nothing when anything fails (degenerate motion or pairs, bad
// files); the bundle is replaced atomically with the other sections kept and
// a provenance entry (inputs, residuals, sigmas, date) added.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "calib/aprilgrid_detector.h"
#include "calib/checkerboard_detector.h"
#include "calib/ground_cross_check.h"
#include "calib/ground_from_pairs.h"
#include "calib/motion_pairs.h"
#include "calib/odom_camera_refinement.h"
#include "calib/planar_hand_eye.h"
#include "capture/dataset/sequence.h"

namespace org::calib {

struct CalibOdomCameraOptions {
  // The recording: a dataset root holding one sequence, or a sequence's image
  // folder ROOT/image/<split>/<scene>/<seq>.
  std::filesystem::path sequence;
  std::filesystem::path calibration;   // calibration.yaml, read and updated
  std::filesystem::path target;        // Kalibr target.yaml
  // Camera height above the floor (m); default: the bundle's ground.distance.
  std::optional<double> camera_height;
  // Report pictures; empty: "<calibration folder>/odom_camera_report".
  std::filesystem::path report_dir;
  // Frames with fewer detected corners are not used.
  int min_corners = 12;
  // Frames whose PnP reprojection RMS exceeds this (px) are not used.
  double max_pnp_rms_px = 2.0;
  // Warn when the estimated wheel base's 1 sigma exceeds this (relative).
  double max_wheel_base_sigma = 0.005;
  MotionPairOptions pairs;
  PlanarHandEyeOptions init;
  OdomCameraRefinementOptions refine;
  AprilgridDetectorOptions aprilgrid;
  CheckerboardDetectorOptions checkerboard;
  GroundCrossCheckOptions cross_check;
  // Compute and report, write nothing.
  bool dry_run = false;
  bool quiet = false;

  bool Check(std::string* why) const;
};

struct CalibOdomCameraResult {
  MotionPairSelection selection;
  PlanarHandEyeResult initial;
  OdomCameraRefinementResult refined;
  std::optional<GroundCrossCheck> cross_check;  // when the ground was measured by `org calib ground`
  std::string height_source;
  size_t frames = 0, frames_with_target = 0;
  std::vector<std::string> warnings;
  std::vector<std::filesystem::path> files_written;
  std::string summary;  // the console summary
};

// Corners of the target in one frame (the tests inject synthetic ones; the
// default detects target.yaml's board in the frame's image).
using TargetViewSource = std::function<TargetView(size_t frame_index, const Sequence& sequence)>;

// Throws UsageError for bad options, FormatError for bad files, org::Error
// for degenerate motion; writes nothing then.
CalibOdomCameraResult RunCalibOdomCameraImpl(const CalibOdomCameraOptions& options,
                                             const TargetViewSource& source = {});

struct CalibGroundOptions {
  std::filesystem::path pairs;         // ground_pairs.yaml (formats.md s.6)
  std::filesystem::path calibration;   // calibration.yaml, read and updated
  // Camera height (m) when the pairs file has no poses (d is then not measured).
  std::optional<double> camera_height;
  // Report picture; empty: "<calibration folder>/ground_report".
  std::filesystem::path report_dir;
  GroundFromPairsOptions solver;
  GroundCrossCheckOptions cross_check;
  bool dry_run = false;
  bool quiet = false;

  bool Check(std::string* why) const;
};

struct CalibGroundResult {
  GroundFromPairsResult estimate;
  std::optional<GroundCrossCheck> cross_check;  // when the bundle has T_base_camera
  std::vector<std::string> notes;
  std::vector<std::filesystem::path> files_written;
  std::string summary;
};

CalibGroundResult RunCalibGroundImpl(const CalibGroundOptions& options);

}  // namespace org::calib
