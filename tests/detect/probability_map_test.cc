#include "detect/probability_map.h"

#include <gtest/gtest.h>

namespace org::detect {
namespace {

// The paper's Fig. 6: three overlapping boxes; each pixel sums score / rank
// of the boxes covering it, then the map is divided by its maximum.
TEST(ProbabilityMap, WeightDecayOnThreeBoxesAsFig6) {
  const std::vector<MapBox> boxes = {{cv::Rect(0, 0, 6, 6), 0.9f},   // A
                                     {cv::Rect(3, 3, 6, 6), 0.6f},   // B
                                     {cv::Rect(5, 0, 5, 4), 0.3f}};  // C
  const cv::Mat map = WeightDecayedMap(boxes, cv::Size(10, 10));
  const float max = 0.9f + 0.6f / 2 + 0.3f / 3;  // A, B and C overlap at (5, 3)
  auto at = [&](int x, int y) { return map.at<float>(y, x); };
  EXPECT_NEAR(at(5, 3), 1.0f, 1e-6);
  EXPECT_NEAR(at(0, 0), 0.9f / max, 1e-6);                 // A only
  EXPECT_NEAR(at(4, 4), (0.9f + 0.6f / 2) / max, 1e-6);    // A, B
  EXPECT_NEAR(at(5, 1), (0.9f + 0.3f / 2) / max, 1e-6);    // A, C
  EXPECT_NEAR(at(7, 3), (0.6f + 0.3f / 2) / max, 1e-6);    // B, C
  EXPECT_NEAR(at(8, 8), 0.6f / max, 1e-6);                 // B only
  EXPECT_NEAR(at(9, 0), 0.3f / max, 1e-6);                 // C only
  EXPECT_EQ(at(0, 9), 0.0f);                               // none
}

TEST(ProbabilityMap, SelectionThresholdNmsAndTopK) {
  const std::vector<MapBox> boxes = {{cv::Rect(0, 0, 10, 10), 0.5f},
                                     {cv::Rect(0, 0, 10, 9), 0.8f},   // IoU 0.9 with the first
                                     {cv::Rect(20, 0, 10, 10), 0.25f},  // not above 0.25
                                     {cv::Rect(40, 0, 10, 10), 0.3f},
                                     {cv::Rect(60, 0, 10, 10), 0.4f}};
  MapOptions options;
  EXPECT_EQ(SelectMapBoxes(boxes, options), (std::vector<size_t>{1, 4, 3}));
  options.top_boxes = 2;
  EXPECT_EQ(SelectMapBoxes(boxes, options), (std::vector<size_t>{1, 4}));
  options.nms_iou = 0.95f;
  EXPECT_EQ(SelectMapBoxes(boxes, options), (std::vector<size_t>{1, 0}));
}

TEST(ProbabilityMap, EmptyIsZero) {
  const cv::Mat map = WeightDecayedMap({}, cv::Size(4, 3));
  EXPECT_EQ(cv::countNonZero(map), 0);
  EXPECT_NEAR(BoxIoU(cv::Rect2f(0, 0, 2, 2), cv::Rect2f(1, 0, 2, 2)), 2.0 / 6.0, 1e-9);
}

}  // namespace
}  // namespace org::detect
