#include "eval/deviation_separability.h"

#include <algorithm>

#include "core/quantile.h"
#include "detect/box_features.h"
#include "detect/training_samples.h"

namespace org::eval {
double RocAuc(std::vector<float> positive, std::vector<float> negative) {
  if (positive.empty() || negative.empty()) return 0.5;
  std::sort(negative.begin(), negative.end());
  // For each positive: negatives below it count 1, equal ones 1/2.
  double wins = 0;
  for (float p : positive) {
    const auto lo = std::lower_bound(negative.begin(), negative.end(), p);
    const auto hi = std::upper_bound(lo, negative.end(), p);
    wins += static_cast<double>(lo - negative.begin()) + 0.5 * static_cast<double>(hi - lo);
  }
  return wins / (static_cast<double>(positive.size()) * static_cast<double>(negative.size()));
}

void DeviationSeparability::Add(const detect::FrameAnalysis& analysis, const cv::Mat& label) {
  if (!analysis.has_pair) return;
  const detect::ObstacleInstancesOfLabel instances = detect::LabelInstances(label);
  const detect::InstanceOverlap overlap(label, instances);
  for (const detect::ScoredBox& b : analysis.boxes) {
    if (b.extra_index >= 0 || !b.geometry.valid()) continue;
    const cv::Rect box = detect::ToPixelRect(b.box, label.size());
    if (box.area() <= 0) continue;
    const double iou = overlap.Best(box).second;
    const float height = b.features[detect::kFeatureParallaxHeight];
    if (iou >= 0.5) {
      obstacle_.push_back(b.geometry.deviation_angle);
      obstacle_height_.push_back(height);
    } else if (iou < 0.01 && overlap.LabelledFraction(box) > 0.5) {
      floor_.push_back(b.geometry.deviation_angle);
      floor_height_.push_back(height);
    }
  }
}

double DeviationSeparability::Auc() const {
  std::vector<float> obstacle = obstacle_, floor = floor_;
  for (float& a : obstacle) a = -a;
  for (float& a : floor) a = -a;
  return RocAuc(obstacle, floor);
}

double DeviationSeparability::ParallaxHeightAuc() const { return RocAuc(obstacle_height_, floor_height_); }

nlohmann::json DeviationSeparability::ToJson() const {
  return {{"auc", Auc()},
          {"obstacle_boxes", obstacle_.size()},
          {"floor_boxes", floor_.size()},
          {"obstacle_median_rad", Median(obstacle_)},
          {"floor_median_rad", Median(floor_)},
          {"parallax_height_auc", ParallaxHeightAuc()},
          {"obstacle_median_height_m", Median(obstacle_height_)},
          {"floor_median_height_m", Median(floor_height_)}};
}

}  // namespace org::eval
