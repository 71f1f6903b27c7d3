#pragma once

// Detected target corners of one image ("view"): what the detectors produce
// and the intrinsics solver consumes.
//
// Each corner carries the id the target gives it (Kalibr's numbering for
// AprilGrids, row-major for checkerboards), its position in the target frame
// (metres, z = 0 on the board) and its sub-pixel image position (pixels,
// origin at the centre of the top-left pixel, formats.md s.1).

#include <string>
#include <vector>

#include <Eigen/Core>

namespace org::calib {

struct CornerObservation {
  int id = -1;
  Eigen::Vector3d p_in_target = Eigen::Vector3d::Zero();
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
};

struct TargetView {
  std::string name;     // image file name or "frame 17" (for messages)
  int image_width = 0;
  int image_height = 0;
  std::vector<CornerObservation> corners;

  size_t size() const { return corners.size(); }
};

}  // namespace org::calib
