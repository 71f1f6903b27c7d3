#pragma once

// What `org record` and `org devices` do, as library calls (the commands in
// apps/capture_commands.cc only bind flags to these options).
//
// RunRecordImpl opens the camera and the base from their specs, applies the
// calibration bundle's `odometry:` section when there is one, and runs a
// SequenceRecorder. Bases: a serial path (/dev/ttyUSB0, /dev/kobuki), "usb"
// or "usb:<serial>" (found by USB id, followed across replugs), or
// "sim:<trajectory.yaml>" (a KobukiSimulator on a pseudo-terminal, see
// kobuki_simulator.h; "sim" alone drives a built-in loop).

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "capture/camera_source.h"
#include "capture/kobuki_simulator.h"
#include "capture/sequence_recorder.h"

namespace org {

struct RecordOptions {
  // Camera spec: /dev/videoN, opencv:<source>, folder:<dir>, sim[:WxH][@FPS].
  std::string camera = "/dev/video0";
  // Base spec: serial path, usb, usb:<serial>, sim, sim:<trajectory.yaml>.
  std::string base = "/dev/ttyUSB0";
  CameraOptions camera_options;
  // "encoders" or "gyro": where the odometry heading comes from.
  std::string heading = "encoders";
  // Calibration bundle whose odometry: section overrides the Kobuki wheel
  // constants; empty: ROOT/calibration.yaml when it exists.
  std::filesystem::path calibration;
  RecorderOptions recorder;
  bool Check(std::string* why) const;
};

// The built-in trajectory of "--base sim": a 4 s loop of straight runs and turns.
std::vector<TrajectorySegment> DefaultSimTrajectory();

RecorderSummary RunRecordImpl(const RecordOptions& options, const std::atomic<bool>& stop,
                              const std::function<void(const RecorderStatus&)>& on_status);

// Cameras (V4L2 nodes) and bases (FTDI FT232R, serial kobuki_*) found on this
// machine, as text for people and as JSON.
std::string RunDevicesImpl(nlohmann::json* report = nullptr);

}  // namespace org
