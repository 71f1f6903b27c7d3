#include "detect/training_samples.h"

#include <gtest/gtest.h>

namespace org::detect {
namespace {

TEST(TrainingSamples, SelectionOnAHandMadeLabel) {
  // 60 x 40: floor, an unlabelled band at the right, one 10 x 10 obstacle.
  cv::Mat label(40, 60, CV_8U, cv::Scalar(1));
  label(cv::Rect(45, 0, 15, 40)).setTo(0);
  label(cv::Rect(10, 10, 10, 10)).setTo(2);
  const std::vector<cv::Rect> proposals = {
      cv::Rect(10, 10, 10, 10),  // 0: the obstacle exactly (IoU 1)
      cv::Rect(15, 10, 10, 10),  // 1: half of it (IoU 50 / 150)
      cv::Rect(30, 25, 10, 10),  // 2: floor only
      cv::Rect(46, 5, 10, 10),   // 3: unlabelled: not in the pool
      cv::Rect(0, 0, 8, 8),      // 4: floor only
  };
  const std::vector<float> objectness = {0.1f, 0.2f, 0.9f, 1.0f, 0.3f};
  TrainingSampleOptions options;
  std::mt19937_64 rng(1);
  const auto samples = SelectTrainingSamples(proposals, objectness, label, options, rng);
  // Positives 0, 1; the instance's own box; negatives 2, 4.
  ASSERT_EQ(samples.size(), 5u);
  EXPECT_EQ(samples[0].proposal, 0);
  EXPECT_FLOAT_EQ(samples[0].target, 1.f);
  EXPECT_EQ(samples[1].proposal, 1);
  EXPECT_NEAR(samples[1].target, 50.0 / 150.0, 1e-6);
  EXPECT_EQ(samples[2].proposal, -1);
  EXPECT_EQ(samples[2].box, cv::Rect(10, 10, 10, 10));
  EXPECT_FLOAT_EQ(samples[2].target, 1.f);
  EXPECT_EQ(samples[3].proposal, 2);  // highest objectness first
  EXPECT_EQ(samples[3].target, 0.f);
  EXPECT_EQ(samples[4].proposal, 4);
  for (const auto& s : samples) EXPECT_NE(s.proposal, 3);
}

TEST(TrainingSamples, CountsAndSmallTargetsBecomeZero) {
  cv::Mat label(100, 100, CV_8U, cv::Scalar(1));
  label(cv::Rect(40, 40, 20, 20)).setTo(3);
  std::vector<cv::Rect> proposals;
  std::vector<float> objectness;
  for (int i = 0; i < 40; ++i) {
    proposals.emplace_back((i * 7) % 80, (i * 13) % 80, 20, 20);
    objectness.push_back(0.01f * i);
  }
  proposals.emplace_back(59, 59, 20, 20);  // touches 1 px of the obstacle: IoU 1/799
  objectness.push_back(0.f);
  TrainingSampleOptions options;
  options.negatives_random = 3;
  std::mt19937_64 rng(2);
  const auto samples = SelectTrainingSamples(proposals, objectness, label, options, rng);
  int own = 0, zero = 0;
  for (const auto& s : samples) {
    own += s.proposal < 0;
    zero += s.target == 0.f;
    if (s.proposal == 40) {
      EXPECT_EQ(s.target, 0.f);
    }
  }
  EXPECT_EQ(own, 1);
  EXPECT_LE(samples.size(), 5u + 1u + 4u + 3u);
  EXPECT_GE(zero, 4);
  const ObstacleInstancesOfLabel instances = LabelInstances(label);
  ASSERT_EQ(instances.boxes.size(), 1u);
  EXPECT_EQ(instances.areas[0], 400);
}

}  // namespace
}  // namespace org::detect
