#pragma once

// Where a box stands on the floor, from the calibrated ground plane: box
// features 19..22 (box_features.h), a rig-independent form of the paper's
// image-position features cx / W, cy / H, w / W, h / H. The image position
// of a floor point depends on the camera's height, pitch and focal length,
// so a forest that learns "obstacles are seen in rows 200-360" on one rig
// misses them on a camera pitched 8 degrees lower; the floor distance does
// not change with the rig.
//
// For the box's bottom-centre pixel u (working pixels, undistorted through
// the working camera), the ray r = K^-1 [u 1]^T meets the floor
// n . X + d = 0 at X = -d r / (n . r) when n . r < 0 (ground_plane.h). With
// the camera's foot F = -d n on the floor, the floor's forward axis
// f = normalise(z - (z . n) n) (the optical axis laid onto the floor) and
// its right axis l = f x n:
//
//   19  floor_distance  (X - F) . f, metres, in [0, kMaxFloorDistance];
//                       kMaxFloorDistance when the ray misses the floor
//                       (at or above the horizon) or meets it farther
//   20  floor_bearing   atan2(r' . l, r' . f) of the ray r' = r - (r . n) n
//                       laid onto the floor, radians (defined for every ray)
//   21  metric_width    w R / fx, metres: the box's width at the slant range
//                       R = min(|X|, kMaxFloorDistance) of its bottom centre
//   22  metric_height   h R / fy, metres (about an upright obstacle's height)
//
// A box on a reflection reaches lower in the image than its object, so it
// gets a nearer distance and a larger size than the object would.

#include <array>
#include <optional>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/camera_model.h"
#include "core/ground_plane.h"

namespace org::detect {

inline constexpr int kNumFloorPositionFeatures = 4;
inline constexpr double kMaxFloorDistance = 20.0;  // metres; beyond any indoor floor

using FloorPositionFeatures = std::array<float, kNumFloorPositionFeatures>;

// The floor's axes as the camera sees them (camera frame): the unit normal
// n, the camera's foot F = -d n, the forward axis f and the right axis l
// above. nullopt when the optical axis is along the normal (no forward).
struct FloorFrame {
  Eigen::Vector3d normal, foot, forward, right;
};
std::optional<FloorFrame> FloorFrameOf(const GroundPlane& ground);

class FloorPosition {
 public:
  // `camera`: the camera of the working image (CameraModel::Scaled);
  // `ground`: the floor in that camera's frame (validated).
  FloorPosition(const CameraModel& camera, const GroundPlane& ground);

  // Features 19..22 of a box in working pixels (x, y, w, h).
  FloorPositionFeatures Of(const cv::Rect& box) const;

 private:
  CameraModel camera_;
  FloorFrame floor_;
  double height_;
};

}  // namespace org::detect
