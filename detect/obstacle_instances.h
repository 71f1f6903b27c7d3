#pragma once

// Stage 10: the mask (probability > threshold) and its obstacle instances,
// the 8-connected components of the mask, each with its floor footprint.
//
// Footprint: the lowest mask pixel of every column of the instance is taken
// as where the obstacle touches the floor; its ray (CameraModel::Unproject)
// meets the floor plane n . X + d = 0 at a camera-frame point, mapped to the
// base frame by base_from_camera. The footprint is that polyline (left to
// right, at most `max_footprint_points`), its two end points (the bottom
// edge) and its centroid. Columns whose ray misses the floor (above the
// horizon) are skipped; no such column: footprint_valid = false.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/calibration_bundle.h"

namespace org::detect {

struct InstanceOptions {
  float mask_threshold = 0.515f;  // the authors' figures
  int min_area_px = 0;            // smaller components are dropped (full-image px)
  int max_footprint_points = 32;
  bool Check(std::string* why) const;
};

struct ObstacleInstance {
  cv::Rect box;            // full-image pixels
  int area_px = 0;
  float score = 0;         // maximum probability inside
  float mean_probability = 0;
  bool footprint_valid = false;
  std::vector<Eigen::Vector2d> footprint_in_base;  // (x, y) on the floor, m, left to right in the image
  Eigen::Vector2d bottom_left_in_base = Eigen::Vector2d::Zero();   // image-left end of the contact line
  Eigen::Vector2d bottom_right_in_base = Eigen::Vector2d::Zero();
  Eigen::Vector2d centre_in_base = Eigen::Vector2d::Zero();        // mean of the footprint points
  double distance_m = 0;   // |centre| (from the base origin)
};

// Mask (CV_8U 0/255) of a probability map.
cv::Mat ThresholdMap(const cv::Mat& probability, float threshold);

// Instances of `mask` (full image size); `probability` gives their scores;
// `calibration.camera` must be for this image size (it is scaled if not).
std::vector<ObstacleInstance> ExtractInstances(const cv::Mat& mask, const cv::Mat& probability,
                                               const CalibrationBundle& calibration,
                                               const InstanceOptions& options = {});

// Floor point (base frame, x y) seen at a full-image pixel; nullopt above the horizon.
std::optional<Eigen::Vector2d> PixelToFloorInBase(const Eigen::Vector2d& pixel,
                                                  const CalibrationBundle& calibration);

}  // namespace org::detect
