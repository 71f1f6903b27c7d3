#include "detect/edge_points.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "core/error.h"
#include "detect/edge_fragments.h"

namespace org::detect {

bool EdgePointOptions::Check(std::string* why) const {
  std::ostringstream out;
  if (!(keep_fraction > 0.0 && keep_fraction <= 1.0)) {
    out << "edge_points.keep_fraction must be in (0, 1], got " << keep_fraction << "; ";
  }
  if (!(min_strength >= 0.f && min_strength < 1.f)) {
    out << "edge_points.min_strength must be in [0, 1), got " << min_strength << "; ";
  }
  if (why) *why = out.str();
  return out.str().empty();
}

std::vector<EdgePoint> SelectEdgePoints(const EdgeMap& edges, const EdgePointOptions& options) {
  std::string why;
  ORG_CHECK(options.Check(&why)) << why;
  ORG_CHECK(edges.strength.type() == CV_32FC1) << "edge strength must be CV_32F";
  const EdgeFragments fragments = SplitEdgeFragments(edges.strength, options.min_strength);
  const int n = fragments.count();
  if (n == 0) return {};
  // Strongest fragments first; ties by id so the result is deterministic.
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 1);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return fragments.mean_strength[a] > fragments.mean_strength[b];
  });
  const int keep = std::clamp(static_cast<int>(std::lround(options.keep_fraction * n)), 1, n);
  std::vector<uint8_t> kept(n + 1, 0);
  size_t total = 0;
  for (int i = 0; i < keep; ++i) {
    kept[order[i]] = 1;
    total += fragments.pixel_count[order[i]];
  }
  std::vector<EdgePoint> points;
  points.reserve(total);
  for (int y = 0; y < edges.strength.rows; ++y) {
    const int* l = fragments.labels.ptr<int>(y);
    const float* s = edges.strength.ptr<float>(y);
    for (int x = 0; x < edges.strength.cols; ++x) {
      if (l[x] > 0 && kept[l[x]]) points.push_back({cv::Point2f(static_cast<float>(x), static_cast<float>(y)), s[x]});
    }
  }
  return points;
}

}  // namespace org::detect
