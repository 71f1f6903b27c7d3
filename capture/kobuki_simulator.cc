#include "capture/kobuki_simulator.h"

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <random>

#include "capture/kobuki_protocol.h"
#include "core/error.h"
#include "core/yaml_fields.h"

namespace org {

double MonotonicSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool KobukiSimulatorOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(rate_hz > 0 && rate_hz <= 1000)) return fail("rate_hz must be in (0, 1000]");
  if (!(meters_per_tick > 0) || !(wheel_base > 0)) return fail("meters_per_tick and wheel_base must be > 0");
  for (const auto& s : segments) {
    if (!(s.duration >= 0) || !std::isfinite(s.v) || !std::isfinite(s.w)) return fail("bad trajectory segment");
  }
  if (garbage_bytes < 0 || checksum_error_every < 0 || truncate_every < 0) return fail("fault counts must be >= 0");
  return true;
}

double KobukiSimulatorOptions::TrajectoryDuration() const {
  double t = 0;
  for (const auto& s : segments) t += s.duration;
  return t;
}

namespace {

std::vector<TimeInterval> ReadIntervals(const YamlFields& yaml, const std::string& key) {
  std::vector<TimeInterval> out;
  const YAML::Node node = yaml.Optional(key);
  if (!node || node.IsNull()) return out;
  if (!node.IsSequence()) yaml.Fail(key, "expected a list of [start, duration] pairs");
  for (size_t i = 0; i < node.size(); ++i) {
    const auto v = yaml.ToDoubles(node[i], key + "[" + std::to_string(i) + "]", 2);
    if (v[0] < 0 || v[1] < 0) yaml.Fail(key, "start and duration must be >= 0");
    out.push_back({v[0], v[1]});
  }
  return out;
}

}  // namespace

KobukiSimulatorOptions ReadSimulatorFile(const std::filesystem::path& path) {
  const YamlFields yaml = YamlFields::Load(path);
  KobukiSimulatorOptions o;
  if (yaml.Has("rate_hz")) o.rate_hz = yaml.RequiredDouble("rate_hz");
  if (yaml.Has("initial_time_stamp_ms")) {
    const int v = yaml.RequiredInt("initial_time_stamp_ms");
    if (v < 0 || v > 65535) yaml.Fail("initial_time_stamp_ms", "expected 0..65535");
    o.initial_time_stamp_ms = static_cast<uint16_t>(v);
  }
  if (yaml.Has("initial_ticks")) {
    const auto v = yaml.RequiredDoubles("initial_ticks", 2);
    if (v[0] < 0 || v[0] > 65535 || v[1] < 0 || v[1] > 65535) yaml.Fail("initial_ticks", "expected two values in 0..65535");
    o.initial_left_ticks = static_cast<uint16_t>(v[0]);
    o.initial_right_ticks = static_cast<uint16_t>(v[1]);
  }
  const YAML::Node segments = yaml.Required("segments");
  if (!segments.IsSequence() || segments.size() == 0) yaml.Fail("segments", "expected a non-empty list of {duration, v, w}");
  for (size_t i = 0; i < segments.size(); ++i) {
    const std::string key = "segments[" + std::to_string(i) + "]";
    const YAML::Node s = segments[i];
    if (!s.IsMap() || !s["duration"]) yaml.Fail("segments", key + ": expected {duration, v, w}");
    TrajectorySegment seg;
    seg.duration = yaml.ToDouble(s["duration"], key + ".duration");
    if (s["v"]) seg.v = yaml.ToDouble(s["v"], key + ".v");
    if (s["w"]) seg.w = yaml.ToDouble(s["w"], key + ".w");
    if (seg.duration < 0) yaml.Fail("segments", key + ".duration: expected >= 0");
    o.segments.push_back(seg);
  }
  if (yaml.Has("faults.garbage_bytes")) o.garbage_bytes = yaml.RequiredInt("faults.garbage_bytes");
  if (yaml.Has("faults.checksum_error_every")) o.checksum_error_every = yaml.RequiredInt("faults.checksum_error_every");
  if (yaml.Has("faults.truncate_every")) o.truncate_every = yaml.RequiredInt("faults.truncate_every");
  o.silences = ReadIntervals(yaml, "faults.silence");
  o.unplugs = ReadIntervals(yaml, "faults.unplug");
  std::string why;
  if (!o.Check(&why)) throw FormatError(path.string(), "faults", why);
  return o;
}

PlanarState EvaluateTrajectory(const std::vector<TrajectorySegment>& segments, double t, double wheel_base,
                               double* left, double* right) {
  PlanarState s;
  double sl = 0, sr = 0, elapsed = 0;
  for (const auto& seg : segments) {
    if (elapsed >= t) break;
    const double dt = std::min(seg.duration, t - elapsed);
    const double th = seg.w * dt;
    if (std::abs(seg.w) < 1e-12) {
      s.x += seg.v * dt * std::cos(s.yaw);
      s.y += seg.v * dt * std::sin(s.yaw);
    } else {
      s.x += seg.v / seg.w * (std::sin(s.yaw + th) - std::sin(s.yaw));
      s.y -= seg.v / seg.w * (std::cos(s.yaw + th) - std::cos(s.yaw));
    }
    s.yaw += th;
    s.distance += std::abs(seg.v) * dt;
    sl += (seg.v - 0.5 * seg.w * wheel_base) * dt;
    sr += (seg.v + 0.5 * seg.w * wheel_base) * dt;
    s.v = seg.v;
    s.w = seg.w;
    elapsed += dt;
  }
  if (elapsed < t) s.v = s.w = 0;  // standing still after the script
  s.time = t;
  if (left) *left = sl;
  if (right) *right = sr;
  return s;
}

KobukiSimulator::KobukiSimulator(KobukiSimulatorOptions options) : options_(std::move(options)) {
  std::string why;
  ORG_CHECK(options_.Check(&why)) << why;
}

KobukiSimulator::~KobukiSimulator() { Stop(); }

void KobukiSimulator::OpenPty() {
  termios tio{};
  ::cfmakeraw(&tio);
  ::cfsetispeed(&tio, B115200);
  ::cfsetospeed(&tio, B115200);
  char name[256] = {0};
  if (::openpty(&master_fd_, &slave_fd_, name, &tio, nullptr) != 0) {
    throw Error(std::string("cannot open a pseudo-terminal: ") + std::strerror(errno));
  }
  ::fcntl(master_fd_, F_SETFL, ::fcntl(master_fd_, F_GETFL) | O_NONBLOCK);
  ::fcntl(master_fd_, F_SETFD, FD_CLOEXEC);
  ::fcntl(slave_fd_, F_SETFD, FD_CLOEXEC);
  {
    std::lock_guard lock(mutex_);
    slave_name_ = name;
  }
  if (!options_.link_path.empty()) {
    std::error_code ec;
    const auto tmp = options_.link_path.string() + ".new";
    std::filesystem::remove(tmp, ec);
    std::filesystem::create_symlink(name, tmp, ec);
    if (!ec) std::filesystem::rename(tmp, options_.link_path, ec);
    if (ec) throw Error("cannot link " + options_.link_path.string() + " to " + name + ": " + ec.message());
  }
}

void KobukiSimulator::ClosePty() {
  if (!options_.link_path.empty()) {
    std::error_code ec;
    std::filesystem::remove(options_.link_path, ec);
  }
  if (master_fd_ >= 0) ::close(master_fd_);
  if (slave_fd_ >= 0) ::close(slave_fd_);
  master_fd_ = slave_fd_ = -1;
}

void KobukiSimulator::Start() {
  ORG_CHECK(!running_) << "simulator already started";
  OpenPty();
  start_time_ = MonotonicSeconds() + 0.01;
  running_ = true;
  thread_ = std::thread([this] { Loop(); });
}

void KobukiSimulator::Stop() {
  if (!running_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
  ClosePty();
}

std::string KobukiSimulator::device_path() const {
  if (!options_.link_path.empty()) return options_.link_path.string();
  std::lock_guard lock(mutex_);
  return slave_name_;
}

KobukiSimulatorCounters KobukiSimulator::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

std::vector<uint8_t> KobukiSimulator::BuildPacket(int64_t k, bool with_extra) {
  const double t = static_cast<double>(k) / options_.rate_hz;
  double left = 0, right = 0;
  const PlanarState s = EvaluateTrajectory(options_.segments, t, options_.wheel_base, &left, &right);
  kobuki::BasicSensorData basic;
  basic.time_stamp_ms = static_cast<uint16_t>(options_.initial_time_stamp_ms + std::llround(t * 1000.0));
  basic.left_encoder = static_cast<uint16_t>(options_.initial_left_ticks + std::llround(left / options_.meters_per_tick));
  basic.right_encoder =
      static_cast<uint16_t>(options_.initial_right_ticks + std::llround(right / options_.meters_per_tick));
  basic.battery_decivolt = options_.battery_decivolt;
  basic.left_pwm = static_cast<int8_t>(std::clamp(left == 0 ? 0.0 : s.v * 100, -100.0, 100.0));
  basic.right_pwm = basic.left_pwm;
  kobuki::InertialData inertial;
  double deg = std::remainder(s.yaw * 180.0 / M_PI, 360.0);  // [-180, 180]
  inertial.angle_centideg = static_cast<int16_t>(std::clamp(std::lround(deg * 100.0), -18000L, 17999L));
  inertial.angle_rate_centideg = static_cast<int16_t>(std::lround(s.w * 180.0 / M_PI * 100.0));
  std::vector<uint8_t> payload = kobuki::EncodeBasicSensorData(basic);
  const auto in = kobuki::EncodeInertialData(inertial);
  payload.insert(payload.end(), in.begin(), in.end());
  if (with_extra) {
    std::vector<uint8_t> extra;
    if (pending_extra_ & kobuki::kRequestHardwareVersion)
      extra = kobuki::EncodeVersion(kobuki::kHardwareVersion, options_.hardware_version);
    if (pending_extra_ & kobuki::kRequestFirmwareVersion) {
      const auto v = kobuki::EncodeVersion(kobuki::kFirmwareVersion, options_.firmware_version);
      extra.insert(extra.end(), v.begin(), v.end());
    }
    if (pending_extra_ & kobuki::kRequestUniqueDeviceId) {
      const auto v = kobuki::EncodeUniqueDeviceId(options_.unique_id);
      extra.insert(extra.end(), v.begin(), v.end());
    }
    payload.insert(payload.end(), extra.begin(), extra.end());
  }
  return kobuki::EncodeFrame(payload);
}

void KobukiSimulator::Loop() {
  std::mt19937 rng(options_.seed);
  kobuki::KobukiFrameParser command_parser;
  bool unplugged = false;
  for (int64_t k = 0; running_; ++k) {
    const double due = start_time_ + static_cast<double>(k) / options_.rate_hz;
    const double wait = due - MonotonicSeconds();
    if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
    if (!running_) break;
    const double t = static_cast<double>(k) / options_.rate_hz;

    bool in_unplug = false;
    for (const auto& u : options_.unplugs) in_unplug = in_unplug || u.Contains(t);
    if (in_unplug != unplugged) {
      unplugged = in_unplug;
      if (unplugged) {
        ClosePty();
        std::lock_guard lock(mutex_);
        ++counters_.unplugs;
      } else {
        OpenPty();
        command_parser.Reset();
      }
    }
    if (unplugged) continue;

    // Commands from the host (non-blocking).
    uint8_t buf[256];
    for (;;) {
      const ssize_t n = ::read(master_fd_, buf, sizeof(buf));
      if (n <= 0) break;
      for (const auto& payload : command_parser.Feed({buf, static_cast<size_t>(n)})) {
        const kobuki::Command cmd = kobuki::DecodeCommand(payload);
        std::lock_guard lock(mutex_);
        ++counters_.commands_received;
        if (cmd.request_extra) {
          pending_extra_ |= *cmd.request_extra;
          ++counters_.extra_requests;
        }
      }
    }

    bool silent = false;
    for (const auto& s : options_.silences) silent = silent || s.Contains(t);
    if (silent) {
      std::lock_guard lock(mutex_);
      ++counters_.packets_silenced;
      continue;
    }
    std::vector<uint8_t> packet = BuildPacket(k, pending_extra_ != 0);
    pending_extra_ = 0;
    const int64_t n = k + 1;
    bool corrupted = false, truncated = false;
    if (options_.checksum_error_every > 0 && n % options_.checksum_error_every == 0) {
      packet[3 + 4] ^= 0x5A;  // a payload byte: the checksum no longer matches
      corrupted = true;
    } else if (options_.truncate_every > 0 && n % options_.truncate_every == 0) {
      packet.resize(packet.size() / 2);
      truncated = true;
    }
    for (int i = 0; i < options_.garbage_bytes; ++i) {
      uint8_t b = static_cast<uint8_t>(rng() & 0xFF);
      if (options_.garbage_without_header_bytes && b == kobuki::kHeader0) b = 0x00;
      packet.push_back(b);
    }
    // Non-blocking: if nobody reads, the pty buffer fills and packets are lost,
    // as on a real serial line.
    const ssize_t w = ::write(master_fd_, packet.data(), packet.size());
    (void)w;
    std::lock_guard lock(mutex_);
    ++counters_.packets_sent;
    counters_.packets_corrupted += corrupted;
    counters_.packets_truncated += truncated;
    counters_.garbage_bytes += static_cast<uint64_t>(options_.garbage_bytes);
  }
}

}  // namespace org
