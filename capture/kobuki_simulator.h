#pragma once

// A Kobuki base simulated behind a pseudo-terminal (openpty: no kernel
// module, no hardware). A thread streams the real protocol at 50 Hz - basic
// sensor data (firmware ms clock, u16 encoder ticks) and inertial data
// (heading in 0.01 deg) - computed exactly from a scripted trajectory of
// constant-velocity segments, and answers "request extra" (command 9) with
// hardware/firmware versions and the unique id. Faults can be injected:
// garbage between packets, corrupted checksums, truncated packets, silence
// (nothing sent for a while) and unplug (the pty is closed, then a new one
// opened and `link_path` pointed at it, as udev does for a replugged base).
//
// The trajectory starts at the origin facing +x; after the last segment the
// base stands still. Packet k is sent at host time start + k / rate_hz and
// describes the trajectory at that instant.
//
// Trajectory file (YAML):
//   rate_hz: 50                      # optional
//   initial_time_stamp_ms: 64000     # optional: u16, near the wrap
//   initial_ticks: [65000, 200]      # optional: left, right
//   segments:                        # v m/s, w rad/s, duration s
//     - {duration: 2.0, v: 0.2, w: 0.0}
//   faults:                          # optional
//     garbage_bytes: 0               # random bytes after every packet
//     checksum_error_every: 0        # corrupt every n-th packet (0: never)
//     truncate_every: 0              # cut every n-th packet short
//     silence: [[1.0, 0.5]]          # [start s, duration s] with nothing sent
//     unplug: [[2.0, 1.0]]           # [start s, duration s] with the pty gone

#include <atomic>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "capture/diff_drive_odometry.h"
#include "capture/kobuki_messages.h"

namespace org {

struct TrajectorySegment {
  double duration = 0.0;  // s
  double v = 0.0;         // m/s
  double w = 0.0;         // rad/s
};

struct TimeInterval {
  double start = 0.0;     // s after the simulator started
  double duration = 0.0;  // s
  bool Contains(double t) const { return t >= start && t < start + duration; }
};

struct KobukiSimulatorOptions {
  std::vector<TrajectorySegment> segments;
  // Packets per second (the real base: 50).
  double rate_hz = 50.0;
  // First firmware time stamp (ms); near 65535 to exercise the wrap.
  uint16_t initial_time_stamp_ms = 64000;
  // First encoder readings; near 65535 to exercise the wrap.
  uint16_t initial_left_ticks = 65000;
  uint16_t initial_right_ticks = 200;
  // Wheel geometry used to turn the trajectory into ticks.
  double meters_per_tick = 0.000085292090;
  double wheel_base = 0.230;
  // Battery reading (0.1 V).
  uint8_t battery_decivolt = 162;
  kobuki::VersionInfo hardware_version{1, 0, 4};
  kobuki::VersionInfo firmware_version{1, 2, 0};
  kobuki::UniqueDeviceId unique_id{0x0C1A2B3C, 0x4D5E6F70, 0x81920A1B};
  // Faults (see the file comment).
  int garbage_bytes = 0;
  int checksum_error_every = 0;
  int truncate_every = 0;
  std::vector<TimeInterval> silences;
  std::vector<TimeInterval> unplugs;
  // Garbage never contains 0xAA (a random false header could, once in a
  // while, pass the checksum; the parser tests cover that case).
  bool garbage_without_header_bytes = true;
  // Where to put a symlink to the current pty (empty: none).
  std::filesystem::path link_path;
  uint32_t seed = 1;

  bool Check(std::string* why) const;
  // Total scripted time (s).
  double TrajectoryDuration() const;
};

// Reads a trajectory file (format above); FormatError names file and key.
KobukiSimulatorOptions ReadSimulatorFile(const std::filesystem::path& path);

// The scripted state at time t (s since start): exact arcs. `left`/`right`
// receive the wheel path lengths (m, signed) when non-null.
PlanarState EvaluateTrajectory(const std::vector<TrajectorySegment>& segments, double t, double wheel_base,
                               double* left = nullptr, double* right = nullptr);

struct KobukiSimulatorCounters {
  uint64_t packets_sent = 0;
  uint64_t packets_corrupted = 0;
  uint64_t packets_truncated = 0;
  uint64_t packets_silenced = 0;
  uint64_t garbage_bytes = 0;
  uint64_t commands_received = 0;
  uint64_t extra_requests = 0;
  uint64_t unplugs = 0;
};

class KobukiSimulator {
 public:
  explicit KobukiSimulator(KobukiSimulatorOptions options);
  ~KobukiSimulator();
  KobukiSimulator(const KobukiSimulator&) = delete;
  KobukiSimulator& operator=(const KobukiSimulator&) = delete;

  // Opens the pty and starts streaming. Throws org::Error on failure.
  void Start();
  void Stop();
  // The path a driver opens: link_path if set, else the pty's slave name.
  std::string device_path() const;
  // steady_clock time (s) of packet 0.
  double start_time() const { return start_time_; }
  KobukiSimulatorCounters counters() const;
  const KobukiSimulatorOptions& options() const { return options_; }

 private:
  void OpenPty();
  void ClosePty();
  void Loop();
  std::vector<uint8_t> BuildPacket(int64_t k, bool with_extra);

  KobukiSimulatorOptions options_;
  std::atomic<bool> running_{false};
  std::thread thread_;
  int master_fd_ = -1;
  int slave_fd_ = -1;
  std::string slave_name_;
  double start_time_ = 0.0;
  uint16_t pending_extra_ = 0;
  mutable std::mutex mutex_;
  KobukiSimulatorCounters counters_;
};

// steady_clock now, in seconds (the host monotonic clock used everywhere in capture/).
double MonotonicSeconds();

}  // namespace org
