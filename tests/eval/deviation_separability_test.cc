#include "eval/deviation_separability.h"

#include <gtest/gtest.h>

namespace org::eval {
namespace {

TEST(RocAuc, PerfectNoneAndTies) {
  EXPECT_DOUBLE_EQ(RocAuc({2, 3, 4}, {0, 1}), 1.0);
  EXPECT_DOUBLE_EQ(RocAuc({0, 1}, {2, 3, 4}), 0.0);
  EXPECT_DOUBLE_EQ(RocAuc({1, 1}, {1, 1, 1}), 0.5);
  EXPECT_DOUBLE_EQ(RocAuc({1, 3}, {2}), 0.5);
  EXPECT_DOUBLE_EQ(RocAuc({}, {1}), 0.5);
}

detect::ScoredBox BoxWithAngle(cv::Rect r, float angle) {
  detect::ScoredBox b;
  b.box = cv::Rect2f(r);
  b.geometry.num_points = b.geometry.num_tracked = 3;
  b.geometry.deviation_angle = angle;
  b.features[detect::kFeatureParallaxHeight] = -angle / 10;  // obstacles above the floor
  return b;
}

// Obstacle boxes (IoU >= 0.5) with negative angles, floor boxes with angles
// around 0 and one reflection (positive): AUC 1; boxes that are neither,
// without geometry, or of frames without a partner are left out.
TEST(DeviationSeparability, ObstacleAgainstFloorBoxes) {
  cv::Mat label(100, 100, CV_8U, cv::Scalar(1));
  label(cv::Rect(0, 0, 100, 20)).setTo(0);
  label(cv::Rect(40, 40, 10, 10)).setTo(2);
  detect::FrameAnalysis a;
  a.has_pair = true;
  a.boxes = {BoxWithAngle({40, 40, 10, 10}, -0.3f), BoxWithAngle({41, 40, 10, 10}, -0.2f),
             BoxWithAngle({5, 60, 10, 10}, 0.0f),   BoxWithAngle({70, 70, 10, 10}, 0.4f),
             BoxWithAngle({45, 40, 10, 10}, 0.9f),  // IoU 1/3: neither
             BoxWithAngle({10, 0, 10, 10}, -0.9f)}; // on the wall: neither
  detect::ScoredBox no_geometry = BoxWithAngle({60, 60, 10, 10}, -1.f);
  no_geometry.geometry.num_tracked = 0;
  a.boxes.push_back(no_geometry);
  DeviationSeparability s;
  s.Add(a, label);
  EXPECT_EQ(s.obstacle_boxes(), 2u);
  EXPECT_EQ(s.floor_boxes(), 2u);
  EXPECT_DOUBLE_EQ(s.Auc(), 1.0);
  EXPECT_DOUBLE_EQ(s.ParallaxHeightAuc(), 1.0);
  // A floor box that looks higher than one obstacle box: 3 of 4 pairs.
  a.boxes[3].features[detect::kFeatureParallaxHeight] = 0.025f;
  DeviationSeparability t;
  t.Add(a, label);
  EXPECT_DOUBLE_EQ(t.ParallaxHeightAuc(), 0.75);
  EXPECT_DOUBLE_EQ(t.Auc(), 1.0);
  a.has_pair = false;
  s.Add(a, label);
  EXPECT_EQ(s.obstacle_boxes(), 2u);
  EXPECT_EQ(s.ToJson()["auc"].get<double>(), 1.0);
}

}  // namespace
}  // namespace org::eval
