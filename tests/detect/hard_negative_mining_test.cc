#include "detect/hard_negative_mining.h"

#include <algorithm>

#include <gtest/gtest.h>

namespace org::detect {
namespace {

// The highest scores among the open boxes (eligible, not sampled), best first.
TEST(HardNegativeMining, SelectsTheHighestScoringOpenBoxes) {
  const std::vector<float> scores = {0.30f, 0.95f, 0.70f, 0.90f, 0.10f, 0.80f, 0.50f};
  const std::vector<uint8_t> eligible = {1, 0, 1, 1, 1, 1, 1};  // 1: overlaps an obstacle
  const std::vector<uint8_t> sampled = {0, 0, 0, 1, 0, 0, 0};   // 3: already a sample
  EXPECT_EQ(SelectHardNegatives(scores, eligible, sampled, 3), (std::vector<size_t>{5, 2, 6}));
  EXPECT_EQ(SelectHardNegatives(scores, eligible, sampled, 1), (std::vector<size_t>{5}));
  // More asked than open: all open ones; none asked: none.
  EXPECT_EQ(SelectHardNegatives(scores, eligible, sampled, 10), (std::vector<size_t>{5, 2, 6, 0, 4}));
  EXPECT_TRUE(SelectHardNegatives(scores, eligible, sampled, 0).empty());
  // Equal scores: the lower index first.
  EXPECT_EQ(SelectHardNegatives({0.5f, 0.5f, 0.5f}, {1, 1, 1}, {0, 0, 0}, 2), (std::vector<size_t>{0, 1}));
}

// 60 x 40: floor, an unlabelled band at the right (x >= 45), a 10 x 10
// obstacle at (10, 10).
cv::Mat HandMadeLabel() {
  cv::Mat label(40, 60, CV_8U, cv::Scalar(1));
  label(cv::Rect(45, 0, 15, 40)).setTo(0);
  label(cv::Rect(10, 10, 10, 10)).setTo(2);
  return label;
}

TEST(HardNegativeMining, EligibleBoxesHaveTargetZero) {
  const cv::Mat label = HandMadeLabel();
  const std::vector<cv::Rect> boxes = {
      cv::Rect(10, 10, 10, 10),  // 0: the obstacle (IoU 1)
      cv::Rect(15, 15, 10, 10),  // 1: a quarter of it (IoU 25 / 175)
      cv::Rect(30, 25, 10, 10),  // 2: floor only
      cv::Rect(47, 5, 10, 10),   // 3: off the floor (label 0)
      cv::Rect(19, 19, 10, 10),  // 4: touches 1 px of it: IoU 1 / 199 < 0.01
      cv::Rect(41, 20, 10, 10),  // 5: 40% floor, 60% off the floor
      cv::Rect(70, 50, 10, 10),  // 6: outside the image
  };
  TrainingSampleOptions options;
  EXPECT_EQ(HardNegativeEligible(boxes, label, options), (std::vector<uint8_t>{0, 0, 1, 1, 1, 1, 0}));
  // A stricter "off the floor" leaves box 5 in neither the pool nor off the floor.
  options.off_floor_min_fraction = 0.7;
  EXPECT_EQ(HardNegativeEligible(boxes, label, options)[5], 0);
}

// The whole rule on one frame: the two best-scored boxes cover the obstacle
// and one box is a sample already; mining takes the next ones.
TEST(HardNegativeMining, SkipsObstacleBoxesAndSamples) {
  const cv::Mat label = HandMadeLabel();
  const std::vector<cv::Rect> boxes = {cv::Rect(10, 10, 10, 10), cv::Rect(12, 12, 10, 10), cv::Rect(30, 25, 10, 10),
                                       cv::Rect(0, 25, 8, 8),    cv::Rect(47, 5, 10, 10),  cv::Rect(25, 0, 10, 10)};
  const std::vector<float> scores = {0.9f, 0.85f, 0.8f, 0.2f, 0.6f, 0.7f};
  const std::vector<uint8_t> sampled = {1, 0, 1, 0, 0, 0};
  const std::vector<uint8_t> eligible = HardNegativeEligible(boxes, label, TrainingSampleOptions{});
  EXPECT_EQ(SelectHardNegatives(scores, eligible, sampled, 2), (std::vector<size_t>{5, 4}));
}

// Inside a hollow obstacle's bounding box but off its pixels: target 0 by
// pixel IoU, not by box IoU, so only the pixel target may mine it.
TEST(HardNegativeMining, TargetZeroInTheSamplesOwnIoU) {
  cv::Mat label(60, 60, CV_8U, cv::Scalar(1));
  label(cv::Rect(10, 10, 30, 30)).setTo(2);
  label(cv::Rect(12, 12, 26, 26)).setTo(1);
  const std::vector<cv::Rect> boxes = {cv::Rect(18, 18, 14, 14)};
  TrainingSampleOptions options;
  options.target = SampleTarget::kPixelIoU;
  EXPECT_EQ(HardNegativeEligible(boxes, label, options)[0], 1);
  options.target = SampleTarget::kBoxIoU;
  EXPECT_EQ(HardNegativeEligible(boxes, label, options)[0], 0);
}

TEST(HardNegativeMining, OptionsCheck) {
  EXPECT_TRUE(HardNegativeOptions{}.Check(nullptr));
  EXPECT_TRUE((HardNegativeOptions{1, 10}).Check(nullptr));
  std::string why;
  EXPECT_FALSE((HardNegativeOptions{1, 0}).Check(&why));
  EXPECT_NE(why.find("per_frame"), std::string::npos);
  EXPECT_FALSE((HardNegativeOptions{0, 5}).Check(nullptr));
  EXPECT_FALSE((HardNegativeOptions{-1, 5}).Check(nullptr));
}

// A forest that predicts `high` for samples whose features at `on` are 1 and
// 0 for those at 0 (every other feature carries the opposite value).
NamedForest StepForest(const std::vector<int>& indices, const std::vector<int>& on) {
  RegressionData data;
  data.num_features = static_cast<int>(indices.size());
  for (int i = 0; i < 40; ++i) {
    const float y = i % 2 ? 1.f : 0.f;
    std::vector<float> row(indices.size(), 1.f - y);
    for (size_t k = 0; k < indices.size(); ++k) {
      if (std::find(on.begin(), on.end(), indices[k]) != on.end()) row[k] = y;
    }
    data.Add(row.data(), y);
  }
  ForestOptions options;
  options.num_trees = 10;
  NamedForest f;
  f.feature_indices = indices;
  f.forest = RegressionForest::Train(data, options);
  return f;
}

// Scores are routed as the detector routes them: AGR for geometry boxes, AR
// for the rest. Candidate 0 looks like an obstacle to AR but not to AGR.
TEST(HardNegativeMining, RoundsScoreWithTheRoutedForest) {
  ObstacleModel model;
  std::vector<int> ar_on;
  for (int k = 0; k < 17; ++k) ar_on.push_back(k);
  model.SetForest(kForestAR, StepForest(FeatureIndicesOf(kForestAR), ar_on));
  model.SetForest(kForestAGR, StepForest(FeatureIndicesOf(kForestAGR), {kFeatureHomographyError, kFeatureDeviationAngle}));
  auto features = [](float appearance, float geometry) {
    BoxFeatureVector x;
    x.fill(appearance);
    x[kFeatureHomographyError] = x[kFeatureDeviationAngle] = geometry;
    return x;
  };
  std::vector<HardNegativeCandidates> frames(1);
  frames[0].Add(features(1, 0), true);   // 0: AGR ~0 (AR would say ~1)
  frames[0].Add(features(1, 0), false);  // 1: AR ~1
  frames[0].Add(features(0, 1), true);   // 2: AGR ~1
  frames[0].Add(features(0, 0), false);  // 3: AR ~0
  RegressionData all;
  all.num_features = kNumBoxFeatures;
  std::vector<uint8_t> has_geometry;
  const HardNegativeRound first = MineHardNegatives(model, kForestAGR, 2, &frames, &all, &has_geometry);
  EXPECT_EQ(first.added, 2u);
  EXPECT_EQ(first.added_geometry, 1u);
  EXPECT_EQ(frames[0].sampled, (std::vector<uint8_t>{0, 1, 1, 0}));
  EXPECT_GT(first.mean_score, 0.7);
  ASSERT_EQ(all.num_samples(), 2u);
  EXPECT_EQ(all.y, (std::vector<float>{0.f, 0.f}));
  // The next round takes what is left, never a box twice.
  const HardNegativeRound second = MineHardNegatives(model, kForestAGR, 3, &frames, &all, &has_geometry);
  EXPECT_EQ(second.added, 2u);
  EXPECT_EQ(frames[0].sampled, (std::vector<uint8_t>{1, 1, 1, 1}));
  EXPECT_LT(second.mean_score, 0.3);
  EXPECT_EQ(all.num_samples(), 4u);
  EXPECT_EQ(has_geometry.size(), 4u);
}

}  // namespace
}  // namespace org::detect
