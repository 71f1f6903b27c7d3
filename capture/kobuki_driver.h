#pragma once

// The Kobuki base as a stream of time-stamped odometry: a thread reads the
// serial device, frames and decodes packets (kobuki_protocol.h,
// kobuki_messages.h), maps the firmware clock to the host monotonic clock
// (clock_model.h) and integrates wheel odometry (diff_drive_odometry.h).
// Every decoded basic-sensor packet is handed to a callback, which must be
// quick (it runs on the reader thread; the recorder only buffers it).
//
// Faults are noticed and recorded as gaps, never hidden: no packet for
// `silence_timeout_s` marks the base silent until packets return; a read
// error or hang-up (USB unplug) closes the device and reopens the same path
// every `reopen_interval_s` (udev re-creates /dev/kobuki or /dev/ttyUSB0 on
// replug), clearing the parser. On (re)connect the driver asks for the
// hardware and firmware versions and the unique id (command 9).

#include <atomic>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "capture/clock_model.h"
#include "capture/diff_drive_odometry.h"
#include "capture/kobuki_messages.h"
#include "capture/kobuki_protocol.h"

namespace org {

struct KobukiDriverOptions {
  // Serial device (e.g. /dev/ttyUSB0, /dev/kobuki, a pty), or "usb" / "usb:<serial>"
  // (found by USB id at every (re)open, so a replug onto another ttyUSBn is followed).
  std::string device;
  DiffDriveOptions odometry;
  ClockModelOptions clock;
  kobuki::FrameParserOptions parser;
  // No packet for this long (s) marks the base silent (packets come at 50 Hz).
  double silence_timeout_s = 0.1;
  // Seconds between attempts to reopen a device that went away.
  double reopen_interval_s = 0.2;
  // Ask for versions and the unique id after connecting.
  bool request_info = true;
  bool Check(std::string* why) const;
};

// One basic-sensor packet, decoded and integrated.
struct BaseSample {
  double time = 0.0;          // host monotonic s (firmware clock, mapped)
  double arrival_time = 0.0;  // host monotonic s when read
  double firmware_time = 0.0; // s, unwrapped firmware clock
  kobuki::BasicSensorData basic;
  std::optional<kobuki::InertialData> inertial;
  PlanarState state;          // odometry after this packet (state.time = time)
  double clock_rate = 1.0;    // clock model after this packet:
  double clock_offset = 0.0;  //   host = clock_offset + clock_rate * firmware_time
  bool odometry_ok = true;    // false: step rejected (tick jump)
};

// A stretch without data from the base.
struct BaseGap {
  double start = 0.0;  // host monotonic s
  double end = 0.0;    // 0 while still open
  std::string reason;  // "connecting" (until the first packet), "silent" or "disconnected"
};

struct KobukiDriverStatus {
  bool connected = false;
  bool silent = true;              // no recent packet
  double last_packet_age_s = -1;   // -1: never
  double battery_volts = 0.0;
  PlanarState state;
  kobuki::FrameParserCounters parser;
  OdometryCounters odometry;
  uint64_t clock_discontinuities = 0;
  uint64_t packets = 0;
  uint64_t reconnects = 0;
  double clock_rate = 1.0, clock_offset = 0.0, clock_mean_delay = 0.0;
  std::optional<kobuki::VersionInfo> hardware_version, firmware_version;
  std::optional<kobuki::UniqueDeviceId> unique_id;
  std::vector<BaseGap> gaps;
};

class KobukiDriver {
 public:
  using Callback = std::function<void(const BaseSample&)>;
  KobukiDriver(KobukiDriverOptions options, Callback callback);
  ~KobukiDriver();
  KobukiDriver(const KobukiDriver&) = delete;
  KobukiDriver& operator=(const KobukiDriver&) = delete;

  // Starts the reader thread (the device may appear later).
  void Start();
  void Stop();
  KobukiDriverStatus status() const;
  // Waits until a packet has been decoded (true) or the timeout passes.
  bool WaitForData(double timeout_s) const;

 private:
  void Loop();
  void HandlePayload(const std::vector<uint8_t>& payload, double arrival);
  void OpenGap(double t, const std::string& reason);
  void CloseGap(double t);

  KobukiDriverOptions options_;
  Callback callback_;
  std::atomic<bool> running_{false};
  std::thread thread_;
  kobuki::KobukiFrameParser parser_;
  FirmwareClock firmware_clock_;
  ClockModel clock_;
  DiffDriveOdometry odometry_;
  double last_packet_time_ = -1;
  mutable std::mutex mutex_;
  KobukiDriverStatus status_;
};

}  // namespace org
