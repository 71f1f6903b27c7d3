// End to end: train on a few tiny rendered sequences, then detect on an
// unseen one with one obstacle and a strong floor reflection. The obstacle
// must be found (an instance overlapping its label) and the reflection not
// (no instance away from the obstacle lying mostly on floor pixels: the sim
// labels reflections as floor).

#include <iostream>

#include <gtest/gtest.h>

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
  const Detector detector(DetectorOptions::FromModel(model), test.calibration, model);
  FrameContext previous = detector.Prepare(test.images[0], test.odom_from_base[0]);
  int frames = 0, found = 0, strongest_on_obstacle = 0;
  long long false_area = 0, total_area = 0;
  for (size_t t = 1; t < test.images.size(); ++t) {
    FrameContext current = detector.Prepare(test.images[t], test.odom_from_base[t]);
    const FrameResult r = detector.Process(current, &previous);
    const cv::Mat& label = test.labels[t];
    ++frames;
    bool hit = false;
    for (size_t k = 0; k < r.instances.size(); ++k) {
      const ObstacleInstance& inst = r.instances[k];
      const cv::Mat inside = r.mask(inst.box) > 0;
      const int on_obstacle = cv::countNonZero(inside & (label(inst.box) >= 2));
      const int on_floor = cv::countNonZero(inside & (label(inst.box) == 1));
      hit = hit || on_obstacle > 0;
      if (k == 0 && on_obstacle > 0) ++strongest_on_obstacle;  // instances come in decreasing score
      // A blob away from the obstacle, mostly on the floor: a reflection or
      // floor texture taken for an obstacle.
      const bool is_false = on_obstacle == 0 && on_floor > 0.5 * inst.area_px;
      false_area += is_false ? inst.area_px : 0;
      total_area += inst.area_px;
      std::cout << "frame " << t << ": instance " << inst.box << " area " << inst.area_px << " score "
                << inst.score << " on obstacle " << on_obstacle << " on floor " << on_floor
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
}

}  // namespace
}  // namespace org::detect
