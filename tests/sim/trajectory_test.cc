#include "sim/trajectory.h"

#include <cmath>

#include <gtest/gtest.h>

namespace org::sim {
namespace {

TEST(Trajectory, StepsWithinLimitsAndInsideArea) {
  TrajectoryOptions options;
  options.frames = 400;
  const DriveArea area{-4, 4, -3, 3};
  SimRng rng(3);
  const std::vector<Pose2> path = GenerateTrajectory(options, area, Pose2{0, 0, 0.3}, rng);
  ASSERT_EQ(path.size(), 400u);
  int moving = 0, turning_in_place = 0;
  for (size_t i = 1; i < path.size(); ++i) {
    const double step = std::hypot(path[i].x - path[i - 1].x, path[i].y - path[i - 1].y);
    EXPECT_LE(step, options.max_step + 1e-12);
    if (step > 0) {
      EXPECT_GE(step, options.min_step - 1e-12);
      ++moving;
    } else if (std::abs(path[i].yaw - path[i - 1].yaw) > 1e-9) {
      ++turning_in_place;
    }
    EXPECT_TRUE(area.Contains(path[i].x, path[i].y, 0.0)) << "frame " << i;
  }
  EXPECT_GT(moving, 200);
  EXPECT_GT(turning_in_place, 0);
}

// A small office: without stops and turns the base still turns in place at
// every wall; with avoid_driving every frame moves, inside the area.
TEST(Trajectory, AvoidDrivingMovesEveryFrameInASmallRoom) {
  TrajectoryOptions options;
  options.frames = 300;
  options.stop_probability = 0;
  options.turn_probability = 0;
  options.min_step = 0.03;
  options.max_step = 0.08;
  const DriveArea room{-2, 2, -1.8, 1.8};
  auto still_frames = [&](const std::vector<Pose2>& path) {
    int still = 0;
    for (size_t i = 1; i < path.size(); ++i) {
      const double step = std::hypot(path[i].x - path[i - 1].x, path[i].y - path[i - 1].y);
      still += step < 1e-9;
      EXPECT_TRUE(room.Contains(path[i].x, path[i].y, 0.0)) << "frame " << i;
    }
    return still;
  };
  SimRng a(4), b(4);
  EXPECT_GT(still_frames(GenerateTrajectory(options, room, Pose2{0, 0, 0.3}, a)), 20);
  options.avoid_driving = true;
  EXPECT_EQ(still_frames(GenerateTrajectory(options, room, Pose2{0, 0, 0.3}, b)), 0);
}

TEST(Trajectory, SameSeedSamePathOtherSeedOtherPath) {
  TrajectoryOptions options;
  options.frames = 50;
  SimRng a(11), b(11), c(12);
  const auto pa = GenerateTrajectory(options, DriveArea{}, Pose2{}, a);
  const auto pb = GenerateTrajectory(options, DriveArea{}, Pose2{}, b);
  const auto pc = GenerateTrajectory(options, DriveArea{}, Pose2{}, c);
  EXPECT_EQ(pa.back().x, pb.back().x);
  EXPECT_EQ(pa.back().yaw, pb.back().yaw);
  EXPECT_NE(pa.back().x, pc.back().x);
}

TEST(OdometryNoise, ZeroIsExactAndNoiseHasTheAskedScale) {
  std::vector<Pose2> path;
  for (int i = 0; i < 2000; ++i) path.push_back(Pose2{0.05 * i, 0, 0});
  SimRng rng(5);
  const auto same = AddOdometryNoise(path, 0, 0, rng);
  EXPECT_EQ(same.back().x, path.back().x);
  const auto noisy = AddOdometryNoise(path, 0.05, 0.011, rng);
  ASSERT_EQ(noisy.size(), path.size());
  double sum_sq_rel = 0, sum_sq_rot = 0;
  for (size_t i = 1; i < noisy.size(); ++i) {
    const double dx = noisy[i].x - noisy[i - 1].x, dy = noisy[i].y - noisy[i - 1].y;
    const double c = std::cos(noisy[i - 1].yaw), s = std::sin(noisy[i - 1].yaw);
    const double along = c * dx + s * dy;
    sum_sq_rel += std::pow(along / 0.05 - 1.0, 2);
    sum_sq_rot += std::pow(noisy[i].yaw - noisy[i - 1].yaw, 2);
  }
  const double n = static_cast<double>(noisy.size() - 1);
  EXPECT_NEAR(std::sqrt(sum_sq_rel / n), 0.05, 0.005);
  EXPECT_NEAR(std::sqrt(sum_sq_rot / n), 0.011, 0.001);
}

}  // namespace
}  // namespace org::sim
