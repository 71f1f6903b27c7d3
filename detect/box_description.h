#pragma once

// A box's description for the forests: the appearance features of
// detect/box_features.h, the floor position of detect/floor_position.h and
// the parallax geometry of detect/parallax.h, read off one analysed frame.
// The detector describes its proposals with it, and, after scoring, the
// boxes it derives from the best of them (detect/box_relocalisation.h), so
// both are described the same way.

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "core/calibration_bundle.h"
#include "detect/box_features.h"
#include "detect/floor_position.h"
#include "detect/parallax.h"

namespace org::detect {

enum class ScoredBy { kAR, kAGR };

struct ScoredBox {
  cv::Rect2f box;               // full-image pixels
  cv::Rect work_box;            // working pixels (what the features saw)
  float score = 0;              // predicted IoU with an obstacle
  float objectness = 0;
  ScoredBy scored_by = ScoredBy::kAR;
  BoxGeometry geometry;
  BoxFeatureVector features{};
  int extra_index = -1;         // >= 0: the caller's extra box of that index, not a proposal
  // A side move of a better box (detect/box_relocalisation.h), scored after
  // the pool: listed in the proposals, not painted into the map.
  bool relocalised = false;
};

class BoxDescriber {
 public:
  // `work_bgr` and `edge_strength`: the working image and its edge map;
  // `parallax`: the tracked points (empty without a partner frame);
  // `camera`: the working camera; `ground`: the floor (nullptr: no
  // floor-position or parallax-height features); `work_from_full`: the
  // working width over the full width. The inputs are copied.
  BoxDescriber(const cv::Mat& work_bgr, const cv::Mat& edge_strength, const std::vector<PointParallax>& parallax,
               const CameraModel& camera, const GroundPlane* ground, bool has_pair, double work_from_full);

  // `box` (working pixels, rounded to whole ones by ToPixelRect) with its
  // full-image box, objectness and features; score 0. Its work_box is
  // empty when the box rounds to nothing (then nothing else is filled).
  ScoredBox Describe(const cv::Rect2f& box, float objectness) const;

 private:
  cv::Size work_size_;
  double work_from_full_;
  bool has_pair_;
  std::optional<double> camera_height_;  // the ground plane's distance, when there is one
  BoxFeatureExtractor extractor_;
  BoxGeometryIndex geometry_;
  std::optional<FloorPosition> floor_;
};

}  // namespace org::detect
