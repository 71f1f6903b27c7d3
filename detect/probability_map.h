#pragma once

// Stage 9: the weight-decayed obstacle probability map (the paper's eq. 9,
// Fig. 6; reference_notes item 9). Boxes scoring above `min_score` are
// reduced by greedy NMS at IoU `nms_iou` and the `top_boxes` best kept. In
// decreasing score, each kept box b adds F(b) / k to every pixel p it covers,
// where k is b's rank among the kept boxes covering p (1 for the best);
// the map is then divided by its maximum (all zero if no box is kept).

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace org::detect {

struct MapOptions {
  float min_score = 0.25f;  // boxes at or below are dropped
  float nms_iou = 0.7f;     // greedy NMS: a box overlapping a better kept one more than this is dropped
  int top_boxes = 50;       // tau_b
  bool Check(std::string* why) const;
};

struct MapBox {
  cv::Rect box;      // pixels of the map's grid
  float score = 0;
};

double BoxIoU(const cv::Rect2f& a, const cv::Rect2f& b);

// Indices of the boxes kept (score > min_score, NMS, top_boxes), best first.
std::vector<size_t> SelectMapBoxes(const std::vector<MapBox>& boxes, const MapOptions& options);

// The normalised map (CV_32F, `size`) from the kept boxes (already selected,
// in decreasing score).
cv::Mat WeightDecayedMap(const std::vector<MapBox>& kept, cv::Size size);

}  // namespace org::detect
