#pragma once

// Order statistics of a sample, by std::nth_element (O(n), reorders v).
//
// Quantile(v, q) is the element of rank k = min(n - 1, floor(q n)) in
// increasing order: q = 0.5 gives the upper median v[n / 2], q = 0.9 the
// 90th percentile. An empty sample gives 0.

#include <algorithm>
#include <cstddef>
#include <vector>

namespace org {

template <typename T>
double Quantile(std::vector<T>& v, double q) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * v.size()));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return static_cast<double>(v[k]);
}

// The median of a copy (v[n / 2] of the sorted sample).
template <typename T>
double Median(std::vector<T> v) {
  return Quantile(v, 0.5);
}

}  // namespace org
