// The pty simulator and the driver, end to end over a pseudo-terminal
// (a few seconds each).

#include "capture/kobuki_simulator.h"

#include <atomic>
#include <cmath>
#include <functional>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>

#include "capture/kobuki_driver.h"
#include "core/error.h"
#include "tests/support/test_dir.h"

namespace org {
namespace {

// The samples a driver delivers, from its reader thread.
struct Collected {
  std::mutex mutex;
  std::vector<BaseSample> samples;

  std::function<void(const BaseSample&)> Sink() {
    return [this](const BaseSample& s) {
      std::lock_guard lock(mutex);
      samples.push_back(s);
    };
  }
};

KobukiDriverOptions DriverFor(const KobukiSimulator& sim) {
  KobukiDriverOptions o;
  o.device = sim.device_path();
  return o;
}

void Sleep(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

TEST(KobukiSimulator, DriverFollowsScriptedTrajectoryThroughFaults) {
  KobukiSimulatorOptions so;
  so.segments = {{0.6, 0.25, 0.0}, {0.6, 0.1, 1.0}};
  so.initial_time_stamp_ms = 65300;  // wraps after 0.24 s
  so.garbage_bytes = 5;
  so.checksum_error_every = 7;
  so.truncate_every = 11;
  KobukiSimulator sim(so);
  sim.Start();
  Collected got;
  KobukiDriver driver(DriverFor(sim), got.Sink());
  driver.Start();
  ASSERT_TRUE(driver.WaitForData(3.0));
  Sleep(1.5);
  driver.Stop();
  sim.Stop();
  const KobukiDriverStatus st = driver.status();
  EXPECT_GT(st.parser.checksum_errors, 5u);
  EXPECT_GT(st.parser.garbage_bytes, 100u);
  EXPECT_EQ(st.odometry.tick_jumps, 0u);
  EXPECT_EQ(st.clock_discontinuities, 0u);
  ASSERT_TRUE(st.hardware_version && st.firmware_version && st.unique_id);  // answered command 9
  EXPECT_EQ(st.firmware_version->ToString(), "1.2.0");
  ASSERT_GT(got.samples.size(), 40u);
  // Every packet's pose is the scripted one at the packet's firmware time
  // (the odometry starts where the driver's first packet was: compare steps).
  auto script_time = [&](const BaseSample& s) {
    return static_cast<uint16_t>(s.basic.time_stamp_ms - so.initial_time_stamp_ms) / 1000.0;
  };
  const PlanarState first = EvaluateTrajectory(so.segments, script_time(got.samples[0]), so.wheel_base);
  ASSERT_LT(first.distance, 0.3);  // starts on the straight segment
  for (const auto& s : got.samples) {
    const double t = script_time(s);
    const PlanarState truth = EvaluateTrajectory(so.segments, t, so.wheel_base);
    ASSERT_NEAR(s.state.x + first.x, truth.x, 1e-3) << "at " << t;
    ASSERT_NEAR(s.state.y, truth.y, 1e-3) << "at " << t;
    ASSERT_NEAR(s.state.yaw, truth.yaw, 0.1 * M_PI / 180) << "at " << t;
    // The clock model maps the firmware clock onto the host's within a few ms.
    if (t > 0.8) {
      ASSERT_NEAR(s.time, sim.start_time() + t, 0.005) << "at " << t;
    }
  }
}

TEST(KobukiSimulator, SilenceAndUnplugAreGaps) {
  testing::TestDir dir;
  KobukiSimulatorOptions so;
  so.segments = {{3.0, 0.2, 0.0}};
  so.silences = {{0.4, 0.4}};
  so.unplugs = {{1.2, 0.5}};
  so.link_path = dir / "kobuki";
  KobukiSimulator sim(so);
  sim.Start();
  Collected got;
  KobukiDriver driver(DriverFor(sim), got.Sink());
  driver.Start();
  ASSERT_TRUE(driver.WaitForData(3.0));
  Sleep(0.6 - (MonotonicSeconds() - sim.start_time()));
  EXPECT_TRUE(driver.status().silent);
  Sleep(2.2 - (MonotonicSeconds() - sim.start_time()));
  const KobukiDriverStatus st = driver.status();
  driver.Stop();
  sim.Stop();
  EXPECT_FALSE(st.silent);
  EXPECT_TRUE(st.connected);
  EXPECT_EQ(st.reconnects, 1u);
  EXPECT_EQ(st.odometry.tick_jumps, 0u);  // travel during the unplug is integrated, not a jump
  ASSERT_GE(st.gaps.size(), 3u);           // connecting, silence, unplug
  bool silent = false, unplugged = false;
  for (const auto& g : st.gaps) {
    const double start = g.start - sim.start_time(), length = g.end - g.start;
    if (g.reason == "silent" && std::abs(start - 0.4) < 0.1 && std::abs(length - 0.4) < 0.1) silent = true;
    if (g.reason == "disconnected" && std::abs(start - 1.2) < 0.15 && std::abs(length - 0.5) < 0.35) unplugged = true;
  }
  EXPECT_TRUE(silent);
  EXPECT_TRUE(unplugged);
  // Straight at 0.2 m/s: the distance between the first and last packets,
  // silence and unplug included, is the scripted one.
  std::lock_guard lock(got.mutex);
  ASSERT_GT(got.samples.size(), 30u);
  const auto& a = got.samples.front();
  const auto& b = got.samples.back();
  const double dt = static_cast<uint16_t>(b.basic.time_stamp_ms - a.basic.time_stamp_ms) / 1000.0;
  EXPECT_NEAR(b.state.x - a.state.x, 0.2 * dt, 1e-3);
}

TEST(KobukiSimulator, ReadsTrajectoryFile) {
  testing::TestDir dir;
  const auto path = dir / "traj.yaml";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("segments:\n  - {duration: 1.5, v: 0.2}\n  - {duration: 1, w: 0.5}\nfaults:\n  silence: [[1.0, 0.5]]\n", f);
    std::fclose(f);
  }
  const KobukiSimulatorOptions o = ReadSimulatorFile(path);
  ASSERT_EQ(o.segments.size(), 2u);
  EXPECT_EQ(o.segments[1].w, 0.5);
  EXPECT_EQ(o.TrajectoryDuration(), 2.5);
  ASSERT_EQ(o.silences.size(), 1u);
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("segments:\n  - {v: 0.2}\n", f);
    std::fclose(f);
  }
  EXPECT_THROW(ReadSimulatorFile(path), FormatError);
}

}  // namespace
}  // namespace org
