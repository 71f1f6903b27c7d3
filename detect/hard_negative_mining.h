#pragma once

// Hard-negative mining for the obstacle forests (issue 15; not in the
// authors' code, which trains once on the samples of training_samples.h).
//
// After a first training, every training frame's proposals are scored by the
// just-trained forests, routed as the detector routes them (AGR+AR: AGR when
// the box trains the geometry forests, TrainsGeometryForest, else AR). Per
// frame the `per_frame` highest-scoring boxes that
//   - have target 0: IoU < negative_max_iou with every obstacle instance
//     (the IoU of the samples' target: pixel or box, training_samples.h),
//   - are boxes the samples could hold: more than min_labelled_fraction of
//     the box labelled (>= 1; the pool), or off the floor (more than
//     off_floor_min_fraction on label 0),
//   - and are not samples yet,
// are added as negatives (target 0), and the forests are trained again on
// the enlarged set. Each round r adds at most per_frame boxes per frame:
//   N_r = N_{r-1} + sum_frames min(per_frame, candidates left in the frame).
// The candidates (eligible, not sampled) are kept per frame with their
// features, so that mining needs no second analysis of the frames.

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "detect/box_features.h"
#include "detect/obstacle_model.h"
#include "detect/regression_forest.h"
#include "detect/training_samples.h"

namespace org::detect {

struct HardNegativeOptions {
  int rounds = 0;     // mining rounds after the first training (0 = none: the authors' training)
  int per_frame = 0;  // K: negatives added per frame and round (> 0 when rounds > 0)
  bool Check(std::string* why) const;
};

// Per box (working pixels, clipped to the label): 1 where a box may become a
// hard negative (target 0, in the pool or off the floor; see above).
std::vector<uint8_t> HardNegativeEligible(const std::vector<cv::Rect>& boxes, const cv::Mat& label,
                                          const TrainingSampleOptions& options);

// The selection rule: indices of the `count` highest `scores` among the
// boxes with eligible[i] and !sampled[i], highest first (ties: lower index
// first). Fewer when fewer qualify.
std::vector<size_t> SelectHardNegatives(const std::vector<float>& scores, const std::vector<uint8_t>& eligible,
                                        const std::vector<uint8_t>& sampled, int count);

// One frame's mining candidates: its eligible proposals that are not samples.
struct HardNegativeCandidates {
  std::vector<BoxFeatureVector> features;  // all box features
  std::vector<uint8_t> geometry;           // 1: scored (and trained) by the geometry forest
  std::vector<uint8_t> sampled;            // 1: added by an earlier round
  size_t size() const { return features.size(); }
  void Add(const BoxFeatureVector& x, bool has_geometry);
};

struct HardNegativeRound {
  size_t added = 0;                // negatives added, all frames
  size_t added_geometry = 0;       // of which train the geometry forests
  size_t frames = 0;               // frames that gave at least one
  double mean_score = 0;           // mean forest score of the added boxes (how "hard" they were)
};

// One round: scores every frame's unsampled candidates with `model`
// (`geometry_forest` for geometry boxes, AR for the rest), selects per frame
// with SelectHardNegatives, marks them sampled and appends them to `all`
// (target 0) and `has_geometry`.
HardNegativeRound MineHardNegatives(const ObstacleModel& model, const std::string& geometry_forest, int per_frame,
                                    std::vector<HardNegativeCandidates>* frames, RegressionData* all,
                                    std::vector<uint8_t>* has_geometry);

}  // namespace org::detect
