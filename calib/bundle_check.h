#pragma once

// `org calib check ROOT`: does this calibration bundle agree with what this
// robot's recordings show on the floor?
//
// Per sequence of the root (optionally of one split):
//  1. Frame pairs (t, s = t - k): for a spread of frames t, the latest
//     earlier frame s from which the base moved at least min_translation_m
//     (and at most max_gap frames back). Turns in place are not enough: a
//     rotation moves the floor and its mirror images alike (only the small
//     translation of the camera's lever arm tells them apart).
//  2. The bundle's floor homography H (formats.md s.4, core/
//     ground_homography.h) from the odometry poses, T_base_camera and the
//     ground plane; frame s is warped into t by it.
//  3. What the images show (calib/floor_tracking.h): textured corners on
//     t's floor (labels where the frame has them, else below the horizon),
//     tracked into the warped s, i.e. where each floor point really went.
//     Planes are fitted to those tracks one after the other (sequential
//     RANSAC, at most max_planes); the floor is the plane whose motion is
//     nearest (median over its tracks) to the bundle's prediction. On a
//     glossy floor the mirror images of walls are planes too, often with
//     the strongest texture, but virtual ones below the floor, whose
//     parallax is of the order of the floor's own motion, beyond what a
//     calibration error of a degree or a few centimetres gives; obstacles
//     and stray reflections fit no plane.
//  4. The residual: the median over the floor tracks of | H x_t - x_s |
//     (undistorted px), the bundle's prediction against the floor's real
//     motion (the median, as some reflection tracks close to the floor's
//     motion pass for floor). Over all pairs of the sequence it decides:
//     pass at most max_residual_px,
//     else fail; undecidable when fewer than min_pairs pairs have
//     min_inliers floor tracks spread over min_spread_fraction of the image
//     (an untextured floor is never a pass).
//  5. Failures are explained: each one-parameter change of the bundle
//     (calib/bundle_perturbation.h: pitch, roll, yaw of the mount, height,
//     x / y offset) is fitted to the inlier tracks of all pairs (a scan of
//     its range, then golden-section search, on a robust Cauchy cost of
//     scale 1 px); the one with the smallest cost is the likeliest cause,
//     with its size and the residual it leaves.
//  6. A picture per sequence (report_dir/<split>_<scene>_<seq>.png): frame
//     s warped by the bundle's H beside frame t and their difference on the
//     floor, for the pair of median residual.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "calib/bundle_perturbation.h"
#include "calib/floor_tracking.h"
#include "capture/dataset/sequence.h"

namespace org::calib {

struct CalibCheckOptions {
  std::filesystem::path root;          // ORG dataset root
  std::filesystem::path calibration;   // empty: ROOT/calibration.yaml
  std::string split;                   // empty: every split
  std::filesystem::path report_dir;    // empty: ROOT/calib_check
  // Frame pairs: the base moved at least this far.
  double min_translation_m = 0.2;
  int max_gap = 30;                    // frames
  int max_pairs = 6;                   // per sequence, spread over it
  // RANSAC inlier threshold of the floor's homography (px).
  double ransac_threshold_px = 1.5;
  // Planes looked for among the tracks of a pair (the floor and mirror images).
  int max_planes = 4;
  // A pair is usable with this many inlier floor tracks, spread over at
  // least this fraction of the image (convex hull area).
  int min_inliers = 20;
  double min_spread_fraction = 0.03;
  int min_pairs = 2;                   // usable pairs for a verdict
  // Pass when the sequence's residual is at most this (undistorted px).
  double max_residual_px = 0.75;
  FloorTrackingOptions tracking;
  bool pictures = true;
  bool quiet = false;

  bool Check(std::string* why) const;
};

enum class CheckVerdict { kPass, kFail, kUndecidable };
std::string CheckVerdictToString(CheckVerdict verdict);  // "pass", "FAIL", "undecidable"

struct FloorPairCheck {
  size_t t = 0, s = 0;          // frame indices
  int corners = 0, tracks = 0, inliers = 0;
  int planes = 0;               // planes found among the tracks
  double spread_fraction = 0;   // inliers' convex hull / image area
  double residual_px = -1;      // bundle's H against the floor tracks (median)
  double fit_px = -1;           // the fitted floor homography against them (RMS): tracking noise
  bool usable = false;
  std::string why_not;          // when not usable
};

struct ParameterExplanation {
  BundleParameter parameter = BundleParameter::kPitch;
  double change = 0;            // the change of the bundle that fits best (rad or m)
  double residual_px = 0;       // the residual after it
  double cost = 0;              // the robust cost after it (what ranks the explanations)
};

struct SequenceCheck {
  SequenceId id;
  CheckVerdict verdict = CheckVerdict::kUndecidable;
  double residual_px = -1;      // over the usable pairs' floor tracks (median)
  double fit_px = -1;
  int inliers = 0;
  std::vector<FloorPairCheck> pairs;
  std::string reason;           // why undecidable
  // Failures: every parameter, best (smallest residual) first.
  std::vector<ParameterExplanation> explanations;
  std::filesystem::path picture;
};

struct CalibCheckResult {
  std::vector<SequenceCheck> sequences;
  int passed = 0, failed = 0, undecidable = 0;
  std::vector<std::filesystem::path> files_written;
  std::string summary;
};

// Throws UsageError on bad options, FormatError on a bundle without
// T_base_camera or ground (naming the command that writes it).
CalibCheckResult RunCalibCheckImpl(const CalibCheckOptions& options);

}  // namespace org::calib
