#include "detect/area_opening.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/error.h"

namespace org::detect {

namespace {

constexpr int kLevels = 65536;

// Indices of the pixels above level 0 in decreasing 16-bit level (a
// counting sort; ties in raster order). Level 0 is the floor of the map
// (most of it): nothing is below it, so it is never lowered and is left out.
std::vector<int> DecreasingOrderAboveZero(const std::vector<uint16_t>& level) {
  std::vector<int> start(kLevels + 1, 0);
  for (uint16_t l : level) ++start[kLevels - l];  // key 65535 - l, shifted by one
  for (int k = 1; k <= kLevels; ++k) start[k] += start[k - 1];
  std::vector<int> order(start[kLevels - 1]);  // keys below 65535: levels above 0
  for (size_t i = 0; i < level.size(); ++i) {
    if (level[i] > 0) order[start[kLevels - 1 - level[i]]++] = static_cast<int>(i);
  }
  return order;
}

int FindRoot(std::vector<int>& parent, int x) {
  int root = x;
  while (parent[root] != root) root = parent[root];
  while (parent[x] != root) {  // path compression
    const int next = parent[x];
    parent[x] = root;
    x = next;
  }
  return root;
}

}  // namespace

cv::Mat AreaOpening(const cv::Mat& map, int min_area) {
  ORG_CHECK(map.empty() || map.type() == CV_32F) << "area opening needs a CV_32F map";
  cv::Mat out = map.clone();
  if (min_area <= 1 || map.empty()) return out;
  const int width = map.cols, height = map.rows, n = width * height;
  const float* f = out.ptr<float>();  // the clone is continuous
  std::vector<uint16_t> level(n);
  for (int i = 0; i < n; ++i) {
    level[i] = static_cast<uint16_t>(std::lround(std::clamp(f[i], 0.0f, 1.0f) * (kLevels - 1)));
  }
  const std::vector<int> order = DecreasingOrderAboveZero(level);
  const bool all_above_zero = static_cast<int>(order.size()) == n;

  // Pass 1: union-find over the pixels seen so far (parent -1: not yet).
  std::vector<int> parent(n, -1), area(n, 0);
  for (int p : order) {
    parent[p] = p;
    area[p] = 1;
    const int x = p % width, y = p / width;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int qx = x + dx, qy = y + dy;
        if ((dx == 0 && dy == 0) || qx < 0 || qy < 0 || qx >= width || qy >= height) continue;
        const int q = qy * width + qx;
        if (parent[q] < 0) continue;
        const int r = FindRoot(parent, q);
        if (r == p) continue;
        if (level[r] == level[p] || area[r] < min_area) {
          parent[r] = p;  // the smaller (or same-level) component joins p's
          area[p] = std::min(min_area, area[p] + area[r]);
        } else {
          area[p] = min_area;  // p's level set reaches a large component: p keeps its value
        }
      }
    }
  }
  // Pass 2, lowest first (parents come later in pass 1): a pixel whose
  // component was still small when it joined a lower one takes that one's
  // value; a component still small at the end would join level 0 (unless
  // it is the whole map), so it drops to 0.
  float* o = out.ptr<float>();
  for (int i = static_cast<int>(order.size()) - 1; i >= 0; --i) {
    const int p = order[i];
    if (area[p] >= min_area) continue;
    if (parent[p] != p) {
      o[p] = o[parent[p]];
    } else if (!all_above_zero) {
      o[p] = 0.0f;
    }
  }
  return out;
}

}  // namespace org::detect
