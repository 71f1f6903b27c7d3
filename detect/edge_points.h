#pragma once

// Stage 2: the tracked edge points. Of the edge pixels, the fragments between
// junctions are ranked by mean strength and the strongest tau_e = 80% kept
// (reference_notes, pipeline item 1); all pixels of the kept fragments are
// the points tracked by optical flow.

#include <vector>

#include <opencv2/core.hpp>

#include "detect/edge_map.h"

namespace org::detect {

struct EdgePoint {
  cv::Point2f pixel;  // working-resolution pixel coordinates
  float strength = 0;
};

struct EdgePointOptions {
  double keep_fraction = 0.8;  // tau_e
  float min_strength = 0.1f;   // pixels weaker than this are not edges
  bool Check(std::string* why) const;
};

std::vector<EdgePoint> SelectEdgePoints(const EdgeMap& edges, const EdgePointOptions& options = {});

}  // namespace org::detect
