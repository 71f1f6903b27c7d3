#pragma once

// Training of a structured edge forest (`org train edges`), the way Dollar
// and Zitnick train theirs (ICCV 2013, sections 3-4), on frames whose
// segmentation says which boundaries are object boundaries.
//
// Samples. Per frame and tree, patch locations on the stride grid: positives
// centred on a boundary pixel of the segmentation (obstacle_positive_share
// of them on obstacle outlines), negatives centred at
// least 2 px from any boundary, half of them (textured_negative_share) where
// the image gradient is strongest: grout, veins, grain and reflections on
// the floor, which a rendered segmentation calls one region. Each sample is
// the patch's features (a random feature_fraction of all ids per tree,
// quantised to 8 bits at the quantiles of the first frames' samples) and the
// segmentation of its inner patch.
//
// Trees. At a node, the structured labels are mapped to two classes as in
// the paper: m random pixel pairs of the inner patch give each sample a
// binary vector z (same segment or not); the vectors are centred and
// projected on their first principal component (power iteration), and the
// sign is the class. The split is the (feature, threshold) of
// split_features random candidates with the largest Gini gain, each child
// keeping min_child samples. A node becomes a leaf at max_depth, below
// 2 min_child samples, when its z vectors are all equal, or when no split
// gains; it keeps the segmentation of its sample nearest the mean z, stored
// as the pixels whose 4-neighbour lies in another segment. Trees train in
// parallel (TBB), each from its own seed: the forest is the same for any
// number of threads.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/progress.h"
#include "detect/structured_edge_forest.h"

namespace org::detect {

struct StructuredEdgeTrainOptions {
  StructuredEdgeOptions forest;      // features and the number of trees
  int positives_per_frame = 150;     // per tree
  int negatives_per_frame = 150;     // per tree
  double textured_negative_share = 0.5;
  // Share of the positives drawn on obstacle outlines (boundary pixels next
  // to EdgeTrainingFrame::obstacles): small obstacles hold few of a frame's
  // boundary pixels, walls and furniture most.
  double obstacle_positive_share = 0.5;
  double feature_fraction = 0.25;    // of all feature ids, per tree
  int split_features = 0;            // candidates per node; 0 = sqrt(features per tree)
  int max_depth = 64;
  int min_child = 8;
  int pair_samples = 256;            // m
  int quantile_frames = 20;          // frames whose samples set the 8-bit quantisation
  uint64_t seed = 1;
  bool Check(std::string* why) const;
};

// One training frame: the forest's input (ToForestInput) and its
// segmentation (CV_32S, one id per region; the floor is one region).
struct EdgeTrainingFrame {
  cv::Mat rgb;
  cv::Mat segments;
  cv::Mat obstacles;  // optional CV_8U, non-zero on obstacle pixels (label >= 2)
};

// Pixels whose right or lower neighbour lies in another segment, and both
// of those (CV_8U, 255 on the boundary): the boundary the forest learns.
cv::Mat SegmentBoundaries(const cv::Mat& segments);

struct StructuredEdgeTrainSummary {
  size_t frames = 0;
  size_t samples_per_tree = 0;
  size_t nodes = 0;
  size_t leaves = 0;
  double positive_share = 0;   // of samples whose inner patch holds a boundary
  double extract_seconds = 0;
  double train_seconds = 0;
};

// Trains options.forest.trees trees; `progress` (optional) counts frames then trees.
StructuredEdgeForest TrainStructuredEdgeForest(const std::vector<EdgeTrainingFrame>& frames,
                                               const StructuredEdgeTrainOptions& options,
                                               StructuredEdgeTrainSummary* summary = nullptr,
                                               const ProgressOptions& progress = {});

}  // namespace org::detect
