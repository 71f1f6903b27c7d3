// Synchronisation: the firmware clock model and the pose interpolator.

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "capture/clock_model.h"
#include "capture/pose_interpolator.h"

namespace org {
namespace {

TEST(FirmwareClock, UnwrapsSixteenBitStamps) {
  FirmwareClock clock;
  uint16_t stamp = 65500;
  double host = 100.0;
  EXPECT_EQ(clock.Unwrap(stamp, host), 0.0);
  double fw = 0;
  for (int i = 0; i < 10; ++i) {
    stamp = static_cast<uint16_t>(stamp + 20);
    host += 0.02;
    fw = clock.Unwrap(stamp, host);
  }
  EXPECT_NEAR(fw, 0.2, 1e-12);
  EXPECT_EQ(clock.discontinuities(), 0u);
}

TEST(FirmwareClock, LongGapUsesHostTimeForWraps) {
  FirmwareClock clock;
  clock.Unwrap(1000, 0.0);
  // 70 s of silence (more than one 65.536 s wrap).
  const double fw = clock.Unwrap(static_cast<uint16_t>((1000 + 70000) % 65536), 70.0);
  EXPECT_NEAR(fw, 70.0, 1e-9);
  EXPECT_EQ(clock.discontinuities(), 0u);
}

TEST(FirmwareClock, StepBackwardsCountedNeverReturned) {
  FirmwareClock clock;
  clock.Unwrap(5000, 0.0);
  const double a = clock.Unwrap(5020, 0.02);
  const double b = clock.Unwrap(4000, 0.04);
  EXPECT_GE(b, a);
  EXPECT_EQ(clock.discontinuities(), 1u);
}

TEST(ClockModel, LowerEnvelopeRecoversOffsetAndRate) {
  ClockModelOptions o;
  o.min_span_for_rate_s = 2.0;
  ClockModel model(o);
  std::mt19937 rng(5);
  std::exponential_distribution<double> delay(1.0 / 0.003);  // 3 ms mean transport delay
  const double offset = 1234.5, rate = 1.0 + 50e-6;
  for (int k = 0; k < 500; ++k) {
    const double fw = k * 0.02;
    model.AddSample(fw, offset + rate * fw + 0.0002 + delay(rng));
  }
  EXPECT_NEAR(model.rate(), rate, 1e-5);
  EXPECT_NEAR(model.ToHost(10.0), offset + rate * 10.0, 0.001);
  EXPECT_GT(model.mean_delay(), 0.001);
}

PlanarState Sample(double t, double x, double yaw) {
  PlanarState s;
  s.time = t;
  s.x = x;
  s.yaw = yaw;
  return s;
}

TEST(PoseInterpolator, LinearPositionShortestArcHeading) {
  PoseInterpolator interp;
  interp.Add(Sample(1.00, 0.0, M_PI - 0.1));
  interp.Add(Sample(1.02, 0.2, -M_PI + 0.1));  // crossed +-pi: +0.2 rad
  const PoseQuery q = interp.Query(1.015);
  ASSERT_EQ(q.status, PoseStatus::kOk);
  EXPECT_NEAR(q.pose.x, 0.15, 1e-12);
  EXPECT_NEAR(q.pose.yaw, M_PI - 0.1 + 0.75 * 0.2, 1e-12);
  EXPECT_EQ(q.pose.time, 1.015);
  EXPECT_EQ(q.odometry_time, 1.02);
}

TEST(PoseInterpolator, WheelAnglesAreLinear) {
  PoseInterpolator interp;
  PlanarState a = Sample(1.00, 0.0, 0.0), b = Sample(1.02, 0.2, 0.0);
  a.wheel_left_rad = 1.0;
  a.wheel_right_rad = -2.0;
  b.wheel_left_rad = 1.4;
  b.wheel_right_rad = -1.0;
  interp.Add(a);
  interp.Add(b);
  const PoseQuery q = interp.Query(1.005);
  ASSERT_EQ(q.status, PoseStatus::kOk);
  EXPECT_NEAR(q.pose.wheel_left_rad, 1.1, 1e-12);
  EXPECT_NEAR(q.pose.wheel_right_rad, -1.75, 1e-12);
}

TEST(PoseInterpolator, FlagsInsteadOfStalePoses) {
  PoseInterpolatorOptions o;
  o.max_gap_s = 0.05;
  PoseInterpolator interp(o);
  interp.Add(Sample(1.0, 0.0, 0.0));
  EXPECT_EQ(interp.Query(1.01).status, PoseStatus::kWaiting);  // nothing after it yet
  EXPECT_EQ(interp.Query(0.5).status, PoseStatus::kTooOld);
  interp.Add(Sample(2.0, 1.0, 0.0));                          // the base was silent for 1 s
  EXPECT_EQ(interp.Query(1.5).status, PoseStatus::kGap);
  // 30 ms before the next sample but 970 ms after the previous one: both sides must be close.
  EXPECT_EQ(interp.Query(1.97).status, PoseStatus::kGap);
  interp.Add(Sample(2.02, 1.02, 0.0));                         // data is back
  const PoseQuery q = interp.Query(2.01);
  ASSERT_EQ(q.status, PoseStatus::kOk);
  EXPECT_NEAR(q.pose.x, 1.01, 1e-12);
}

// The bound the e2e script is built around: the angular rate steps from 0 to
// w at t0 and the packet at t0 is lost, so the neighbours are h = 40 ms apart.
// The linear heading errs by w h / 4 at t0 (0.34 deg for 0.6 rad/s), and the
// query says the span was two packet periods.
TEST(PoseInterpolator, LostPacketAtAStepOfTheRateErrsByWHOverFour) {
  const double w = 0.6, t0 = 1.80, h = 0.04;
  auto truth = [&](double t) { return t <= t0 ? 0.0 : w * (t - t0); };
  PoseInterpolator interp;
  interp.Add(Sample(t0 - 0.04, 0, truth(t0 - 0.04)));
  interp.Add(Sample(t0 - 0.02, 0, truth(t0 - 0.02)));
  // (t0 lost)
  interp.Add(Sample(t0 + 0.02, 0, truth(t0 + 0.02)));
  interp.Add(Sample(t0 + 0.04, 0, truth(t0 + 0.04)));
  const PoseQuery at_step = interp.Query(t0);
  ASSERT_EQ(at_step.status, PoseStatus::kOk);
  EXPECT_NEAR(at_step.span_s, h, 1e-12);
  EXPECT_NEAR(at_step.pose.yaw - truth(t0), w * h / 4, 1e-12);
  EXPECT_GT((at_step.pose.yaw - truth(t0)) * 180 / M_PI, 0.3);
  // One packet period on either side of the lost one: exact, span 20 ms.
  for (double t : {t0 - 0.03, t0 + 0.03}) {
    const PoseQuery q = interp.Query(t);
    ASSERT_EQ(q.status, PoseStatus::kOk);
    EXPECT_NEAR(q.span_s, 0.02, 1e-12);
    EXPECT_NEAR(q.pose.yaw, truth(t), 1e-12) << t;
  }
}

TEST(PoseInterpolator, RejectsTimeGoingBackwards) {
  PoseInterpolator interp;
  EXPECT_TRUE(interp.Add(Sample(1.0, 0, 0)));
  EXPECT_FALSE(interp.Add(Sample(1.0, 0, 0)));
  EXPECT_FALSE(interp.Add(Sample(0.9, 0, 0)));
  EXPECT_EQ(interp.size(), 1u);
}

}  // namespace
}  // namespace org
