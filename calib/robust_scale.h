#pragma once

// Robust standard deviation of zero-centred values: 1.4826 x median |v|
// (the median absolute deviation scaled to sigma for Gaussian noise; half
// of the values may be outliers). 0 for no values.

#include <algorithm>
#include <cmath>
#include <vector>

namespace org::calib {

inline double RobustScale(std::vector<double> values) {
  if (values.empty()) return 0.0;
  for (double& v : values) v = std::abs(v);
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return 1.4826 * *mid;
}

}  // namespace org::calib
