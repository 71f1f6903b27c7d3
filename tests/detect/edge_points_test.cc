#include "detect/edge_points.h"

#include <algorithm>

#include <gtest/gtest.h>

#include "core/error.h"

namespace org::detect {
namespace {

// Ten separate horizontal segments of 20 pixels, strengths 0.2, 0.28, ..., 0.92.
EdgeMap TenSegments() {
  EdgeMap edges;
  edges.strength = cv::Mat(100, 60, CV_32F, cv::Scalar(0));
  edges.orientation = cv::Mat(100, 60, CV_32F, cv::Scalar(CV_PI / 2));
  for (int i = 0; i < 10; ++i) {
    edges.strength(cv::Rect(10, 5 + 9 * i, 20, 1)).setTo(0.2 + 0.08 * i);
  }
  return edges;
}

TEST(EdgePoints, KeepsTheStrongestFragments) {
  const std::vector<EdgePoint> points = SelectEdgePoints(TenSegments());
  ASSERT_EQ(points.size(), 8u * 20u);  // tau_e = 0.8 of 10 fragments
  for (const EdgePoint& p : points) {
    EXPECT_GT(p.strength, 0.2f + 0.08f * 1.5f) << "a weakest fragment's pixel was kept";
    EXPECT_FLOAT_EQ(p.strength, TenSegments().strength.at<float>(cvRound(p.pixel.y), cvRound(p.pixel.x)));
  }
}

TEST(EdgePoints, KeepFractionIsRespected) {
  EdgePointOptions options;
  options.keep_fraction = 0.3;
  EXPECT_EQ(SelectEdgePoints(TenSegments(), options).size(), 3u * 20u);
  options.keep_fraction = 1.0;
  EXPECT_EQ(SelectEdgePoints(TenSegments(), options).size(), 10u * 20u);
}

TEST(EdgePoints, JunctionsSplitFragments) {
  // A cross: a strong horizontal line and a weak vertical one, crossing at (30, 30).
  EdgeMap edges;
  edges.strength = cv::Mat(61, 61, CV_32F, cv::Scalar(0));
  edges.orientation = cv::Mat(61, 61, CV_32F, cv::Scalar(0));
  edges.strength(cv::Rect(30, 5, 1, 51)).setTo(0.3);
  edges.strength(cv::Rect(5, 30, 51, 1)).setTo(0.9);
  EdgePointOptions options;
  options.keep_fraction = 0.5;  // two of the four arms
  const std::vector<EdgePoint> points = SelectEdgePoints(edges, options);
  ASSERT_FALSE(points.empty());
  for (const EdgePoint& p : points) EXPECT_EQ(p.pixel.y, 30.f) << "vertical arm pixel at " << p.pixel;
  EXPECT_GE(points.size(), 48u);
  EXPECT_LE(points.size(), 51u);
}

TEST(EdgePoints, MinStrengthAndEmptyMaps) {
  EdgePointOptions options;
  options.min_strength = 0.5f;
  options.keep_fraction = 1.0;
  EXPECT_EQ(SelectEdgePoints(TenSegments(), options).size(), 6u * 20u);  // strengths 0.52 .. 0.92
  EdgeMap empty{cv::Mat(10, 10, CV_32F, cv::Scalar(0)), cv::Mat(10, 10, CV_32F, cv::Scalar(0)), {}};
  EXPECT_TRUE(SelectEdgePoints(empty).empty());
  options.keep_fraction = 0;
  EXPECT_THROW(SelectEdgePoints(TenSegments(), options), Error);
}

}  // namespace
}  // namespace org::detect
