#include "detect/area_opening.h"

#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace org::detect {
namespace {

// The union of the 8-connected components of `set` with at least `min_area`
// pixels (the definition the opening must meet at every level).
cv::Mat LargeComponents(const cv::Mat& set, int min_area) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(set, labels, stats, centroids, 8, CV_32S);
  cv::Mat keep(set.size(), CV_8U, cv::Scalar(0));
  for (int i = 1; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) >= min_area) keep.setTo(255, labels == i);
  }
  return keep;
}

TEST(AreaOpening, RemovesASpeckAndKeepsABlob) {
  cv::Mat map(40, 60, CV_32F, cv::Scalar(0.0f));
  map(cv::Rect(5, 5, 20, 20)).setTo(0.8f);   // 400 px
  map(cv::Rect(40, 10, 3, 3)).setTo(0.9f);   // 9 px speck on the floor
  const cv::Mat opened = AreaOpening(map, 20);
  EXPECT_EQ(cv::countNonZero(opened(cv::Rect(40, 10, 3, 3))), 0);
  EXPECT_EQ(cv::countNonZero(opened != map & (map != 0.9f)), 0);  // everything else unchanged
  EXPECT_FLOAT_EQ(opened.at<float>(15, 15), 0.8f);
}

TEST(AreaOpening, FlattensANarrowPeakToItsPlateau) {
  cv::Mat map(30, 30, CV_32F, cv::Scalar(0.1f));
  map(cv::Rect(5, 5, 20, 20)).setTo(0.5f);
  map(cv::Rect(10, 10, 2, 2)).setTo(0.9f);  // 4 px: gone at 0.9, part of the plateau at 0.5
  map(cv::Rect(15, 15, 6, 6)).setTo(0.7f);  // 36 px: kept
  const cv::Mat opened = AreaOpening(map, 10);
  EXPECT_FLOAT_EQ(opened.at<float>(10, 10), 0.5f);
  EXPECT_FLOAT_EQ(opened.at<float>(17, 17), 0.7f);
  EXPECT_FLOAT_EQ(opened.at<float>(2, 2), 0.1f);
  double max_value = 0;
  cv::minMaxLoc(opened, nullptr, &max_value);
  EXPECT_FLOAT_EQ(static_cast<float>(max_value), 0.7f);
}

// At every level t, {opened >= t} is exactly the union of the components of
// {map >= t} with at least min_area pixels, on random maps.
TEST(AreaOpening, EveryLevelSetHasOnlyLargeComponents) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> value(0, 10);
  for (int trial = 0; trial < 4; ++trial) {
    cv::Mat map(48, 64, CV_32F);
    for (int y = 0; y < map.rows; ++y) {
      for (int x = 0; x < map.cols; ++x) map.at<float>(y, x) = static_cast<float>(value(rng)) / 10.0f;
    }
    cv::Mat smooth;
    cv::blur(map, smooth, cv::Size(3, 3));
    // Back to a few exact levels, so that the level sets are unambiguous.
    for (int y = 0; y < map.rows; ++y) {
      for (int x = 0; x < map.cols; ++x) map.at<float>(y, x) = std::round(smooth.at<float>(y, x) * 10.0f) / 10.0f;
    }
    for (int min_area : {2, 7, 30}) {
      const cv::Mat opened = AreaOpening(map, min_area);
      EXPECT_EQ(cv::countNonZero(opened > map), 0) << "the opening never raises the map";
      for (int level = 1; level <= 10; ++level) {
        const float t = static_cast<float>(level) / 10.0f - 1e-4f;
        const cv::Mat expected = LargeComponents(map >= t, min_area);
        EXPECT_EQ(cv::countNonZero((opened >= t) != expected), 0)
            << "trial " << trial << ", min area " << min_area << ", level " << t;
      }
    }
  }
}

TEST(AreaOpening, TrivialAreaAndWrongType) {
  const cv::Mat map(5, 5, CV_32F, cv::Scalar(0.3f));
  EXPECT_EQ(cv::countNonZero(AreaOpening(map, 1) != map), 0);
  EXPECT_THROW(AreaOpening(cv::Mat(5, 5, CV_8U, cv::Scalar(1)), 4), Error);
}

}  // namespace
}  // namespace org::detect
