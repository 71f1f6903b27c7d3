#pragma once

// One-parameter changes of a calibration bundle's rig, for `org calib
// check` (calib/bundle_check.h) to name the single change that best
// explains a disagreement between the bundle and the images, and for tests
// that make a bundle wrong on purpose.
//
// The parameters are those of the mount (calib/planar_hand_eye.h):
//   R_base_camera = Rz(yaw) Ry(pitch) Rx(roll) R_nominal
// (pitch > 0 looks down, yaw > 0 looks left, roll about the nominal optical
// axis), the camera height and its x/y offset in the base frame. The floor
// stays the base's z = 0 plane, so a change of the mount moves the ground
// plane in the camera frame with it:
//   angles: R' from the changed angles, n' = R'^T R n, d' = d
//           (the camera centre does not move);
//   height: t_z' = t_z + delta, d' = d + delta;
//   x, y:   t_x' = t_x + delta (t_y likewise), the plane unchanged.
// A ground plane measured apart from T_base_camera keeps its own small
// difference from it.

#include <string>
#include <vector>

#include "core/calibration_bundle.h"

namespace org::calib {

enum class BundleParameter { kPitch, kRoll, kYaw, kHeight, kX, kY };

std::vector<BundleParameter> AllBundleParameters();
// "pitch", "roll", "yaw", "height", "x", "y".
std::string BundleParameterName(BundleParameter parameter);
bool IsAngle(BundleParameter parameter);
// "12.300 deg" for angles (the value in rad), "0.0420 m" for lengths, with a sign.
std::string FormatParameterChange(BundleParameter parameter, double delta);

// The bundle with `parameter` changed by `delta` (rad or m); the bundle
// must hold T_base_camera and ground.
CalibrationBundle PerturbBundle(const CalibrationBundle& bundle, BundleParameter parameter, double delta);

}  // namespace org::calib
