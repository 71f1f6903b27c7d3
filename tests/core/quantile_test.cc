#include "core/quantile.h"

#include <gtest/gtest.h>

namespace org {
namespace {

TEST(Quantile, RankIsFloorOfQTimesN) {
  std::vector<float> v{5, 1, 4, 2, 3};  // sorted: 1 2 3 4 5
  EXPECT_DOUBLE_EQ(Quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.5), 3.0);   // rank 2
  EXPECT_DOUBLE_EQ(Quantile(v, 0.9), 5.0);   // rank 4
  EXPECT_DOUBLE_EQ(Quantile(v, 1.0), 5.0);   // clamped to n - 1
  std::vector<double> even{4, 1, 3, 2};
  EXPECT_DOUBLE_EQ(Median(even), 3.0);       // the upper median v[n / 2]
  EXPECT_EQ(even.front(), 4.0);              // Median works on a copy
  std::vector<double> empty;
  EXPECT_DOUBLE_EQ(Quantile(empty, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(Median(empty), 0.0);
}

}  // namespace
}  // namespace org
