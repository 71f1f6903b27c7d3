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

// A 3-odd-second recording from the simulated camera and a base that drives
// straight at 0.2 m/s after 0.5 s, with one fault from `faults_yaml`.
struct FaultRun {
  std::filesystem::path root;
  SequenceId id;
  std::string status_lines;
  nlohmann::json manifest;
  double start = 0;  // the simulator's start, in the sequence's clock
};

FaultRun RecordWithFault(const testing::TestDir& dir, const std::string& faults_yaml, const std::string& scene,
                         double duration_s, double status_interval_s) {
  std::ofstream(dir / "traj.yaml") << "segments:\n  - {duration: 0.5}\n  - {duration: 10, v: 0.2}\n"
                                      "faults:\n  " << faults_yaml << "\n";
  FaultRun run;
  run.root = dir / "root";
  run.id = SequenceId{"train", scene, "001"};
  RecordOptions o;
  o.camera = "sim:160x120@20";
  o.base = "sim:" + (dir / "traj.yaml").string();
  o.recorder.root = run.root;
  o.recorder.scene = scene;
  o.recorder.duration_s = duration_s;
  o.recorder.status_interval_s = status_interval_s;
  std::atomic<bool> stop{false};
  RunRecordImpl(o, stop, [&](const RecorderStatus& st) { run.status_lines += st.ToLine() + "\n"; });
  run.manifest = ReadJson(ManifestPath(SequencePaths{run.root, run.id}));
  const double offset = run.manifest["time_base"]["unix_minus_monotonic_s"].get<double>();
  run.start = run.manifest["devices"]["base"]["simulator"]["start_monotonic"].get<double>() + offset;
  return run;
}

// Whether the manifest lists a closed gap of `reason` whose start and end,
// relative to the simulator's start, satisfy `fits`.
template <typename Fits>
bool HasClosedGap(const FaultRun& run, const std::string& reason, Fits fits) {
  for (const auto& g : run.manifest["base_gaps"]) {
    if (g["reason"] != reason || g["end"].is_null()) continue;
    if (fits(g["start"].get<double>() - run.start, g["end"].get<double>() - run.start)) return true;
  }
  return false;
}

// Checks that no frame has a pose from inside (gap_start, gap_end) and that
// every pose follows the script to 1 mm; counts the frames before and after.
void ExpectPosesFollowScript(const FaultRun& run, double gap_start, double gap_end, int* before, int* after) {
  const Sequence seq = Sequence::Open(run.root, run.id);
  *before = *after = 0;
  for (const Frame& f : seq.frames()) {
    const double t = f.odometry.time - run.start;
    EXPECT_FALSE(t > gap_start && t < gap_end) << "frame " << f.name << " at " << t << " s has a pose from the gap";
    (t < gap_start ? *before : *after) += 1;
    const PlanarState truth = EvaluateTrajectory({{0.5, 0, 0}, {10, 0.2, 0}}, t, 0.230);
    EXPECT_NEAR(f.odometry.odom_from_base.translation.x(), truth.x, 1e-3) << f.name;
  }
}

// The camera starts about 1 s after the simulator (clock warm-up); the base
// is silent from 2.0 s to 2.8 s.
TEST(RecordFaultsE2e, BaseFallsSilentThenResumes) {
  testing::TestDir dir;
  const FaultRun run = RecordWithFault(dir, "silence: [[2.0, 0.8]]", "s", 3.2, 0.2);
  const std::string& lines = run.status_lines;
  EXPECT_NE(lines.find("BASE SILENT"), std::string::npos) << lines;
  EXPECT_NE(lines.rfind("base ok"), std::string::npos);
  EXPECT_GT(lines.rfind("base ok"), lines.find("BASE SILENT")) << "status never came back: " << lines;

  // About 0.8 s x 20 fps frames had no odometry on both sides.
  const nlohmann::json& m = run.manifest;
  EXPECT_GE(m["counters"]["frames_flagged_no_odometry"].get<int>(), 10) << m.dump(2);
  EXPECT_LE(m["counters"]["frames_flagged_no_odometry"].get<int>(), 22);
  EXPECT_TRUE(HasClosedGap(run, "silent", [](double a, double b) {
    return std::abs(a - 2.0) < 0.1 && std::abs(b - 2.8) < 0.1;
  })) << m["base_gaps"].dump();

  int before = 0, after = 0;
  ExpectPosesFollowScript(run, 2.0, 2.8, &before, &after);
  EXPECT_GE(before, 10);
  EXPECT_GE(after, 5);  // recording resumed with the base
}

// Unplug and replug: the simulator closes its pty at 2.0 s and opens a new
// one 0.7 s later, moving the udev-style link to it. The driver notices
// (read fails), marks a "disconnected" gap, reopens the link, and the
// recording goes on; frames in the gap are flagged, the rest match the script
// (travel while unplugged is integrated from the ticks on replug).
TEST(RecordFaultsE2e, BaseUnpluggedAndReplugged) {
  testing::TestDir dir;
  const FaultRun run = RecordWithFault(dir, "unplug: [[2.0, 0.7]]", "u", 3.4, 0.1);
  const std::string& lines = run.status_lines;
  EXPECT_NE(lines.find("BASE DISCONNECTED"), std::string::npos) << lines;
  EXPECT_GT(lines.rfind("base ok"), lines.find("BASE DISCONNECTED")) << "never reconnected: " << lines;

  const nlohmann::json& m = run.manifest;
  EXPECT_EQ(m["counters"]["base_reconnects"].get<int>(), 1) << m["counters"].dump();
  EXPECT_EQ(m["counters"]["odometry_tick_jumps"].get<int>(), 0);
  // Noticed at the first failed read; closed at the first packet after the
  // reopen (the driver retries every reopen_interval_s).
  EXPECT_TRUE(HasClosedGap(run, "disconnected", [](double a, double b) {
    return std::abs(a - 2.0) < 0.15 && b > 2.65 && b < 3.2;
  })) << m["base_gaps"].dump();
  EXPECT_GE(m["counters"]["frames_flagged_no_odometry"].get<int>(), 10);

  int before = 0, after = 0;
  ExpectPosesFollowScript(run, 2.0, 2.7, &before, &after);
  EXPECT_GE(after, 4);  // recording resumed with the base
  DatasetCheckOptions check;
  check.require_calibration = false;
  check.progress.quiet = true;
  EXPECT_TRUE(RunDatasetCheckImpl({run.root}, check).ok());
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
