// `org record` under faults: the base falls silent mid-run (status says so,
// frames in the gap are flagged and left out, recording goes on and resumes);
// the recorder is killed with SIGKILL (what was written stays readable).

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "capture/dataset/dataset_check.h"
#include "capture/dataset/sequence.h"
#include "capture/record_session.h"
#include "capture/kobuki_simulator.h"
#include "capture/sequence_recorder.h"
#include "tests/support/test_dir.h"

namespace org {
namespace {

nlohmann::json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(RecordFaultsE2e, BaseFallsSilentThenResumes) {
  testing::TestDir dir;
  // The camera starts about 1 s after the simulator (clock warm-up); the base
  // is silent from 2.0 s to 2.8 s.
  std::ofstream(dir / "traj.yaml") << "segments:\n  - {duration: 0.5}\n  - {duration: 10, v: 0.2}\n"
                                      "faults:\n  silence: [[2.0, 0.8]]\n";
  const auto root = dir / "root";
  RecordOptions o;
  o.camera = "sim:160x120@20";
  o.base = "sim:" + (dir / "traj.yaml").string();
  o.recorder.root = root;
  o.recorder.scene = "s";
  o.recorder.duration_s = 3.2;
  o.recorder.status_interval_s = 0.2;
  std::atomic<bool> stop{false};
  std::string lines;
  RunRecordImpl(o, stop, [&](const RecorderStatus& st) { lines += st.ToLine() + "\n"; });
  EXPECT_NE(lines.find("BASE SILENT"), std::string::npos) << lines;
  EXPECT_NE(lines.rfind("base ok"), std::string::npos);
  EXPECT_GT(lines.rfind("base ok"), lines.find("BASE SILENT")) << "status never came back: " << lines;

  const SequenceId id{"train", "s", "001"};
  const nlohmann::json m = ReadJson(ManifestPath(SequencePaths{root, id}));
  const double offset = m["time_base"]["unix_minus_monotonic_s"].get<double>();
  const double start = m["devices"]["base"]["simulator"]["start_monotonic"].get<double>() + offset;
  // About 0.8 s x 20 fps frames had no odometry on both sides.
  EXPECT_GE(m["counters"]["frames_flagged_no_odometry"].get<int>(), 10) << m.dump(2);
  EXPECT_LE(m["counters"]["frames_flagged_no_odometry"].get<int>(), 22);
  bool found_gap = false;
  for (const auto& g : m["base_gaps"]) {
    if (g["reason"] != "silent" || g["end"].is_null()) continue;
    const double a = g["start"].get<double>() - start, b = g["end"].get<double>() - start;
    if (std::abs(a - 2.0) < 0.1 && std::abs(b - 2.8) < 0.1) found_gap = true;
  }
  EXPECT_TRUE(found_gap) << m["base_gaps"].dump();

  const Sequence seq = Sequence::Open(root, id);
  int before = 0, after = 0;
  for (const Frame& f : seq.frames()) {
    const double t = f.odometry.time - start;
    EXPECT_FALSE(t > 2.0 && t < 2.8) << "frame " << f.name << " at " << t << " s has a pose from the silent stretch";
    (t < 2.0 ? before : after) += 1;
    const PlanarState truth = EvaluateTrajectory({{0.5, 0, 0}, {10, 0.2, 0}}, t, 0.230);
    EXPECT_NEAR(f.odometry.odom_from_base.translation.x(), truth.x, 1e-3) << f.name;
  }
  EXPECT_GE(before, 10);
  EXPECT_GE(after, 5);  // recording resumed with the base
}

// Unplug and replug: the simulator closes its pty at 2.0 s and opens a new
// one 0.7 s later, moving the udev-style link to it. The driver notices
// (read fails), marks a "disconnected" gap, reopens the link, and the
// recording goes on; frames in the gap are flagged, the rest match the script.
TEST(RecordFaultsE2e, BaseUnpluggedAndReplugged) {
  testing::TestDir dir;
  std::ofstream(dir / "traj.yaml") << "segments:\n  - {duration: 0.5}\n  - {duration: 10, v: 0.2}\n"
                                      "faults:\n  unplug: [[2.0, 0.7]]\n";
  const auto root = dir / "root";
  RecordOptions o;
  o.camera = "sim:160x120@20";
  o.base = "sim:" + (dir / "traj.yaml").string();
  o.recorder.root = root;
  o.recorder.scene = "u";
  o.recorder.duration_s = 3.4;
  o.recorder.status_interval_s = 0.1;
  std::atomic<bool> stop{false};
  std::string lines;
  RunRecordImpl(o, stop, [&](const RecorderStatus& st) { lines += st.ToLine() + "\n"; });
  EXPECT_NE(lines.find("BASE DISCONNECTED"), std::string::npos) << lines;
  EXPECT_GT(lines.rfind("base ok"), lines.find("BASE DISCONNECTED")) << "never reconnected: " << lines;

  const SequenceId id{"train", "u", "001"};
  const nlohmann::json m = ReadJson(ManifestPath(SequencePaths{root, id}));
  const double offset = m["time_base"]["unix_minus_monotonic_s"].get<double>();
  const double start = m["devices"]["base"]["simulator"]["start_monotonic"].get<double>() + offset;
  EXPECT_EQ(m["counters"]["base_reconnects"].get<int>(), 1) << m["counters"].dump();
  EXPECT_EQ(m["counters"]["odometry_tick_jumps"].get<int>(), 0);
  bool found_gap = false;
  for (const auto& g : m["base_gaps"]) {
    if (g["reason"] != "disconnected" || g["end"].is_null()) continue;
    const double a = g["start"].get<double>() - start, b = g["end"].get<double>() - start;
    // Noticed at the first failed read; closed at the first packet after the
    // reopen (the driver retries every reopen_interval_s).
    if (std::abs(a - 2.0) < 0.15 && b > 2.65 && b < 3.2) found_gap = true;
  }
  EXPECT_TRUE(found_gap) << m["base_gaps"].dump();
  EXPECT_GE(m["counters"]["frames_flagged_no_odometry"].get<int>(), 10);

  const Sequence seq = Sequence::Open(root, id);
  int after = 0;
  for (const Frame& f : seq.frames()) {
    const double t = f.odometry.time - start;
    EXPECT_FALSE(t > 2.0 && t < 2.7) << "frame " << f.name << " at " << t << " s has a pose from the unplugged stretch";
    after += t > 2.7;
    // Travel while unplugged is integrated from the ticks on replug: the pose stays right.
    const PlanarState truth = EvaluateTrajectory({{0.5, 0, 0}, {10, 0.2, 0}}, t, 0.230);
    EXPECT_NEAR(f.odometry.odom_from_base.translation.x(), truth.x, 1e-3) << f.name;
  }
  EXPECT_GE(after, 4);  // recording resumed with the base
  DatasetCheckOptions check;
  check.require_calibration = false;
  check.progress.quiet = true;
  EXPECT_TRUE(RunDatasetCheckImpl({root}, check).ok());
}

TEST(RecordFaultsE2e, SigkillLeavesReadableSequence) {
  testing::TestDir dir;
  const auto root = dir / "root";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // The recorder in a child process, killed mid-run by the parent.
    RecordOptions o;
    o.camera = "sim:640x480@15";
    o.base = "sim";
    o.recorder.root = root;
    o.recorder.scene = "k";
    o.recorder.duration_s = 30;
    o.recorder.manifest_interval_s = 0.5;
    std::atomic<bool> stop{false};
    try {
      RunRecordImpl(o, stop, nullptr);
    } catch (...) {
    }
    ::_exit(0);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(3000));
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the recorder ended by itself (status " << status << ")";

  const SequenceId id{"train", "k", "001"};
  const Sequence seq = Sequence::Open(root, id);  // throws if images and rows disagree
  EXPECT_GE(seq.size(), 5u);
  for (size_t i = 0; i < seq.size(); ++i) EXPECT_EQ(seq.ReadImage(i).cols, 640);
  const nlohmann::json m = ReadJson(ManifestPath(SequencePaths{root, id}));  // still valid JSON
  EXPECT_FALSE(m["complete"].get<bool>());
  DatasetCheckOptions check;
  check.require_calibration = false;
  check.progress.quiet = true;
  const DatasetCheckReport report = RunDatasetCheckImpl({root}, check);
  EXPECT_TRUE(report.ok()) << report.Summary() << (report.problems.empty() ? "" : report.problems[0]);
}

}  // namespace
}  // namespace org
