#include "detect/mirror_splits.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <opencv2/core/utility.hpp>

#include "detect/probability_map.h"

namespace org::detect {
namespace {

bool WithinLimits(const cv::Rect2f& b, const ProposalOptions& o, float min_area) {
  if (b.width < 1.f || b.height < 1.f) return false;
  return b.area() >= min_area && std::max(b.width / b.height, b.height / b.width) <= o.max_aspect_ratio;
}

// Boxes by area, to look up the few that can overlap a box at IoU >= beta:
// IoU(a, b) <= min(|a|, |b|) / max(|a|, |b|), so only areas within
// [beta |a|, |a| / beta] can.
class AreaIndex {
 public:
  explicit AreaIndex(const std::vector<BoxProposal>& boxes) {
    for (const BoxProposal& p : boxes) entries_.push_back({p.box.area(), p.box});
    std::sort(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) { return a.area < b.area; });
  }
  bool Covers(const cv::Rect2f& box, float beta) const {
    const float area = box.area();
    auto it = std::lower_bound(entries_.begin(), entries_.end(), beta * area,
                               [](const Entry& e, float a) { return e.area < a; });
    for (; it != entries_.end() && it->area <= area / beta; ++it) {
      if (BoxIoU(it->box, box) >= beta) return true;
    }
    return false;
  }

 private:
  struct Entry {
    float area;
    cv::Rect2f box;
  };
  std::vector<Entry> entries_;
};

}  // namespace

std::vector<BoxProposal> AddMirrorSplits(const EdgeBoxScorer& scorer, const ProposalOptions& options,
                                         cv::Size image_size, std::vector<BoxProposal> proposals, int count) {
  const int n = std::min<int>(count, static_cast<int>(proposals.size()));
  if (n <= 0) return proposals;
  const float min_area = MinBoxArea(options, image_size);
  const AreaIndex index(proposals);
  std::vector<cv::Rect2f> uppers(n);
  std::vector<char> candidate(n, 0);
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      const cv::Rect2f& b = proposals[i].box;
      uppers[i] = cv::Rect2f(b.x, b.y, b.width, std::max(1.f, std::round(b.height * 0.5f)));
      candidate[i] = WithinLimits(uppers[i], options, min_area) && !index.Covers(uppers[i], options.beta);
    }
  }, 8);
  // Splits of neighbouring proposals may give nearly the same box: keep the
  // first (by area, as in AreaIndex).
  std::vector<BoxProposal> added;
  std::multimap<float, cv::Rect2f> added_by_area;
  for (int i = 0; i < n; ++i) {
    if (!candidate[i]) continue;
    const float area = uppers[i].area();
    bool duplicate = false;
    for (auto it = added_by_area.lower_bound(options.beta * area);
         it != added_by_area.end() && it->first <= area / options.beta && !duplicate; ++it) {
      duplicate = BoxIoU(it->second, uppers[i]) >= options.beta;
    }
    if (duplicate) continue;
    added.push_back({uppers[i], 0.f});
    added_by_area.emplace(area, uppers[i]);
  }
  cv::parallel_for_(cv::Range(0, static_cast<int>(added.size())), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) added[i].objectness = scorer.Score(added[i].box);
  }, 8);
  proposals.insert(proposals.end(), added.begin(), added.end());
  std::stable_sort(proposals.begin(), proposals.end(),
                   [](const BoxProposal& a, const BoxProposal& b) { return a.objectness > b.objectness; });
  return proposals;
}

}  // namespace org::detect
