#pragma once

// Edge fragments: the pieces of a thin edge map between junctions.
//
// Edge pixels (strength > min_strength) are split at junctions, the pixels
// whose 8-neighbourhood, walked round, enters edge pixels three or more times
// (crossing number >= 3; a staircase line has 2, so it is not split). The
// rest are grouped by 8-connectivity into fragments; each junction pixel then
// joins the adjacent fragment (or joined junction pixel) of highest mean
// strength (junction clusters touching no fragment become fragments of
// their own). Used by the edge
// points (stage 2) and the fragment-averaged edge variant.

#include <vector>

#include <opencv2/core.hpp>

namespace org::detect {

struct EdgeFragments {
  cv::Mat labels;                  // CV_32S, 0 off the edges, else fragment id 1..count()
  std::vector<float> mean_strength;  // by id (index 0 unused); over non-junction pixels
  std::vector<int> pixel_count;      // by id, junction pixels included
  int count() const { return static_cast<int>(mean_strength.size()) - 1; }
};

// `strength`: CV_32F.
EdgeFragments SplitEdgeFragments(const cv::Mat& strength, float min_strength);

// A simple closed-contour grouping (the role of the authors' ucm step): each
// pixel of a fragment becomes (1 - weight) * its strength + weight * the
// fragment's mean strength, in place, so that a weak stretch of a strong
// outline is lifted and an isolated strong pixel of texture is lowered.
void BlendWithFragmentMeans(cv::Mat* strength, float min_strength, float weight);

}  // namespace org::detect
