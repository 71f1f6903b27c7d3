#include "capture/record_session.h"

#include <unistd.h>

#include "capture/kobuki_simulator.h"
#include "capture/usb_discovery.h"
#include "capture/v4l2_camera.h"
#include "core/calibration_bundle.h"
#include "core/error.h"
#include "core/logging.h"

namespace org {
namespace fs = std::filesystem;

bool RecordOptions::Check(std::string* why) const {
  if (camera.empty() || base.empty()) {
    if (why) *why = "both --camera and --base are needed";
    return false;
  }
  if (heading != "encoders" && heading != "gyro") {
    if (why) *why = "--heading must be 'encoders' or 'gyro', got '" + heading + "'";
    return false;
  }
  return camera_options.Check(why) && recorder.Check(why);
}

std::vector<TrajectorySegment> DefaultSimTrajectory() {
  return {{1.0, 0.2, 0.0}, {1.0, 0.1, 0.6}, {1.0, 0.2, 0.0}, {1.0, 0.1, -0.6}};
}

RecorderSummary RunRecordImpl(const RecordOptions& options, const std::atomic<bool>& stop,
                              const std::function<void(const RecorderStatus&)>& on_status) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("record: " + why);

  KobukiDriverOptions base;
  base.device = options.base;
  const fs::path bundle_path =
      !options.calibration.empty() ? options.calibration : options.recorder.root / "calibration.yaml";
  nlohmann::json devices = nlohmann::json::object();
  std::error_code ec;
  if (fs::exists(bundle_path, ec)) {
    const CalibrationBundle bundle = CalibrationBundle::Read(bundle_path);
    if (bundle.odometry) {
      base.odometry = DiffDriveOptions::FromWheelParams(*bundle.odometry);
      devices["base"]["odometry_from"] = bundle_path.string();
    }
  } else if (!options.calibration.empty()) {
    throw UsageError("record: calibration bundle " + options.calibration.string() + " does not exist");
  }
  base.odometry.heading_source = options.heading == "gyro" ? HeadingSource::kGyro : HeadingSource::kEncoders;

  std::unique_ptr<KobukiSimulator> simulator;
  if (options.base == "sim" || options.base.rfind("sim:", 0) == 0) {
    KobukiSimulatorOptions sim;
    if (options.base == "sim") {
      sim.segments = DefaultSimTrajectory();
    } else {
      sim = ReadSimulatorFile(options.base.substr(4));
    }
    if (!sim.unplugs.empty())
      sim.link_path = fs::temp_directory_path() / ("org-kobuki-sim-" + std::to_string(::getpid()));
    simulator = std::make_unique<KobukiSimulator>(sim);
    simulator->Start();
    base.device = simulator->device_path();
    devices["base"]["simulator"] = {{"spec", options.base},
                                    {"pty", base.device},
                                    {"start_monotonic", simulator->start_time()},
                                    {"rate_hz", sim.rate_hz}};
  } else {
    const std::string tty = ResolveBaseDevice(options.base);
    if (!tty.empty()) {
      if (const auto latency = ReadLatencyTimer(tty)) {
        devices["base"]["latency_timer_ms"] = *latency;
        if (*latency != 1) {
          UsbSerialDevice d;
          d.tty = tty;
          d.latency_timer_ms = *latency;
          Log().warn("record: {}", LatencyTimerWarning(d));
        }
      }
    }
    for (const auto& d : FindKobukiBases()) {
      if (d.tty == tty) devices["base"]["usb"] = {{"serial", d.serial}, {"port", d.port_path}, {"product", d.product}};
    }
  }

  std::unique_ptr<CameraSource> camera = OpenCamera(options.camera, options.camera_options);
  SequenceRecorder recorder(options.recorder, camera.get(), base, devices);
  RecorderSummary summary = recorder.Run(stop, on_status);
  if (simulator) simulator->Stop();
  return summary;
}

std::string RunDevicesImpl(nlohmann::json* report) {
  nlohmann::json j;
  std::string text = "Cameras (V4L2):\n";
  j["cameras"] = nlohmann::json::array();
  const auto cameras = ListV4l2Devices();
  for (const auto& c : cameras) {
    if (!c.capture && !c.card.empty()) continue;  // metadata nodes
    text += "  " + c.path + "  " + (c.card.empty() ? "(cannot open)" : c.card) + "  " + c.driver + "  " + c.bus_info + "\n";
    j["cameras"].push_back({{"path", c.path}, {"card", c.card}, {"driver", c.driver}, {"bus", c.bus_info}});
  }
  if (j["cameras"].empty()) text += "  none found\n";
  text += "Bases (FTDI 0403:6001):\n";
  std::string note;
  j["bases"] = nlohmann::json::array();
  for (const auto& d : FindFtdiDevices(&note)) {
    text += "  " + (d.tty.empty() ? std::string("(no tty)") : d.tty) + "  serial " +
            (d.serial.empty() ? std::string("?") : d.serial) + "  usb " + d.port_path +
            (d.is_kobuki() ? "  Kobuki" : "  (not a Kobuki serial)") +
            (d.latency_timer_ms >= 0 ? "  latency " + std::to_string(d.latency_timer_ms) + " ms" : "") + "\n";
    const std::string warning = LatencyTimerWarning(d);
    if (!warning.empty()) text += "    warning: " + warning + "\n";
    j["bases"].push_back({{"tty", d.tty}, {"serial", d.serial}, {"port", d.port_path}, {"kobuki", d.is_kobuki()},
                          {"latency_timer_ms", d.latency_timer_ms}});
  }
  if (j["bases"].empty()) text += "  none found\n";
  if (!note.empty()) text += "note: " + note + "\n";
  text += "Simulated devices are always available: --camera sim:1920x1080@10 --base sim[:trajectory.yaml]\n";
  if (report) *report = j;
  return text;
}

}  // namespace org
