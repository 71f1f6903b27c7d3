#pragma once

// How well the per-box deviation angle (the paper's feature 18, parallax.h)
// tells obstacle boxes from floor boxes on labelled frames with a partner:
// the ROC AUC of the negated deviation angle as a score (an obstacle's
// angle is negative, a reflection's positive: parallax.h), obstacle boxes
// positive, floor boxes negative (Mann-Whitney: the probability that a
// random obstacle box has a smaller angle than a random floor box, ties
// counting half; 0.5 = no separation, 1 = perfect). A box with geometry (a tracked edge point inside) is
//   an obstacle box  when its pixel IoU with some obstacle instance >= 0.5,
//   a floor box      when its IoU with every instance < 0.01 and more than
//                    half of it is labelled (label >= 1; on the floor: the
//                    floor itself, its texture and the reflections in it).
// Other boxes are not counted. The lead sweeps tracker resolution and
// pairing distance against this number. The same boxes also give the AUC
// of the parallax height (box feature 23, parallax.h; an obstacle's is
// positive) as the score.

#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "detect/detector.h"

namespace org::eval {

// ROC AUC of `positive` against `negative` scores (0.5 if either is empty).
double RocAuc(std::vector<float> positive, std::vector<float> negative);

class DeviationSeparability {
 public:
  // One analysed frame (`analysis.boxes` in full-image pixels) and its label
  // (full size). Frames without a partner add nothing.
  void Add(const detect::FrameAnalysis& analysis, const cv::Mat& label);
  size_t obstacle_boxes() const { return obstacle_.size(); }
  size_t floor_boxes() const { return floor_.size(); }
  double Auc() const;
  double ParallaxHeightAuc() const;
  // {"auc", "obstacle_boxes", "floor_boxes", "obstacle_median_rad", "floor_median_rad",
  //  "parallax_height_auc", "obstacle_median_height_m", "floor_median_height_m"}
  nlohmann::json ToJson() const;

 private:
  std::vector<float> obstacle_, floor_;                // deviation angles
  std::vector<float> obstacle_height_, floor_height_;  // parallax heights
};

}  // namespace org::eval
