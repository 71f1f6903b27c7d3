#pragma once

// Boxes by area, to tell quickly whether a new box overlaps one of them at
// IoU >= beta: IoU(a, b) <= min(|a|, |b|) / max(|a|, |b|), so only the boxes
// whose areas lie within [beta |a|, |a| / beta] can. Covers() is const (safe
// to call in parallel once the boxes are added).

#include <map>

#include <opencv2/core.hpp>

#include "detect/probability_map.h"

namespace org::detect {

class BoxAreaIndex {
 public:
  void Add(const cv::Rect2f& box) { boxes_.emplace(box.area(), box); }
  bool Covers(const cv::Rect2f& box, float beta) const {
    const float area = box.area();
    for (auto it = boxes_.lower_bound(beta * area); it != boxes_.end() && it->first <= area / beta; ++it) {
      if (BoxIoU(it->second, box) >= beta) return true;
    }
    return false;
  }

 private:
  std::multimap<float, cv::Rect2f> boxes_;
};

}  // namespace org::detect
