// End to end: train on a few tiny rendered sequences, then detect on an
// unseen one with one obstacle and a strong floor reflection. The obstacle
// must be found (an instance overlapping its label) and the reflection not.
// The sim labels reflections as floor, so the reflection is located by
// rendering the same sequence again with reflection strength 0: floor pixels
// whose colour changes by more than kReflectionDiff grey levels are the
// reflection. No instance away from the obstacle may lie mostly on it, and it
// must get a much lower mean probability than the obstacle.

#include <algorithm>
#include <iostream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/logging.h"
#include "detect/detector.h"
#include "detect/trainer.h"
#include "sim/sim_sequence.h"
#include "tests/support/test_dir.h"

namespace org::detect {
namespace {

sim::SimSequenceSpec Spec(uint64_t seed, sim::ObstacleType type, sim::FloorFamily floor, double reflection) {
  sim::SimSequenceSpec spec;
  spec.width = 256;
  spec.height = 144;
  spec.frames = 8;
  spec.step = 0.06;
  spec.seed = seed;
  spec.obstacles = {type};
  spec.floor = floor;
  spec.reflection_strength = reflection;
  spec.obstacle_distance = 1.6;
  spec.obstacle_lateral = 0.1 * static_cast<double>(seed % 3) - 0.1;
  return spec;
}

constexpr int kReflectionDiff = 40;  // sum over B, G, R of |I(0.8) - I(0)|
constexpr int kBeside = 16;          // px

// Floor pixels (label 1) where the mirror changes the image: the reflection.
cv::Mat ReflectionMask(const cv::Mat& with, const cv::Mat& without, const cv::Mat& label) {
  cv::Mat diff;
  cv::absdiff(with, without, diff);
  cv::Mat sum;
  cv::transform(diff, sum, cv::Matx13f(1, 1, 1));
  return (sum > kReflectionDiff) & (label == 1);
}

TEST(DetectorE2E, FindsTheObstacleNotTheReflection) {
  SetVerbosity(Verbosity::kQuiet);
  testing::TestDir dir;
  std::vector<std::filesystem::path> roots;
  const std::vector<std::pair<sim::ObstacleType, sim::FloorFamily>> train = {
      {sim::ObstacleType::kBox, sim::FloorFamily::kTiles},
      {sim::ObstacleType::kBottle, sim::FloorFamily::kMarble},
      {sim::ObstacleType::kStool, sim::FloorFamily::kWood},
      {sim::ObstacleType::kWallet, sim::FloorFamily::kTiles}};
  for (size_t i = 0; i < train.size(); ++i) {
    const sim::SimSequence seq = sim::RenderSimSequence(Spec(10 + i, train[i].first, train[i].second, 0.6));
    const auto root = dir / ("train" + std::to_string(i));
    sim::WriteSimSequence(seq, root, {"train", seq.scene_name, "001"});
    roots.push_back(root);
  }
  TrainOptions options;
  options.detector.working_width = 256;
  options.detector.pairing.min_travel_m = 0.05;
  options.quiet = true;
  TrainSummary summary;
  const ObstacleModel model = TrainObstacleModel(roots, options, &summary);
  EXPECT_GT(summary.frames_used, 20u);
  EXPECT_GT(summary.samples_agr, 100u);

  const sim::SimSequence test = sim::RenderSimSequence(Spec(99, sim::ObstacleType::kBox, sim::FloorFamily::kPlain, 0.8));
  const sim::SimSequence matte = sim::RenderSimSequence(Spec(99, sim::ObstacleType::kBox, sim::FloorFamily::kPlain, 0.0));
  ASSERT_EQ(matte.images.size(), test.images.size());
  const Detector detector(DetectorOptions::FromModel(model), test.calibration, model);
  FrameContext previous = detector.Prepare(test.images[0], test.odom_from_base[0]);
  int frames = 0, found = 0, strongest_on_obstacle = 0;
  long long false_area = 0, total_area = 0;
  long long reflection_px = 0, obstacle_px = 0, on_reflection_instances = 0;
  double reflection_probability = 0, obstacle_probability = 0;
  long long beside_px = 0, beside_in_mask = 0;
  double beside_probability = 0;
  for (size_t t = 1; t < test.images.size(); ++t) {
    FrameContext current = detector.Prepare(test.images[t], test.odom_from_base[t]);
    const FrameResult r = detector.Process(current, &previous);
    const cv::Mat& label = test.labels[t];
    ASSERT_EQ(cv::countNonZero(label != matte.labels[t]), 0) << "frame " << t << ": the two renderings differ in geometry";
    const cv::Mat reflection = ReflectionMask(test.images[t], matte.images[t], label);
    const cv::Mat obstacle = label >= 2;
    const int n_reflection = cv::countNonZero(reflection), n_obstacle = cv::countNonZero(obstacle);
    reflection_px += n_reflection;
    obstacle_px += n_obstacle;
    if (n_reflection > 0) reflection_probability += cv::mean(r.probability, reflection)[0] * n_reflection;
    if (n_obstacle > 0) obstacle_probability += cv::mean(r.probability, obstacle)[0] * n_obstacle;
    // The reflection beside the obstacle: columns more than kBeside px from
    // the obstacle's (the obstacle's own mirror image and the spill of its
    // blob lie below it).
    cv::Mat beside = reflection.clone();
    const cv::Rect obstacle_box = cv::boundingRect(obstacle);
    beside(cv::Rect(std::max(0, obstacle_box.x - kBeside), 0,
                    std::min(beside.cols, obstacle_box.br().x + kBeside) - std::max(0, obstacle_box.x - kBeside),
                    beside.rows))
        .setTo(0);
    const int n_beside = cv::countNonZero(beside);
    beside_px += n_beside;
    if (n_beside > 0) beside_probability += cv::mean(r.probability, beside)[0] * n_beside;

    ++frames;
    bool hit = false;
    for (size_t k = 0; k < r.instances.size(); ++k) {
      const ObstacleInstance& inst = r.instances[k];
      const cv::Mat inside = r.mask(inst.box) > 0;
      const int on_obstacle = cv::countNonZero(inside & (label(inst.box) >= 2));
      const int on_floor = cv::countNonZero(inside & (label(inst.box) == 1));
      const int on_reflection = cv::countNonZero(inside & reflection(inst.box));
      // The reflection taken for an obstacle: an instance away from the
      // obstacle lying mostly on it. (The obstacle's own blob still spills
      // onto the reflecting floor in front of it: not counted here.)
      on_reflection_instances += on_obstacle == 0 && on_reflection > 0.5 * inst.area_px;
      if (on_obstacle == 0) beside_in_mask += cv::countNonZero(inside & beside(inst.box));
      hit = hit || on_obstacle > 0;
      if (k == 0 && on_obstacle > 0) ++strongest_on_obstacle;  // instances come in decreasing score
      // A blob away from the obstacle, mostly on the floor: a reflection or
      // floor texture taken for an obstacle.
      const bool is_false = on_obstacle == 0 && on_floor > 0.5 * inst.area_px;
      false_area += is_false ? inst.area_px : 0;
      total_area += inst.area_px;
      std::cout << "frame " << t << ": instance " << inst.box << " area " << inst.area_px << " score "
                << inst.score << " on obstacle " << on_obstacle << " on floor " << on_floor << " on reflection "
                << on_reflection
                << (is_false ? " (false)" : "") << "\n";
    }
    found += hit ? 1 : 0;
    previous = std::move(current);
  }
  EXPECT_GE(found, frames - 1) << "obstacle found in " << found << " of " << frames << " frames";
  // The strongest response is the obstacle, never the reflection or the floor.
  EXPECT_EQ(strongest_on_obstacle, frames);
  // What is found away from the obstacle on the floor stays small.
  EXPECT_LT(false_area, total_area / 10) << false_area << " of " << total_area << " px on false floor blobs";
  // The reflection is there (a sizeable share of the obstacle's area) and not found.
  const double mean_on_reflection = reflection_probability / std::max<long long>(1, reflection_px);
  const double mean_on_obstacle = obstacle_probability / std::max<long long>(1, obstacle_px);
  std::cout << "reflection " << reflection_px << " px, mean probability " << mean_on_reflection << "; obstacle "
            << obstacle_px << " px, mean probability " << mean_on_obstacle << "\n";
  EXPECT_GT(reflection_px, obstacle_px / 4) << "the test sequence has too little reflection to test";
  EXPECT_EQ(on_reflection_instances, 0) << "instances away from the obstacle lying mostly on the reflection";
  EXPECT_LT(mean_on_reflection, 0.5 * mean_on_obstacle);
  const double mean_beside = beside_probability / std::max<long long>(1, beside_px);
  std::cout << "reflection beside the obstacle " << beside_px << " px, mean probability " << mean_beside << ", "
            << beside_in_mask << " px in instances away from the obstacle\n";
  EXPECT_GT(beside_px, obstacle_px) << "too little reflection beside the obstacle to test";
  EXPECT_LT(mean_beside, 0.5 * mean_on_obstacle);
  // Beside the obstacle the reflection is (almost) never in an instance of
  // its own (the obstacle's blob is wider than the obstacle: not counted).
  EXPECT_LT(beside_in_mask, beside_px / 50) << beside_in_mask << " of " << beside_px << " px";
}

}  // namespace
}  // namespace org::detect
