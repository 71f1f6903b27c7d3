#pragma once

// Frames of an odometry-camera recording and the motion pairs the hand-eye
// calibration uses.
//
// Each frame has the base pose from odometry (odom_from_base) and, where the
// target was seen, the camera pose from PnP (cam_from_target). A motion pair
// (i, j) relates the base motion A = base_i_from_base_j (odometry) to the
// camera motion B = cam_i_from_cam_j = cam_i_from_target * inv(cam_j_from_target);
// with X = base_from_camera the hand-eye equation is A X = X B.
//
// Pairs start at every `stride`-th frame with a target pose and end at the
// first later frame with a pose where the base has turned at least
// min_rotation_deg or moved at least min_translation_m (within max_frame_gap
// frames), so that each pair carries information but little accumulated
// odometry noise. Rotation angles of A and B are equal for any X (B is A
// conjugated), so pairs where they differ by more than
// max_rotation_mismatch_deg are dropped (a flipped PnP, wheel slip).

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "calib/corner_observations.h"
#include "core/rigid3.h"

namespace org::calib {

struct RigFrame {
  std::string name;                            // frame name, for messages
  Rigid3 odom_from_base;                       // from the odometry file
  std::optional<Rigid3> cam_from_target;       // PnP, when the target was seen
  TargetView view;                             // the detected corners (may be empty)
  double pnp_rms_px = 0.0;
  std::optional<Eigen::Vector2d> wheel_angles; // cumulative (left, right) rad, when recorded
};

struct MotionPair {
  size_t i = 0, j = 0;         // indices into the frames
  Rigid3 base_i_from_base_j;   // odometry A
  Rigid3 cam_i_from_cam_j;     // camera B
  std::vector<Eigen::Vector2d> wheel_steps;  // (dl, dr) per frame step i..j, when recorded
  double odom_rotation_rad = 0.0;   // signed, about base z
  double odom_translation_m = 0.0;
  double camera_rotation_rad = 0.0; // unsigned angle of B
};

struct MotionPairOptions {
  // A pair ends once the base turned this much (deg) ...
  double min_rotation_deg = 4.0;
  // ... or moved this far (m).
  double min_translation_m = 0.08;
  // Longest pair (frames); longer gaps accumulate odometry noise.
  int max_frame_gap = 15;
  // Drop pairs whose odometry and camera rotation angles differ by more (deg).
  double max_rotation_mismatch_deg = 3.0;
  // Start a pair at every stride-th frame with a target pose.
  int stride = 1;

  bool Check(std::string* why) const;
};

struct MotionPairSelection {
  std::vector<MotionPair> pairs;
  // Why candidate frames or pairs were dropped, with counts.
  std::map<std::string, int> dropped;
  // One line for the report ("312 pairs from 400 frames; dropped: ...").
  std::string Summary(size_t num_frames) const;
};

MotionPairSelection SelectMotionPairs(const std::vector<RigFrame>& frames, const MotionPairOptions& options);

// Signed rotation about z of a (nearly) planar rotation, rad.
double PlanarAngle(const Eigen::Quaterniond& q);

}  // namespace org::calib
