// `org record` end to end against the pty Kobuki simulator and the synthetic
// camera: the sequence passes `org dataset check` and every written pose is
// the scripted trajectory at the image's time (1 mm, 0.1 deg).

#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "capture/dataset/dataset_check.h"
#include "capture/dataset/sequence.h"
#include "capture/dataset/wheel_angles.h"
#include "capture/diff_drive_odometry.h"
#include "capture/record_session.h"
#include "capture/kobuki_simulator.h"
#include "capture/sequence_recorder.h"
#include "core/error.h"
#include "tests/support/test_dir.h"

namespace org {
namespace {

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

nlohmann::json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// Stands still for 0.52 s (the driver connects then: the odometry origin is
// the trajectory's), then drives straight, arcs left and drives on.
//
// Every 13th packet (k = 12, 25, ..., 90, ...) is corrupted. The script's
// velocity steps (t = 0.52, 1.82, 3.32 s: packets 26, 91, 166) fall on packets
// that arrive: a packet lost exactly at a step of w (e.g. the step at 1.80 s,
// packet 90, that an earlier script had) leaves up to w h / 4 = 0.34 deg
// between its neighbours 40 ms apart, which no interpolation can recover (a
// real base accelerates gradually; recorder_sync_test pins that bound). The
// recorder counts such frames (frames_across_lost_base_packet).
constexpr const char* kTrajectory =
    "initial_time_stamp_ms: 64500\n"
    "initial_ticks: [65400, 100]\n"
    "segments:\n"
    "  - {duration: 0.52, v: 0.0}\n"
    "  - {duration: 1.3, v: 0.2}\n"
    "  - {duration: 1.5, v: 0.15, w: 0.6}\n"
    "  - {duration: 5.0, v: 0.2}\n"
    "faults:\n"
    "  garbage_bytes: 3\n"
    "  checksum_error_every: 13\n";

// Compares every frame's pose with the script; returns the number compared.
size_t ExpectPosesMatchScript(const std::filesystem::path& root, const SequenceId& id,
                              const std::vector<TrajectorySegment>& segments) {
  const Sequence seq = Sequence::Open(root, id);
  const nlohmann::json m = ReadJson(ManifestPath(SequencePaths{root, id}));
  const double start = m["devices"]["base"]["simulator"]["start_monotonic"].get<double>() +
                       m["time_base"]["unix_minus_monotonic_s"].get<double>();
  for (const Frame& f : seq.frames()) {
    const double t = f.odometry.time - start;
    const PlanarState truth = EvaluateTrajectory(segments, t, 0.230);
    const Eigen::Vector3d p = f.odometry.odom_from_base.translation;
    EXPECT_NEAR(p.x(), truth.x, 1e-3) << f.name << " at " << t;
    EXPECT_NEAR(p.y(), truth.y, 1e-3) << f.name << " at " << t;
    EXPECT_NEAR(p.z(), 0.0, 1e-12);
    // Issue 7: 0.1 deg. Measured (2 cores, load 12-14, 10 runs): <= 0.017 deg
    // (encoder tick quantisation) and <= 0.08 mm.
    EXPECT_NEAR(std::remainder(YawOf(f.odometry.odom_from_base.rotation) - truth.yaw, 2 * M_PI), 0.0,
                0.1 * M_PI / 180)
        << f.name << " at " << t;
    EXPECT_TRUE(f.timestamp && std::abs(f.timestamp->image_time - f.odometry.time) < 1e-6);
  }
  return seq.size();
}

RecordOptions SimOptions(const std::filesystem::path& root, const std::string& trajectory, const std::string& camera) {
  RecordOptions o;
  o.camera = camera;
  o.base = "sim:" + trajectory;
  o.recorder.root = root;
  o.recorder.scene = "hall";
  return o;
}

DatasetCheckReport Check(const std::filesystem::path& root) {
  DatasetCheckOptions o;
  o.require_calibration = false;
  o.progress.quiet = true;
  return RunDatasetCheckImpl({root}, o);
}

TEST(RecordE2e, SimulatedBaseAndCameraPassDatasetCheck) {
  testing::TestDir dir;
  WriteText(dir / "traj.yaml", kTrajectory);
  const auto root = dir / "root";
  RecordOptions o = SimOptions(root, (dir / "traj.yaml").string(), "sim:320x240@10");
  o.recorder.duration_s = 3.0;
  std::atomic<bool> stop{false};
  int status_calls = 0, base_ok = 0;
  const RecorderSummary s = RunRecordImpl(o, stop, [&](const RecorderStatus& st) {
    ++status_calls;
    base_ok += st.ToLine().find("base ok") != std::string::npos;
  });
  EXPECT_EQ(s.id.ToString(), "train/hall/001");
  EXPECT_EQ(s.stop_reason, "duration");
  EXPECT_GE(status_calls, 4);
  EXPECT_GE(base_ok, status_calls - 1);

  const DatasetCheckReport report = Check(root);
  EXPECT_TRUE(report.ok()) << report.Summary() << (report.problems.empty() ? "" : report.problems[0]);
  EXPECT_EQ(report.sequences, 1u);

  const SequenceId id{"train", "hall", "001"};
  const nlohmann::json m = ReadJson(ManifestPath(SequencePaths{root, id}));
  EXPECT_TRUE(m["complete"].get<bool>());
  EXPECT_EQ(m["devices"]["base"]["firmware_version"], "1.2.0");
  EXPECT_EQ(m["devices"]["camera"]["width"], 320);
  EXPECT_GT(m["counters"]["parser_checksum_errors"].get<int>(), 3);
  EXPECT_EQ(m["counters"]["odometry_tick_jumps"].get<int>(), 0);
  EXPECT_EQ(m["counters"]["frames_dropped_queue_full"].get<int>(), 0);
  EXPECT_EQ(m["counters"]["frames_flagged_no_odometry"].get<int>(), 0);
  // 10 fps against 1 packet in 13 lost: some frames lie between packets 40 ms apart.
  EXPECT_GT(m["counters"]["frames_across_lost_base_packet"].get<int>(), 0);
  EXPECT_LT(m["counters"]["frames_across_lost_base_packet"].get<int>(), 10);
  const size_t n = ExpectPosesMatchScript(root, id, ReadSimulatorFile(dir / "traj.yaml").segments);
  EXPECT_GE(n, 25u);
  EXPECT_LE(n, 31u);

  // The wheel angles: one row per image, in order, and the heading they
  // imply with Kobuki's wheels is the odometry's (both come from the same
  // ticks, interpolated linearly at the same times).
  const Sequence seq = Sequence::Open(root, id);
  const std::vector<WheelAngleRecord> wheels = ReadWheelAnglesFile(WheelAnglesPath(seq.paths()));
  ASSERT_EQ(wheels.size(), seq.size());
  const DiffDriveOptions kobuki;
  const double r = kobuki.meters_per_tick_left / kobuki.radians_per_tick;
  double turned = 0;
  for (size_t i = 0; i < wheels.size(); ++i) {
    EXPECT_EQ(wheels[i].frame_name, seq.frames()[i].name);
    const double yaw = std::remainder(YawOf(seq.frames()[i].odometry.odom_from_base.rotation) -
                                          YawOf(seq.frames()[0].odometry.odom_from_base.rotation), 2 * M_PI);
    const double from_wheels = r / kobuki.wheel_base *
                               ((wheels[i].right_rad - wheels[0].right_rad) - (wheels[i].left_rad - wheels[0].left_rad));
    EXPECT_NEAR(yaw, std::remainder(from_wheels, 2 * M_PI), 1e-6) << wheels[i].frame_name;
    turned = std::max(turned, std::abs(from_wheels));
  }
  EXPECT_GT(turned, 0.5);  // the arc turned 0.9 rad
}

TEST(RecordE2e, NextSequenceNumberAndMinTravel) {
  testing::TestDir dir;
  WriteText(dir / "traj.yaml", kTrajectory);
  const auto root = dir / "root";
  std::filesystem::create_directories(root / "image/train/hall/003");
  RecordOptions o = SimOptions(root, (dir / "traj.yaml").string(), "sim:160x120@10");
  o.recorder.max_frames = 5;
  o.recorder.min_travel_m = 0.05;
  std::atomic<bool> stop{false};
  const RecorderSummary s = RunRecordImpl(o, stop, nullptr);
  EXPECT_EQ(s.id.seq, "004");
  EXPECT_EQ(s.stop_reason, "max-frames");
  EXPECT_GT(s.status.skipped_min_travel, 0u);  // at 0.2 m/s and 10 fps frames are 0.02 m apart
  const Sequence seq = Sequence::Open(root, s.id);
  ASSERT_EQ(seq.size(), 5u);
  for (size_t i = 1; i < seq.size(); ++i) {
    const double step = (seq.frames()[i].odometry.odom_from_base.translation -
                         seq.frames()[i - 1].odometry.odom_from_base.translation)
                            .norm();
    EXPECT_GE(step, 0.05 - 1e-9);
  }
  // Recording over an existing sequence is refused, never overwritten.
  o.recorder.seq = "004";
  EXPECT_THROW(RunRecordImpl(o, stop, nullptr), UsageError);
}

// The `org record` command itself (skipped when the binary was not built).
TEST(RecordE2e, OrgRecordCommand) {
  const std::string org = testing::OrgBinary();
  if (org.empty() || !std::filesystem::exists(org)) GTEST_SKIP() << "org binary not built";
  testing::TestDir dir;
  WriteText(dir / "traj.yaml", kTrajectory);
  const auto root = dir / "root";
  std::string out;
  const std::string cmd = org + " record --camera sim:320x240@10 --base sim:" + (dir / "traj.yaml").string() +
                          " --out " + root.string() + " --split test --scene hall --duration 2 2>&1";
  ASSERT_EQ(testing::RunCommand(cmd, &out), 0) << out;
  EXPECT_NE(out.find("recorded test/hall/001"), std::string::npos) << out;
  ASSERT_EQ(testing::RunCommand(org + " dataset check --no-calibration " + root.string() + " 2>&1", &out), 0) << out;
  ExpectPosesMatchScript(root, SequenceId{"test", "hall", "001"}, ReadSimulatorFile(dir / "traj.yaml").segments);
  // SIGTERM stops cleanly: queued frames written, manifest completed.
  ASSERT_EQ(testing::RunCommand("timeout --preserve-status -s TERM 3 " + org + " record --simulate --width 160 --height 120 --out " +
                                    root.string() + " --scene term --duration 30 2>&1",
                                &out),
            0)
      << out;
  const nlohmann::json m = ReadJson(ManifestPath(SequencePaths{root, SequenceId{"train", "term", "001"}}));
  EXPECT_TRUE(m["complete"].get<bool>());
  EXPECT_EQ(m["stop_reason"], "signal");
  ASSERT_EQ(testing::RunCommand(org + " devices 2>&1", &out), 0) << out;
  EXPECT_NE(out.find("Bases"), std::string::npos) << out;
}

}  // namespace
}  // namespace org
