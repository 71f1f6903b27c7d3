#include "capture/diff_drive_odometry.h"

#include <cmath>

#include <gtest/gtest.h>

#include "capture/kobuki_simulator.h"

namespace org {
namespace {

kobuki::BasicSensorData Ticks(int left, int right) {
  kobuki::BasicSensorData b;
  b.left_encoder = static_cast<uint16_t>(left & 0xFFFF);
  b.right_encoder = static_cast<uint16_t>(right & 0xFFFF);
  return b;
}

TEST(DiffDriveOdometry, StraightAcrossEncoderWrap) {
  DiffDriveOdometry odo;
  const double m = DiffDriveOptions{}.meters_per_tick_left;
  int l = 65000, r = 65400;
  odo.Update(0.0, Ticks(l, r), std::nullopt);
  for (int i = 1; i <= 50; ++i) {  // 1 s at 0.2 m/s: 46.9 ticks per packet
    l += 47, r += 47;
    ASSERT_TRUE(odo.Update(0.02 * i, Ticks(l, r), std::nullopt));
  }
  EXPECT_NEAR(odo.state().x, 50 * 47 * m, 1e-9);
  EXPECT_NEAR(odo.state().y, 0.0, 1e-12);
  EXPECT_NEAR(odo.state().yaw, 0.0, 1e-12);
  EXPECT_NEAR(odo.state().v, 47 * m / 0.02, 1e-9);
}

TEST(DiffDriveOdometry, SpinInPlace) {
  DiffDriveOdometry odo;
  const DiffDriveOptions o;
  odo.Update(0.0, Ticks(0, 0), std::nullopt);
  const int ticks = 1000;
  odo.Update(1.0, Ticks(-ticks, ticks), std::nullopt);
  EXPECT_NEAR(odo.state().yaw, 2 * ticks * o.meters_per_tick_left / o.wheel_base, 1e-12);
  EXPECT_NEAR(odo.state().x, 0.0, 1e-12);
}

TEST(DiffDriveOdometry, MatchesScriptedArcs) {
  // The simulator's tick stream integrated back gives the scripted pose.
  const std::vector<TrajectorySegment> segs{{1.0, 0.2, 0.0}, {2.0, 0.15, 0.8}, {1.0, 0.0, -1.0}, {1.0, 0.3, 0.2}};
  DiffDriveOdometry odo;
  const DiffDriveOptions o;
  for (int k = 0; k <= 250; ++k) {
    double left = 0, right = 0;
    const double t = k * 0.02;
    EvaluateTrajectory(segs, t, o.wheel_base, &left, &right);
    odo.Update(t, Ticks(65300 + std::lround(left / o.meters_per_tick_left), 10 + std::lround(right / o.meters_per_tick_right)),
               std::nullopt);
  }
  const PlanarState truth = EvaluateTrajectory(segs, 5.0, o.wheel_base);
  EXPECT_NEAR(odo.state().x, truth.x, 1e-3);
  EXPECT_NEAR(odo.state().y, truth.y, 1e-3);
  EXPECT_NEAR(odo.state().yaw, truth.yaw, 0.1 * M_PI / 180);
}

TEST(DiffDriveOdometry, TickJumpRejectedAndCounted) {
  DiffDriveOdometry odo;
  odo.Update(0.0, Ticks(0, 0), std::nullopt);
  EXPECT_TRUE(odo.Update(0.02, Ticks(40, 40), std::nullopt));
  EXPECT_FALSE(odo.Update(0.04, Ticks(40 + 20000, 40), std::nullopt));  // 1.7 m in 20 ms
  EXPECT_EQ(odo.counters().tick_jumps, 1u);
  const double x = odo.state().x;
  EXPECT_TRUE(odo.Update(0.06, Ticks(20080, 80), std::nullopt));  // measured from the re-anchored ticks
  EXPECT_GT(odo.state().x, x);
  EXPECT_LT(odo.state().x - x, 0.01);
}

// The wheel angles are the unwrapped ticks times radians_per_tick, whatever
// the wheel constants; a rejected tick jump adds nothing.
TEST(DiffDriveOdometry, WheelAnglesCountTicksAcrossWrapAndJumps) {
  DiffDriveOptions o;
  o.meters_per_tick_left = 2 * o.meters_per_tick_left;  // wrong wheels must not matter
  DiffDriveOdometry odo(o);
  odo.Update(0.0, Ticks(65500, 100), std::nullopt);
  ASSERT_TRUE(odo.Update(0.02, Ticks(65500 + 60, 100 - 30), std::nullopt));  // left wraps past 65535
  EXPECT_NEAR(odo.state().wheel_left_rad, 60 * o.radians_per_tick, 1e-12);
  EXPECT_NEAR(odo.state().wheel_right_rad, -30 * o.radians_per_tick, 1e-12);
  EXPECT_FALSE(odo.Update(0.04, Ticks(65560 + 20000, 70), std::nullopt));
  EXPECT_NEAR(odo.state().wheel_left_rad, 60 * o.radians_per_tick, 1e-12);
  ASSERT_TRUE(odo.Update(0.06, Ticks(65560 + 20010, 80), std::nullopt));  // from the re-anchored ticks
  EXPECT_NEAR(odo.state().wheel_left_rad, 70 * o.radians_per_tick, 1e-12);
  EXPECT_NEAR(odo.state().wheel_right_rad, -20 * o.radians_per_tick, 1e-12);
}

TEST(DiffDriveOdometry, GyroHeadingAcrossWrap) {
  DiffDriveOptions o;
  o.heading_source = HeadingSource::kGyro;
  DiffDriveOdometry odo(o);
  odo.Update(0.0, Ticks(0, 0), kobuki::InertialData{17950, 0});
  odo.Update(0.02, Ticks(0, 0), kobuki::InertialData{-17950, 0});  // +1 deg through 180
  EXPECT_NEAR(odo.state().yaw, M_PI / 180, 1e-9);
  EXPECT_NEAR(GyroDelta(-17950, 17950), -M_PI / 180, 1e-9);
}

TEST(DiffDriveOptions, FromBundle) {
  WheelOdometryParams p;
  p.wheel_radius_left = 0.035;
  p.wheel_radius_right = 0.036;
  p.wheel_base = 0.25;
  const DiffDriveOptions o = DiffDriveOptions::FromWheelParams(p);
  EXPECT_NEAR(o.meters_per_tick_left, 0.000085292090, 1e-12);
  EXPECT_GT(o.meters_per_tick_right, o.meters_per_tick_left);
  EXPECT_EQ(o.wheel_base, 0.25);
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
}

}  // namespace
}  // namespace org
