#include "detect/mirror_splits.h"

#include <algorithm>
#include <cmath>

#include <opencv2/core/utility.hpp>

#include "detect/box_area_index.h"

namespace org::detect {
std::vector<BoxProposal> AddMirrorSplits(const EdgeBoxScorer& scorer, const ProposalOptions& options,
                                         cv::Size image_size, std::vector<BoxProposal> proposals, int count) {
  const int n = std::min<int>(count, static_cast<int>(proposals.size()));
  if (n <= 0) return proposals;
  const float min_area = MinBoxArea(options, image_size);
  BoxAreaIndex proposed;
  for (const BoxProposal& p : proposals) proposed.Add(p.box);
  std::vector<cv::Rect2f> uppers(n);
  std::vector<char> candidate(n, 0);
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      const cv::Rect2f& b = proposals[i].box;
      uppers[i] = cv::Rect2f(b.x, b.y, b.width, std::max(1.f, std::round(b.height * 0.5f)));
      candidate[i] = WithinSizeLimits(uppers[i].width, uppers[i].height, options, min_area) &&
                     !proposed.Covers(uppers[i], options.beta);
    }
  }, 8);
  // Splits of neighbouring proposals may give nearly the same box: keep the first.
  std::vector<BoxProposal> added;
  BoxAreaIndex split;
  for (int i = 0; i < n; ++i) {
    if (!candidate[i] || split.Covers(uppers[i], options.beta)) continue;
    added.push_back({uppers[i], 0.f});
    split.Add(uppers[i]);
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
