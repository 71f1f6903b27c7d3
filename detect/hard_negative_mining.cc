#include "detect/hard_negative_mining.h"

#include <algorithm>

#include <tbb/parallel_for.h>

#include "core/error.h"

namespace org::detect {

bool HardNegativeOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (rounds < 0 || per_frame < 0) return fail("hard negatives: rounds and per_frame must be >= 0");
  if (rounds > 0 && per_frame == 0) return fail("hard negatives: per_frame (--hard-negatives) must be > 0 with rounds > 0");
  if (rounds == 0 && per_frame > 0) {
    return fail("hard negatives: per_frame (--hard-negatives) is used only with rounds (--hard-negative-rounds) > 0");
  }
  return true;
}

std::vector<uint8_t> HardNegativeEligible(const std::vector<cv::Rect>& boxes, const cv::Mat& label,
                                          const TrainingSampleOptions& options) {
  const cv::Rect image(0, 0, label.cols, label.rows);
  const ObstacleInstancesOfLabel instances = LabelInstances(label);
  const InstanceOverlap overlap(label, instances, options.target);  // target 0 in the samples' own IoU
  std::vector<uint8_t> eligible(boxes.size(), 0);
  for (size_t i = 0; i < boxes.size(); ++i) {
    const cv::Rect box = boxes[i] & image;
    if (box.area() <= 0) continue;
    const double labelled = overlap.LabelledFraction(box);
    const bool in_pool = labelled > options.min_labelled_fraction;
    const bool off_floor = !in_pool && 1.0 - labelled > options.off_floor_min_fraction;
    eligible[i] = (in_pool || off_floor) && overlap.Best(box).second < options.negative_max_iou ? 1 : 0;
  }
  return eligible;
}

std::vector<size_t> SelectHardNegatives(const std::vector<float>& scores, const std::vector<uint8_t>& eligible,
                                        const std::vector<uint8_t>& sampled, int count) {
  ORG_CHECK_EQ(scores.size(), eligible.size());
  ORG_CHECK_EQ(scores.size(), sampled.size());
  std::vector<size_t> open;
  for (size_t i = 0; i < scores.size(); ++i) {
    if (eligible[i] && !sampled[i]) open.push_back(i);
  }
  const size_t n = std::min(open.size(), static_cast<size_t>(std::max(0, count)));
  // Highest score first; equal scores keep the lower index first.
  std::partial_sort(open.begin(), open.begin() + static_cast<std::ptrdiff_t>(n), open.end(), [&](size_t a, size_t b) {
    return scores[a] != scores[b] ? scores[a] > scores[b] : a < b;
  });
  open.resize(n);
  return open;
}

void HardNegativeCandidates::Add(const BoxFeatureVector& x, bool has_geometry) {
  features.push_back(x);
  geometry.push_back(has_geometry ? 1 : 0);
  sampled.push_back(0);
}

HardNegativeRound MineHardNegatives(const ObstacleModel& model, const std::string& geometry_forest, int per_frame,
                                    std::vector<HardNegativeCandidates>* frames, RegressionData* all,
                                    std::vector<uint8_t>* has_geometry) {
  ORG_CHECK(all->num_features == kNumBoxFeatures) << "the training set holds all " << kNumBoxFeatures << " features";
  const std::string ar = kForestAR;
  model.Forest(ar);
  model.Forest(geometry_forest);  // both throw naming what is missing
  // Scores and selection per frame (independent, so in parallel); the set
  // grows afterwards in frame order, so the result does not depend on threads.
  struct Pick {
    size_t index;
    float score;
  };
  std::vector<std::vector<Pick>> chosen(frames->size());
  tbb::parallel_for(size_t(0), frames->size(), [&](size_t f) {
    const HardNegativeCandidates& c = (*frames)[f];
    std::vector<float> scores(c.size(), 0.f);
    for (size_t i = 0; i < c.size(); ++i) {
      if (c.sampled[i]) continue;
      scores[i] = model.Predict(c.geometry[i] ? geometry_forest : ar, c.features[i]);
    }
    const std::vector<uint8_t> eligible(c.size(), 1);  // only eligible boxes are kept
    for (size_t i : SelectHardNegatives(scores, eligible, c.sampled, per_frame)) chosen[f].push_back({i, scores[i]});
  });
  HardNegativeRound round;
  double score_sum = 0;
  for (size_t f = 0; f < frames->size(); ++f) {
    HardNegativeCandidates& c = (*frames)[f];
    if (!chosen[f].empty()) ++round.frames;
    for (const Pick& p : chosen[f]) {
      c.sampled[p.index] = 1;
      all->Add(c.features[p.index].data(), 0.f);
      has_geometry->push_back(c.geometry[p.index]);
      ++round.added;
      round.added_geometry += c.geometry[p.index];
      score_sum += p.score;
    }
  }
  round.mean_score = round.added > 0 ? score_sum / round.added : 0;
  return round;
}

}  // namespace org::detect
