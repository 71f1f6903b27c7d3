#include "detect/training_samples.h"

#include <algorithm>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "detect/random_draw.h"

namespace org::detect {
namespace {

int RectSum(const cv::Mat& s, const cv::Rect& r) {
  return s.at<int>(r.y + r.height, r.x + r.width) - s.at<int>(r.y, r.x + r.width) - s.at<int>(r.y + r.height, r.x) +
         s.at<int>(r.y, r.x);
}

}  // namespace

bool TrainingSampleOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(min_labelled_fraction >= 0 && min_labelled_fraction < 1)) return fail("samples.min_labelled_fraction in [0, 1)");
  if (top_per_instance < 0 || negatives_high_objectness < 0 || negatives_random < 0 || negatives_off_floor < 0) {
    return fail("samples: counts must be >= 0");
  }
  if (!(negative_max_iou >= 0 && min_target >= 0)) return fail("samples: thresholds must be >= 0");
  if (!(off_floor_min_fraction >= 0 && off_floor_min_fraction < 1)) {
    return fail("samples.off_floor_min_fraction must be in [0, 1)");
  }
  return true;
}

ObstacleInstancesOfLabel LabelInstances(const cv::Mat& label) {
  ORG_CHECK(label.type() == CV_8U) << "labels are 8-bit";
  ObstacleInstancesOfLabel out;
  cv::Mat obstacle = label >= 2;
  cv::Mat stats, centroids;
  const int n = cv::connectedComponentsWithStats(obstacle, out.components, stats, centroids, 8, CV_32S);
  for (int k = 1; k < n; ++k) {
    out.boxes.emplace_back(stats.at<int>(k, cv::CC_STAT_LEFT), stats.at<int>(k, cv::CC_STAT_TOP),
                           stats.at<int>(k, cv::CC_STAT_WIDTH), stats.at<int>(k, cv::CC_STAT_HEIGHT));
    out.areas.push_back(stats.at<int>(k, cv::CC_STAT_AREA));
  }
  return out;
}

std::string SampleTargetToString(SampleTarget t) {
  return t == SampleTarget::kBoxIoU ? "box-iou" : "pixel-iou";
}

SampleTarget SampleTargetFromString(const std::string& name) {
  for (SampleTarget t : {SampleTarget::kPixelIoU, SampleTarget::kBoxIoU}) {
    if (name == SampleTargetToString(t)) return t;
  }
  throw UsageError("unknown sample target '" + name + "' (expected pixel-iou or box-iou)");
}

InstanceOverlap::InstanceOverlap(const cv::Mat& label, const ObstacleInstancesOfLabel& instances, SampleTarget target)
    : areas_(instances.areas), boxes_(instances.boxes), target_(target) {
  cv::Mat labelled = (label >= 1) / 255;
  cv::integral(labelled, labelled_, CV_32S);
  for (size_t k = 0; k < instances.boxes.size(); ++k) {
    cv::Mat m = (instances.components == static_cast<int>(k + 1)) / 255;
    cv::Mat s;
    cv::integral(m, s, CV_32S);
    instance_.push_back(s);
  }
}

double InstanceOverlap::LabelledFraction(const cv::Rect& box) const {
  if (box.area() <= 0) return 0;
  return static_cast<double>(RectSum(labelled_, box)) / box.area();
}

double InstanceOverlap::IoU(const cv::Rect& box, int k) const {
  if (box.area() <= 0) return 0;
  if (target_ == SampleTarget::kBoxIoU) {
    const double inter = (box & boxes_[k]).area();
    return inter / (static_cast<double>(box.area()) + boxes_[k].area() - inter);
  }
  const double inter = RectSum(instance_[k], box);
  return inter / (static_cast<double>(box.area()) + areas_[k] - inter);
}

std::pair<int, double> InstanceOverlap::Best(const cv::Rect& box) const {
  std::pair<int, double> best{-1, 0.0};
  for (size_t k = 0; k < instance_.size(); ++k) {
    const double iou = IoU(box, static_cast<int>(k));
    if (iou > best.second) best = {static_cast<int>(k), iou};
  }
  return best;
}

std::vector<TrainingSample> SelectTrainingSamples(const std::vector<cv::Rect>& proposals,
                                                  const std::vector<float>& objectness, const cv::Mat& label,
                                                  const TrainingSampleOptions& options, std::mt19937_64& rng) {
  ORG_CHECK_EQ(proposals.size(), objectness.size());
  const cv::Rect image(0, 0, label.cols, label.rows);
  const ObstacleInstancesOfLabel instances = LabelInstances(label);
  const InstanceOverlap overlap(label, instances, options.target);

  // The pool, with each box's best instance.
  struct Candidate {
    int proposal;
    cv::Rect box;
    int instance;
    double iou;
  };
  std::vector<Candidate> pool;
  for (size_t i = 0; i < proposals.size(); ++i) {
    const cv::Rect box = proposals[i] & image;
    if (box.area() <= 0 || overlap.LabelledFraction(box) <= options.min_labelled_fraction) continue;
    const auto [k, iou] = overlap.Best(box);
    pool.push_back({static_cast<int>(i), box, k, iou});
  }
  auto target_of = [&](double iou) { return static_cast<float>(iou < options.min_target ? 0.0 : iou); };

  std::vector<TrainingSample> samples;
  std::vector<uint8_t> taken(pool.size(), 0);
  auto take = [&](size_t c) {
    taken[c] = 1;
    samples.push_back({pool[c].proposal, pool[c].box, target_of(pool[c].iou), pool[c].instance});
  };

  // Positives: per instance its top boxes by IoU, and its own box.
  for (size_t k = 0; k < instances.boxes.size(); ++k) {
    std::vector<std::pair<double, size_t>> ranked;
    for (size_t c = 0; c < pool.size(); ++c) {
      const double iou = overlap.IoU(pool[c].box, static_cast<int>(k));
      if (iou > 0) ranked.push_back({iou, c});
    }
    std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    int added = 0;
    for (const auto& [iou, c] : ranked) {
      if (added >= options.top_per_instance) break;
      if (taken[c]) continue;
      take(c);
      ++added;
    }
    const cv::Rect own = instances.boxes[k];
    samples.push_back({-1, own, target_of(overlap.Best(own).second), static_cast<int>(k)});
  }

  // Negatives with high objectness among the boxes overlapping no instance...
  std::vector<size_t> clear;
  for (size_t c = 0; c < pool.size(); ++c) {
    if (taken[c] || pool[c].iou >= options.negative_max_iou) continue;
    if (options.negatives_high_objectness_random && !(objectness[pool[c].proposal] > options.negative_min_objectness)) {
      continue;
    }
    clear.push_back(c);
  }
  if (options.negatives_high_objectness_random) {
    for (size_t c : DrawWithoutReplacement(&clear, options.negatives_high_objectness, rng)) take(c);
  } else {
    std::stable_sort(clear.begin(), clear.end(), [&](size_t a, size_t b) {
      return objectness[pool[a].proposal] > objectness[pool[b].proposal];
    });
    for (int n = 0; n < options.negatives_high_objectness && n < static_cast<int>(clear.size()); ++n) take(clear[n]);
  }
  // ... then random ones from the rest of the pool...
  std::vector<size_t> rest;
  for (size_t c = 0; c < pool.size(); ++c) {
    if (!taken[c]) rest.push_back(c);
  }
  for (size_t c : DrawWithoutReplacement(&rest, options.negatives_random, rng)) take(c);
  // ... and, optionally, boxes mostly off the floor (outside the pool).
  if (options.negatives_off_floor > 0) {
    std::vector<size_t> off_floor;
    for (size_t i = 0; i < proposals.size(); ++i) {
      const cv::Rect box = proposals[i] & image;
      const double labelled = box.area() > 0 ? overlap.LabelledFraction(box) : 1.0;
      // Not in the pool (so never drawn twice), mostly on label 0, on no obstacle.
      if (labelled <= options.min_labelled_fraction && 1.0 - labelled > options.off_floor_min_fraction &&
          overlap.Best(box).second < options.negative_max_iou) {
        off_floor.push_back(i);
      }
    }
    for (size_t i : DrawWithoutReplacement(&off_floor, options.negatives_off_floor, rng)) {
      samples.push_back({static_cast<int>(i), proposals[i] & image, 0.f, -1});
    }
  }
  return samples;
}

}  // namespace org::detect
