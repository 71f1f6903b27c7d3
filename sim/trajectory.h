#pragma once

// Robot base paths for rendered sequences: planar poses (x, y, yaw) of the
// base in the odometry (= world) frame, one per frame.
//
// The path is a sequence of segments drawn from the rng:
//   forward   (most of the time) speed 2..10 cm per frame, constant
//             curvature |k| <= max_curvature (gentle turns),
//   stop      the base stands still for a few frames,
//   turn      an in-place rotation at 0.04..0.12 rad per frame.
// When the base comes within `margin` of the drivable area's border, or
// heads towards it with less than `lookahead` metres to go, it turns in
// place towards the area's centre before going on; with `avoid_driving`
// it turns along an arc instead, at the slowest speed and the same turn
// rate (radius min_step / rate, 0.25..0.75 m at 3 cm per frame), so that
// every frame moves and has a partner frame (small offices otherwise give
// sequences that only turn).

#include <vector>

#include "core/rigid3.h"
#include "sim/sampling.h"

namespace org::sim {

// A planar pose of the base: position (m) and yaw (rad) in the world frame.
struct Pose2 {
  double x = 0, y = 0, yaw = 0;
  Rigid3 ToRigid3() const { return org::PlanarPose(x, y, yaw); }
};

struct DriveArea {
  double x_min = -5, x_max = 5, y_min = -5, y_max = 5;
  bool Contains(double x, double y, double margin) const {
    return x > x_min + margin && x < x_max - margin && y > y_min + margin && y < y_max - margin;
  }
};

struct TrajectoryOptions {
  int frames = 30;                 // poses to produce (>= 1)
  double min_step = 0.02;          // m per frame when moving forward
  double max_step = 0.10;          // m per frame
  double max_curvature = 0.35;     // 1/m of forward segments
  double stop_probability = 0.08;  // chance that a new segment is a stop
  double turn_probability = 0.12;  // chance that a new segment is an in-place turn
  double min_turn_rate = 0.04;     // rad per frame of in-place turns
  double max_turn_rate = 0.12;
  double margin = 0.8;             // m kept from the area's border
  double lookahead = 1.5;          // m: turn before heading into the border
  bool avoid_driving = false;      // turn away from the border along an arc, not in place

  bool Check(std::string* why) const;
};

std::vector<Pose2> GenerateTrajectory(const TrajectoryOptions& options, const DriveArea& area,
                                           const Pose2& start, SimRng& rng);

// Wheel-odometry-like noise on a path: each frame-to-frame motion
// (dx, dy, dyaw) in the previous base frame becomes
//   (dx (1 + N(0, sigma_t)), dy (1 + N(0, sigma_t)), dyaw + N(0, sigma_r)),
// and the noisy poses are the composition of the noisy motions from the
// exact first pose. sigma_t is relative (0.05 = 5 %), sigma_r in rad per
// frame pair. Zero sigmas return the input unchanged.
std::vector<Pose2> AddOdometryNoise(const std::vector<Pose2>& poses, double sigma_translation,
                                         double sigma_rotation, SimRng& rng);

}  // namespace org::sim
