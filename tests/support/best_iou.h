#pragma once

// Test support for the proposal stages: the best box IoU of a list of
// proposals with an object.

#include <algorithm>
#include <vector>

#include <opencv2/core.hpp>

#include "detect/box_proposals.h"
#include "detect/probability_map.h"

namespace org::testing {

inline double BestIoU(const std::vector<detect::BoxProposal>& proposals, const cv::Rect& object) {
  double best = 0;
  for (const detect::BoxProposal& p : proposals) best = std::max(best, detect::BoxIoU(p.box, cv::Rect2f(object)));
  return best;
}

}  // namespace org::testing
