#include "detect/training_samples.h"

#include <gtest/gtest.h>

#include "core/error.h"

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
  options.negatives_high_objectness_random = false;  // the top ones by objectness, in order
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

// A 100 x 100 floor with one obstacle and 30 clear floor boxes: objectness
// 0.01 * i + 0.005 for box i, so boxes 20..29 are above 0.2.
struct ClearFloor {
  cv::Mat label = cv::Mat(100, 100, CV_8U, cv::Scalar(1));
  std::vector<cv::Rect> proposals;
  std::vector<float> objectness;
  ClearFloor() {
    label(cv::Rect(0, 0, 100, 30)).setTo(0);  // a wall at the top
    label(cv::Rect(80, 80, 10, 10)).setTo(2);
    for (int i = 0; i < 30; ++i) {
      proposals.emplace_back((i * 7) % 60, 35 + (i * 3) % 40, 12, 12);
      objectness.push_back(0.01f * i + 0.005f);
    }
  }
};

// The authors' draw: the 4 high-objectness negatives are drawn at random
// among boxes with objectness > 0.2, not the 4 best.
TEST(TrainingSamples, HighObjectnessNegativesDrawnAboveThreshold) {
  const ClearFloor scene;
  TrainingSampleOptions options;
  options.negatives_random = 0;
  options.negatives_high_objectness_random = true;
  bool other_than_top = false;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    std::mt19937_64 rng(seed);
    const auto samples = SelectTrainingSamples(scene.proposals, scene.objectness, scene.label, options, rng);
    int negatives = 0;
    for (const auto& s : samples) {
      if (s.proposal < 0 || s.target > 0) continue;
      ++negatives;
      EXPECT_GT(scene.objectness[s.proposal], 0.2f);
      other_than_top = other_than_top || s.proposal < 26;
    }
    EXPECT_EQ(negatives, 4);
  }
  EXPECT_TRUE(other_than_top);
  // The other rule: always the 4 best (boxes 26..29).
  options.negatives_high_objectness_random = false;
  std::mt19937_64 rng(1);
  for (const auto& s : SelectTrainingSamples(scene.proposals, scene.objectness, scene.label, options, rng)) {
    if (s.proposal >= 0 && s.target == 0) {
      EXPECT_GE(s.proposal, 26);
    }
  }
}

// Boxes on the wall (label 0) are never in the pool; negatives_off_floor adds them.
TEST(TrainingSamples, OffFloorNegatives) {
  ClearFloor scene;
  for (int i = 0; i < 5; ++i) {
    scene.proposals.emplace_back(10 * i, 2, 12, 12);  // on the wall
    scene.objectness.push_back(0.5f);
  }
  TrainingSampleOptions options;
  auto wall_samples = [&](const TrainingSampleOptions& o) {
    std::mt19937_64 rng(3);
    int n = 0;
    for (const auto& s : SelectTrainingSamples(scene.proposals, scene.objectness, scene.label, o, rng)) {
      if (s.proposal >= 30) {
        ++n;
        EXPECT_EQ(s.target, 0.f);
      }
    }
    return n;
  };
  EXPECT_EQ(wall_samples(options), 0);
  options.negatives_off_floor = 3;
  EXPECT_EQ(wall_samples(options), 3);
  options.negatives_off_floor = 10;
  EXPECT_EQ(wall_samples(options), 5);  // all there are
}

// A hollow obstacle (a 20 x 20 frame 2 px thick, like a stool seen from the
// side): its pixels fill 36% of its bounding box, so the pixel IoU of even
// its own box stays below 0.5; the box-IoU target gives that box 1.
TEST(TrainingSamples, BoxIoUTargetForShapesABoxCannotFit) {
  cv::Mat label(100, 100, CV_8U, cv::Scalar(1));
  label(cv::Rect(40, 40, 20, 20)).setTo(2);
  label(cv::Rect(42, 42, 16, 16)).setTo(1);
  const std::vector<cv::Rect> proposals = {cv::Rect(40, 40, 20, 20), cv::Rect(40, 40, 20, 10), cv::Rect(0, 0, 20, 20)};
  const std::vector<float> objectness = {0.5f, 0.4f, 0.3f};
  TrainingSampleOptions options;
  options.target = SampleTarget::kPixelIoU;  // the authors'
  std::mt19937_64 rng(1);
  auto target_of = [&](const std::vector<TrainingSample>& samples, int proposal) {
    for (const auto& s : samples) {
      if (s.proposal == proposal) return s.target;
    }
    ADD_FAILURE() << "proposal " << proposal << " not sampled";
    return -1.f;
  };
  const auto pixel = SelectTrainingSamples(proposals, objectness, label, options, rng);
  EXPECT_NEAR(target_of(pixel, 0), 144.0 / 400.0, 1e-6);
  EXPECT_NEAR(target_of(pixel, -1), 144.0 / 400.0, 1e-6);  // the own box too
  options.target = SampleTarget::kBoxIoU;
  const auto box = SelectTrainingSamples(proposals, objectness, label, options, rng);
  EXPECT_FLOAT_EQ(target_of(box, 0), 1.f);
  EXPECT_FLOAT_EQ(target_of(box, -1), 1.f);
  EXPECT_NEAR(target_of(box, 1), 0.5, 1e-6);  // half of the box
  EXPECT_EQ(target_of(box, 2), 0.f);          // floor
  EXPECT_EQ(SampleTargetFromString("box-iou"), SampleTarget::kBoxIoU);
  EXPECT_THROW(SampleTargetFromString("coverage"), UsageError);
}

}  // namespace
}  // namespace org::detect
