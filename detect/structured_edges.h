#pragma once

// Structured-forest edges (EdgeMethod::kStructuredForest), the detector's
// learned first stage: a forest of `org train edges` (or any OpenCV-format
// structured edge model) gives dense edge probabilities
// (StructuredEdgeForest::PredictDense, or OpenCV's
// cv::ximgproc::StructuredEdgeDetection reading the same file); like the
// authors' pipeline, the orientation comes from their second derivatives
// (ComputeEdgeOrientation) and the toolbox's non-maximum suppression
// (radius 2, margin 1) thins them, in [0, 1].
//
// Borders. A pixel's probability is the sum of the votes of the patch
// locations (every `stride` px) whose inner patch (16 x 16) holds it: 8 of
// them along each axis in the interior. OpenCV's detectEdges (and
// PredictDense, which matches it) pads the image by only the 8 px the
// features need, so a pixel k px from the border is held by
// min(8, k / 2 + 1) locations along that axis: the edges fade to 1/8 of
// their strength at the border. An obstacle the image border cuts then has
// no outline where it leaves the image, and tightening pulls its box off the
// border. Padding the image (mirrored) by BorderVoteMargin more gives every
// pixel of a padded side all its votes and leaves the interior as it was.

#include <string>

#include <opencv2/ximgproc/structured_edge_detection.hpp>

#include "detect/edge_map.h"
#include "detect/structured_edge_forest.h"

namespace org::detect {

// The image borders whose pixels get all their votes (see above).
struct ForestBorders {
  // The bottom and the sides are where the floor, and what stands on it,
  // leave the image. The top border cuts walls and ceiling: on the
  // validation renders (issue 14 note, session 17) its restored lines gave
  // long wall boxes that displaced obstacles' boxes from the top 1000
  // (IoU 0.7 recall, sum over four renders, 314.2 with the top against
  // 316.1 without; 312.8 with no border padded).
  bool top = false, bottom = true, left = true, right = true;
  static ForestBorders None() { return {false, false, false, false}; }
};

// The margin (px) padded on a side of ForestBorders: one inner patch, rounded
// up to a whole cycle of the trees the locations take turns with
// (2 * trees_to_evaluate locations of `stride` px), so that every interior
// location evaluates the same trees as without it.
int BorderVoteMargin(const StructuredEdgeOptions& options);

struct StructuredEdgeDetectorOptions {
  bool use_opencv = false;  // OpenCV's detectEdges instead of PredictDense
  // The dense probabilities are multiplied by it (then clipped to [0, 1]
  // after thinning), so that the proposals' absolute edge thresholds
  // (ProposalOptions::edge_min_mag, cluster_min_mag) see strengths in the
  // range they were set for.
  float gain = 1.f;
  // > 0: BlendWithFragmentMeans (edge_fragments.h) on the thin edges.
  float fragment_weight = 0.f;
  ForestBorders borders;
};

class StructuredEdgeDetector : public EdgeDetector {
 public:
  // Throws org::Error naming `model_path` when the file is missing or not a model.
  explicit StructuredEdgeDetector(const std::string& model_path, StructuredEdgeDetectorOptions options = {});
  EdgeMap Detect(const cv::Mat& bgr) const override;
  std::string Name() const override { return "structured-forest"; }
  const StructuredEdgeForest& forest() const { return forest_; }

 private:
  std::string model_path_;
  StructuredEdgeDetectorOptions options_;
  StructuredEdgeForest forest_;
  cv::Ptr<cv::ximgproc::StructuredEdgeDetection> opencv_;  // set when use_opencv
};

}  // namespace org::detect
