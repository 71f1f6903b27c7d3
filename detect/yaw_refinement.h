#pragma once

// Stage 5b: the yaw of the odometry's step, refined from the tracked edge
// points by the epipolar constraint, before the parallax is measured.
//
// Wheel odometry's heading is its weakest part: an error of 0.01 rad in a
// step moves the predicted floor point sideways by about f * 0.01 px (5 px at
// 640 px), more than a 10 cm obstacle's parallax at a 5 cm baseline, and
// every geometry feature reads it as parallax. The tracks themselves say what
// the yaw was, whatever the heights of the points they follow:
//
// With the true motion, a point anywhere on x's ray lands on the epipolar
// line through a_inf = H_inf x (infinitely far, H_inf = K dR K^-1) and
// g = H x (on the floor), so its parallax a - g runs along v = g - a_inf
// (parallax.h). The residual across v,
//   r = n . (a - g),   n = perp(v) / |v|,
// is therefore zero for the floor, obstacles and reflections alike. An error
// delta in the step's yaw (a turn of the base about its z axis, the error
// model of eval/perturbation.h) moves g and the line by about
// delta dg/dyaw, so r_i ~ s_i delta with s_i = n_i . dg_i/dyaw. The fit is
// the L1 one, delta = the weighted median of r_i / s_i with weights |s_i|,
// robust to mistracked points; it is repeated about the corrected yaw
// (iterations) so the linearisation holds for large errors.
//
// Only points tracked with a small forward-backward error and a
// translational flow |v| >= min_flow take part (near the epipole the line's
// direction is noise); the correction is applied when at least min_points
// did and |delta| <= max_correction.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/camera_model.h"
#include "core/ground_plane.h"
#include "core/rigid3.h"
#include "detect/point_tracker.h"

namespace org::detect {

struct YawRefinementOptions {
  bool enabled = true;
  float max_fb_error = 1.f;      // working px: points tracked worse than this do not vote
  double min_flow = 1.0;         // working px: the least |v| of a voting point
  int min_points = 50;           // fewer voting points: no correction
  double max_correction = 0.05;  // rad; a larger fit is taken as a failure and not applied
  int iterations = 2;
  bool Check(std::string* why) const;
};

struct YawRefinement {
  double correction = 0;  // rad, added to the step's yaw (0 when not applied)
  int points = 0;         // points that voted in the last iteration
  bool applied = false;
};

// The homographies of the step from s to t (undistorted pixels of t -> s)
// that the odometry predicts, with the step's yaw corrected by `yaw`:
// H = K (dR - dt n^T / d) K^-1 of the floor, H_inf = K dR K^-1 of the
// rotation alone.
struct StepHomographies {
  Eigen::Matrix3d H;
  Eigen::Matrix3d H_inf;
};
StepHomographies PredictStepHomographies(const Eigen::Matrix3d& K, const Rigid3& odom_from_base_t,
                                         const Rigid3& odom_from_base_s, const Rigid3& base_from_camera,
                                         const GroundPlane& ground, double yaw = 0);

// The pose of frame t with its step from s turned by `yaw` about the base's
// z axis: odom_from_base_s * (Rz(yaw) dR_base, dt_base), eval/perturbation.h's
// error model.
Rigid3 TurnStep(const Rigid3& odom_from_base_s, const Rigid3& odom_from_base_t, double yaw);

// The yaw correction of the step from s to t that makes the tracks (x in
// frame t, a in frame s, working pixels as tracked) agree with the
// epipolar geometry (see above). camera is the working camera.
YawRefinement RefineStepYaw(const std::vector<TrackedPoint>& tracks, const CameraModel& camera,
                            const Rigid3& odom_from_base_t, const Rigid3& odom_from_base_s,
                            const Rigid3& base_from_camera, const GroundPlane& ground,
                            const YawRefinementOptions& options);

}  // namespace org::detect
