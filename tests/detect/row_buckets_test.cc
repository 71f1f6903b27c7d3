#include "detect/row_buckets.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

namespace org::detect {
namespace {

TEST(RowBuckets, VisitsExactlyThePointsOfARectangleInRowThenColumnOrder) {
  RowBuckets<int> b(5);
  b.Add(2, 7, 1);
  b.Add(2, 3, 2);
  b.Add(0, 1, 3);
  b.Add(4, 4, 4);
  b.Add(2, 3, 5);   // same pixel twice: both kept, in insertion order
  b.Add(9, 1, 6);   // row outside: ignored
  b.Add(-1, 1, 7);
  b.Finish();
  EXPECT_EQ(b.size(), 5u);
  std::vector<int> seen;
  b.ForEachIn(cv::Rect(3, 0, 5, 5), [&](int col, int row, int v) {
    EXPECT_GE(col, 3);
    EXPECT_LT(col, 8);
    (void)row;
    seen.push_back(v);
  });
  EXPECT_EQ(seen, (std::vector<int>{2, 5, 1, 4}));
  seen.clear();
  b.ForEachIn(cv::Rect(0, -3, 100, 4), [&](int, int, int v) { seen.push_back(v); });
  EXPECT_EQ(seen, (std::vector<int>{3}));
  seen.clear();
  b.ForEachIn(cv::Rect(4, 2, 3, 2), [&](int, int, int v) { seen.push_back(v); });  // between the points
  EXPECT_TRUE(seen.empty());
}

}  // namespace
}  // namespace org::detect
