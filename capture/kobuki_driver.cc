#include "capture/kobuki_driver.h"

#include <chrono>

#include "capture/kobuki_simulator.h"
#include "capture/serial_port.h"
#include "capture/usb_discovery.h"
#include "core/error.h"
#include "core/logging.h"

namespace org {

bool KobukiDriverOptions::Check(std::string* why) const {
  if (device.empty()) {
    if (why) *why = "no base device given";
    return false;
  }
  if (!(silence_timeout_s > 0) || !(reopen_interval_s > 0)) {
    if (why) *why = "silence_timeout_s and reopen_interval_s must be > 0";
    return false;
  }
  return odometry.Check(why) && clock.Check(why) && parser.Check(why);
}

KobukiDriver::KobukiDriver(KobukiDriverOptions options, Callback callback)
    : options_(std::move(options)),
      callback_(std::move(callback)),
      parser_(options_.parser),
      clock_(options_.clock),
      odometry_(options_.odometry) {
  std::string why;
  if (!options_.Check(&why)) throw UsageError("base: " + why);
}

KobukiDriver::~KobukiDriver() { Stop(); }

void KobukiDriver::Start() {
  ORG_CHECK(!running_) << "driver already started";
  running_ = true;
  thread_ = std::thread([this] { Loop(); });
}

void KobukiDriver::Stop() {
  if (!running_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
  std::lock_guard lock(mutex_);
  CloseGap(MonotonicSeconds());
}

KobukiDriverStatus KobukiDriver::status() const {
  std::lock_guard lock(mutex_);
  KobukiDriverStatus s = status_;
  s.last_packet_age_s = last_packet_time_ < 0 ? -1 : MonotonicSeconds() - last_packet_time_;
  return s;
}

bool KobukiDriver::WaitForData(double timeout_s) const {
  const double end = MonotonicSeconds() + timeout_s;
  while (MonotonicSeconds() < end) {
    {
      std::lock_guard lock(mutex_);
      if (status_.packets > 0) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

void KobukiDriver::OpenGap(double t, const std::string& reason) {
  if (!status_.gaps.empty() && status_.gaps.back().end == 0) {
    if (reason == "disconnected") status_.gaps.back().reason = reason;  // the stronger reason wins
    return;
  }
  status_.gaps.push_back({t, 0.0, reason});
}

void KobukiDriver::CloseGap(double t) {
  if (!status_.gaps.empty() && status_.gaps.back().end == 0) status_.gaps.back().end = t;
}

void KobukiDriver::HandlePayload(const std::vector<uint8_t>& payload, double arrival) {
  const kobuki::Feedback fb = kobuki::DecodeFeedback(payload);
  std::optional<BaseSample> sample;
  {
    std::lock_guard lock(mutex_);
    if (fb.hardware_version) status_.hardware_version = fb.hardware_version;
    if (fb.firmware_version) status_.firmware_version = fb.firmware_version;
    if (fb.unique_id) status_.unique_id = fb.unique_id;
    if (!fb.basic) return;
    BaseSample s;
    s.arrival_time = arrival;
    s.basic = *fb.basic;
    s.inertial = fb.inertial;
    s.firmware_time = firmware_clock_.Unwrap(s.basic.time_stamp_ms, arrival);
    clock_.AddSample(s.firmware_time, arrival);
    s.time = clock_.ToHost(s.firmware_time);
    s.odometry_ok = odometry_.Update(s.time, s.basic, s.inertial);
    s.state = odometry_.state();
    s.clock_rate = clock_.rate();
    s.clock_offset = clock_.offset();
    if (!status_.gaps.empty() && status_.gaps.back().end == 0) CloseGap(arrival);
    last_packet_time_ = arrival;
    status_.silent = false;
    ++status_.packets;
    status_.battery_volts = s.basic.BatteryVolts();
    status_.state = s.state;
    status_.odometry = odometry_.counters();
    status_.clock_discontinuities = firmware_clock_.discontinuities();
    status_.clock_rate = clock_.rate();
    status_.clock_offset = clock_.offset();
    status_.clock_mean_delay = clock_.mean_delay();
    sample = s;
  }
  if (sample && callback_) callback_(*sample);
}

void KobukiDriver::Loop() {
  SerialPort port;
  double next_open = 0;
  bool ever_connected = false;
  std::vector<uint8_t> buffer(4096);
  {
    std::lock_guard lock(mutex_);
    OpenGap(MonotonicSeconds(), "connecting");
  }
  while (running_) {
    const double now = MonotonicSeconds();
    if (!port.is_open()) {
      if (now < next_open) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        continue;
      }
      std::string why;
      const std::string path = ResolveBaseDevice(options_.device);  // usb[:serial] follows a replugged base
      if (path.empty() || !port.Open(path, 115200, &why)) {
        next_open = now + options_.reopen_interval_s;
        continue;
      }
      parser_.Reset();
      {
        std::lock_guard lock(mutex_);
        status_.connected = true;
        if (ever_connected) ++status_.reconnects;
      }
      if (ever_connected) Log().info("base: {} reconnected", options_.device);
      ever_connected = true;
      if (options_.request_info) {
        const auto cmd = kobuki::EncodeFrame(kobuki::EncodeRequestExtra(
            kobuki::kRequestHardwareVersion | kobuki::kRequestFirmwareVersion | kobuki::kRequestUniqueDeviceId));
        port.Write(cmd);
      }
    }
    size_t n = 0;
    const auto r = port.Read(buffer, 20, &n);
    const double arrival = MonotonicSeconds();
    if (r == SerialPort::ReadResult::kDisconnected) {
      port.Close();
      next_open = arrival + options_.reopen_interval_s;
      std::lock_guard lock(mutex_);
      status_.connected = false;
      status_.silent = true;
      OpenGap(arrival, "disconnected");
      Log().warn("base: {} went away; reopening", options_.device);
      continue;
    }
    if (r == SerialPort::ReadResult::kData) {
      for (const auto& payload : parser_.Feed({buffer.data(), n})) HandlePayload(payload, arrival);
      std::lock_guard lock(mutex_);
      status_.parser = parser_.counters();
    }
    std::lock_guard lock(mutex_);
    if (last_packet_time_ >= 0 && arrival - last_packet_time_ > options_.silence_timeout_s && !status_.silent) {
      status_.silent = true;
      OpenGap(last_packet_time_, "silent");
    }
  }
}

}  // namespace org
