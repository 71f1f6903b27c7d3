#pragma once

// Sparse points of an image grouped by row and sorted by column (a CSR
// layout), for sums and maxima over many rectangles without dense integral
// images. The points of a rectangle [x0, x1) x [y0, y1) are visited in
//   O((y1 - y0) log(points per row) + points inside)
// (one binary search per row), with no per-frame memory beyond the points
// themselves: thin edge maps and a few thousand tracked points are far
// sparser than the image, and dense per-value integral images cost more to
// allocate (fresh pages) than the rectangles cost to visit.
//
// Usage:
//   RowBuckets<float> b(rows);
//   b.Add(row, col, value); ...          // any order
//   b.Finish();                          // groups by row, sorts by column
//   b.ForEachIn(rect, [&](int col, int row, const float& v) { ... });

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

#include <opencv2/core/types.hpp>

namespace org::detect {

template <typename Payload>
class RowBuckets {
 public:
  explicit RowBuckets(int rows = 0) : rows_(rows) {}

  // A point at (row, col); rows outside [0, rows) are ignored.
  void Add(int row, int col, const Payload& payload) {
    if (row < 0 || row >= rows_) return;
    pending_.push_back({row, col, payload});
  }

  // Groups the points by row (stable) and sorts each row by column.
  void Finish() {
    start_.assign(rows_ + 1, 0);
    for (const Pending& p : pending_) ++start_[p.row + 1];
    std::partial_sum(start_.begin(), start_.end(), start_.begin());
    col_.resize(pending_.size());
    payload_.resize(pending_.size());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    std::vector<int> order(pending_.size());
    for (size_t i = 0; i < pending_.size(); ++i) order[fill[pending_[i].row]++] = static_cast<int>(i);
    for (int r = 0; r < rows_; ++r) {
      auto first = order.begin() + start_[r], last = order.begin() + start_[r + 1];
      std::stable_sort(first, last, [&](int a, int b) { return pending_[a].col < pending_[b].col; });
    }
    for (size_t k = 0; k < order.size(); ++k) {
      col_[k] = pending_[order[k]].col;
      payload_[k] = pending_[order[k]].payload;
    }
    pending_.clear();
    pending_.shrink_to_fit();
  }

  int rows() const { return rows_; }
  size_t size() const { return col_.size(); }

  // Calls fn(col, row, payload) for every point with x <= col < x + width and
  // y <= row < y + height, row by row, columns increasing.
  template <typename Fn>
  void ForEachIn(const cv::Rect& rect, Fn&& fn) const {
    const int y0 = std::max(0, rect.y), y1 = std::min(rows_, rect.y + rect.height);
    const int x0 = rect.x, x1 = rect.x + rect.width;
    for (int r = y0; r < y1; ++r) {
      const int* first = col_.data() + start_[r];
      const int* last = col_.data() + start_[r + 1];
      if (first == last) continue;
      const int* lo = std::lower_bound(first, last, x0);
      for (const int* c = lo; c != last && *c < x1; ++c) fn(*c, r, payload_[c - col_.data()]);
    }
  }

 private:
  struct Pending {
    int row, col;
    Payload payload;
  };
  int rows_ = 0;
  std::vector<Pending> pending_;
  std::vector<int> start_;  // points of row r: [start_[r], start_[r + 1])
  std::vector<int> col_;
  std::vector<Payload> payload_;
};

}  // namespace org::detect
