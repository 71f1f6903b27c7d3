#pragma once

// The simulated robot rig: a camera on the base, and its calibration bundle.
//
// Base frame: x forward, y left, z up, origin on the floor. The camera sits
// `forward` metres ahead of the origin at height h, looking forward and
// pitched down by `pitch`, rolled by `roll` about its optical axis:
//   R_base_camera = R0 * Rx(-pitch) * Rz(roll),
//   R0 = [e_x_cam -> -y_base, e_y_cam -> -z_base, e_z_cam -> +x_base],
// so camera z (optical axis) = (cos pitch, 0, -sin pitch) in the base frame.
// The bundle's ground plane is GroundPlaneFromExtrinsics(base_from_camera),
// exactly the z = 0 plane the renderer draws.

#include <cstdint>
#include <string>

#include "core/calibration_bundle.h"
#include "core/camera_model.h"
#include "sim/sampling.h"

namespace org::sim {

struct RigOptions {
  int width = 640;               // image size (px)
  int height = 360;
  // "none" (pinhole-radtan with no distortion), "radtan" or "equidistant"
  // (random mild lens distortion of that model).
  std::string distortion = "none";
  double min_fov_deg = 60.0;     // horizontal field of view range
  double max_fov_deg = 75.0;
  double min_height = 0.4;       // camera height above the floor (m)
  double max_height = 0.8;
  double min_pitch_deg = 10.0;   // downward pitch
  double max_pitch_deg = 30.0;
  double max_roll_deg = 2.0;     // |roll|
  double forward = 0.1;          // camera ahead of the base origin (m)

  bool Check(std::string* why) const;
};

// Camera pose on the base from height (m), pitch and roll (rad).
Rigid3 BaseFromCamera(double height, double pitch, double roll, double forward = 0.1);

// A bundle for a given camera and mount (ground plane derived, provenance set).
CalibrationBundle MakeRigBundle(const CameraModel& camera, const Rigid3& base_from_camera);

// A pinhole camera of the given size and horizontal field of view, with the
// principal point near the centre; distortion as RigOptions::distortion.
CameraModel MakeCamera(int width, int height, double hfov, const std::string& distortion, SimRng& rng);

// A random rig within the options' ranges.
CalibrationBundle GenerateRig(const RigOptions& options, SimRng& rng);

// Horizontal field of view of a camera (rad), from fx and the width.
double HorizontalFov(const CameraModel& camera);

}  // namespace org::sim
