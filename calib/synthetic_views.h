#pragma once

// Synthetic calibration views with known truth, for tests and benchmarks:
// camera poses around a target that a person would take (the board filling
// the image at different places, tilted up to max_tilt_deg, rolled a bit),
// and the exact projections of the target's points.
//
// A pose looks from a point on a sphere cap around the board's normal (+z,
// towards the viewer) at a point near the board's centre, with the image's
// up along the board's +y (rolled by up to max_roll_deg).

#include <random>
#include <vector>

#include "calib/corner_observations.h"
#include "capture/dataset/calibration_target.h"
#include "core/camera_model.h"
#include "core/rigid3.h"

namespace org::calib {

struct SyntheticViewOptions {
  int num_views = 20;
  double min_distance_m = 0.0;  // 0: chosen so the board spans ~60-90 % of the image
  double max_distance_m = 0.0;
  double max_tilt_deg = 40;
  double max_roll_deg = 15;
  double look_at_jitter = 0.35;  // of the board's size: moves the board across the image
  unsigned seed = 1;
};

// camera_from_target of each view.
std::vector<Rigid3> SyntheticViewPoses(const CalibrationTarget& target, const CameraModel& camera,
                                       const SyntheticViewOptions& options);

// Corners of `target` seen at `camera_from_target`: those in front of the
// camera and at least `margin_px` inside the image, with Gaussian pixel
// noise of `noise_px` (per axis) from `rng`.
TargetView ProjectTargetView(const CalibrationTarget& target, const CameraModel& camera,
                             const Rigid3& camera_from_target, double noise_px, std::mt19937* rng,
                             double margin_px = 2.0);

// A camera of the given model for tests and benchmarks: 1280 x 720, fx
// 902, fy 898.5, centre (645.2, 357.9), moderate barrel distortion (radtan
// k1 k2 p1 p2 = -0.21 0.05 0.0009 -0.0006; equidistant k1..k4 = 0.04
// -0.015 0.004 -0.001).
CameraModel SyntheticCamera(CameraModelType type = CameraModelType::kPinholeRadtan);
// A 6 x 5 AprilGrid of 5 cm tags (spacing 0.3), the board of the tests.
CalibrationTarget SyntheticAprilgrid();
// The views of SyntheticViewPoses projected with ProjectTargetView (noise
// from a generator seeded with `noise_seed`), named view1, view2, ...
std::vector<TargetView> SyntheticTargetViews(const CalibrationTarget& target, const CameraModel& camera,
                                             const SyntheticViewOptions& options, double noise_px,
                                             unsigned noise_seed);

// camera_from_target for a camera at `position_in_target` looking at
// `look_at_in_target`, image up along +y of the target, rolled by `roll_rad`.
Rigid3 LookAtTarget(const Eigen::Vector3d& position_in_target, const Eigen::Vector3d& look_at_in_target,
                    double roll_rad);

}  // namespace org::calib
