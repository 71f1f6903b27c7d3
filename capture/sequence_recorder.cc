#include "capture/sequence_recorder.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <mutex>
#include <thread>

#include "capture/kobuki_simulator.h"
#include "core/atomic_file.h"
#include "core/calibration_bundle.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/yaml_fields.h"

namespace org {
namespace fs = std::filesystem;

bool RecorderOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (root.empty()) return fail("no output root (--out)");
  if (split != "train" && split != "test") return fail("split must be 'train' or 'test', got '" + split + "'");
  if (scene.empty() || scene.find_first_of("/ \t") != std::string::npos)
    return fail("scene must be a non-empty name without '/' or spaces, got '" + scene + "'");
  if (!seq.empty() && (seq.size() != 3 || seq.find_first_not_of("0123456789") != std::string::npos))
    return fail("seq must be three digits, got '" + seq + "'");
  if (max_frames < 0 || duration_s < 0 || min_travel_m < 0) return fail("max_frames, duration and min_travel must be >= 0");
  if (!(clock_warmup_s >= 0)) return fail("clock_warmup_s must be >= 0");
  if (!(max_pose_wait_s > 0) || !(base_connect_timeout_s > 0)) return fail("max_pose_wait_s and base_connect_timeout_s must be > 0");
  if (!(base_period_s > 0)) return fail("base_period_s must be > 0");
  if (!(manifest_interval_s > 0) || !(status_interval_s > 0)) return fail("manifest and status intervals must be > 0");
  return interpolation.Check(why) && writer.Check(why);
}

std::string RecorderStatus::ToLine() const {
  char text[400];
  std::string base = !base_connected ? "BASE DISCONNECTED" : base_silent ? "BASE SILENT" : "base ok";
  if (base_silent || !base_connected) {
    char s[32];
    std::snprintf(s, sizeof(s), " %.1fs", base_silent_for_s);
    base += s;
  }
  std::snprintf(text, sizeof(text),
                "rec %s  %.1fs  %.1f fps  %llu frames  queue %d/%d  drops %llu+%llu  flagged %llu  %.2f m  %.1f V  %s",
                sequence.c_str(), elapsed_s, fps, static_cast<unsigned long long>(frames_written), queue_depth,
                queue_capacity, static_cast<unsigned long long>(dropped_queue_full),
                static_cast<unsigned long long>(camera_drops), static_cast<unsigned long long>(flagged_no_odometry),
                distance_m, battery_volts, base.c_str());
  return text;
}

std::string NextSequenceNumber(const fs::path& root, const std::string& split, const std::string& scene) {
  int highest = 0;
  std::error_code ec;
  auto scan = [&](const fs::path& dir, bool dirs) {
    if (!fs::is_directory(dir, ec)) return;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      std::string name = e.path().filename().string();
      if (!dirs) {
        // <scene>_<seq>_odom.txt / _ts.txt / _manifest.json
        if (name.rfind(scene + "_", 0) != 0) continue;
        name = name.substr(scene.size() + 1, 3);
      }
      if (name.size() == 3 && name.find_first_not_of("0123456789") == std::string::npos)
        highest = std::max(highest, std::stoi(name));
    }
  };
  scan(root / "image" / split / scene, true);
  scan(root / "odometry" / split / scene, false);
  scan(root / "capture" / split / scene, false);
  ORG_CHECK(highest < 999) << "scene " << scene << " has no free sequence number";
  char text[16];
  std::snprintf(text, sizeof(text), "%03d", highest + 1);
  return text;
}

fs::path ManifestPath(const SequencePaths& p) {
  return p.root / "capture" / p.id.split / p.id.scene / (p.id.scene + "_" + p.id.seq + "_manifest.json");
}
fs::path BaseLogPath(const SequencePaths& p) {
  return p.root / "capture" / p.id.split / p.id.scene / (p.id.scene + "_" + p.id.seq + "_base.txt");
}

SequenceRecorder::SequenceRecorder(RecorderOptions options, CameraSource* camera, KobukiDriverOptions base,
                                   nlohmann::json devices)
    : options_(std::move(options)), camera_(camera), base_(std::move(base)), devices_(std::move(devices)) {
  ORG_CHECK(camera_ != nullptr);
  std::string why;
  if (!options_.Check(&why)) throw UsageError("record: " + why);
}

namespace {

// Odometry shared between the driver's thread and the capture loop.
struct BaseBuffer {
  std::mutex mutex;
  PoseInterpolator interpolator;
  std::string raw_log;
  double unix_offset = 0.0;
  double clock_rate = 1.0, clock_offset = 0.0;  // latest host = offset + rate * firmware
  // Host monotonic time -> firmware time, by the latest clock model.
  double ToFirmware(double host) const { return (host - clock_offset) / clock_rate; }
};

std::string RawLine(const BaseSample& s, double offset) {
  const auto& b = s.basic;
  std::string line = FormatDouble(s.time + offset) + ' ' + FormatDouble(s.arrival_time + offset) + ' ' +
                     FormatDouble(s.firmware_time);
  for (int v : {int(b.time_stamp_ms), int(b.left_encoder), int(b.right_encoder),
                s.inertial ? int(s.inertial->angle_centideg) : 0, s.inertial ? int(s.inertial->angle_rate_centideg) : 0,
                int(b.battery_decivolt), int(b.bumper), int(b.wheel_drop), int(b.cliff), int(b.buttons), int(b.charger),
                int(b.over_current), int(b.left_pwm), int(b.right_pwm)}) {
    line += ' ' + std::to_string(v);
  }
  line += ' ' + FormatDouble(s.state.x) + ' ' + FormatDouble(s.state.y) + ' ' + FormatDouble(s.state.yaw) + ' ' +
          (s.odometry_ok ? "1" : "0") + '\n';
  return line;
}

constexpr const char* kBaseLogHeader =
    "# time arrival_time firmware_time stamp_ms left_ticks right_ticks gyro_centideg gyro_rate_centideg "
    "battery_decivolt bumper wheel_drop cliff buttons charger over_current left_pwm right_pwm x y yaw odometry_ok\n";

struct Flagged {
  double image_time;
  uint64_t sequence;
  std::string reason;
};

class Recording {
 public:
  Recording(const RecorderOptions& options, CameraSource* camera, const KobukiDriverOptions& base,
            const nlohmann::json& devices)
      : options_(options), camera_(camera), base_options_(base), devices_(devices) {}

  RecorderSummary Run(const std::atomic<bool>& stop, const std::function<void(const RecorderStatus&)>& on_status);

 private:
  void ProcessPending(bool draining);
  void Accept(const CameraFrame& frame, const PoseQuery& q);
  void Flag(const CameraFrame& frame, const std::string& reason);
  void FlushBaseLog();
  RecorderStatus Status();
  void WriteManifest(bool complete, const std::string& stop_reason);

  const RecorderOptions& options_;
  CameraSource* camera_;
  KobukiDriverOptions base_options_;
  nlohmann::json devices_;
  SequencePaths paths_;
  BaseBuffer buffer_;
  std::unique_ptr<KobukiDriver> driver_;
  std::unique_ptr<FrameWriter> writer_;
  int base_log_fd_ = -1;
  std::deque<CameraFrame> pending_;
  std::string started_utc_;
  double start_ = 0.0;
  uint64_t captured_ = 0, camera_drops_ = 0, skipped_min_travel_ = 0, accepted_ = 0, across_lost_packet_ = 0;
  std::optional<uint64_t> last_sequence_;
  std::optional<PlanarState> last_kept_;
  std::vector<Flagged> flagged_;
  uint64_t flagged_count_ = 0;
  double fps_ = 0.0, fps_time_ = 0.0;
  uint64_t fps_frames_ = 0;
};

void Recording::Flag(const CameraFrame& frame, const std::string& reason) {
  ++flagged_count_;
  if (flagged_.size() < 10000) flagged_.push_back({frame.time + buffer_.unix_offset, frame.sequence, reason});
}

void Recording::Accept(const CameraFrame& frame, const PoseQuery& q) {
  if (options_.max_frames > 0 && accepted_ >= static_cast<uint64_t>(options_.max_frames)) return;
  if (options_.min_travel_m > 0 && last_kept_) {
    const double moved = std::hypot(q.pose.x - last_kept_->x, q.pose.y - last_kept_->y);
    if (moved < options_.min_travel_m) {
      ++skipped_min_travel_;
      return;
    }
  }
  FrameJob job;
  job.bgr = frame.bgr;
  job.image_time = frame.time + buffer_.unix_offset;
  job.odometry_time = job.image_time;  // the pose is interpolated at the image time
  job.pose = q.pose;
  if (writer_->TryPush(std::move(job))) {
    ++accepted_;
    last_kept_ = q.pose;
    // Interpolated over a lost packet: less certain where the motion changed.
    if (q.span_s > 1.5 * options_.base_period_s) ++across_lost_packet_;
  }
}

void Recording::ProcessPending(bool draining) {
  while (!pending_.empty()) {
    const CameraFrame& f = pending_.front();
    PoseQuery q;
    {
      std::lock_guard lock(buffer_.mutex);
      q = buffer_.interpolator.Query(buffer_.ToFirmware(f.time));
    }
    if (q.status == PoseStatus::kWaiting) {
      if (MonotonicSeconds() - f.time < options_.max_pose_wait_s) {
        if (!draining) return;  // odometry after the image may still come
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        continue;
      }
      Flag(f, "no odometry after the image (base silent or disconnected)");
    } else if (q.status == PoseStatus::kOk) {
      Accept(f, q);
    } else {
      Flag(f, std::string("no odometry on both sides within the bound (") + ToString(q.status) + ")");
    }
    pending_.pop_front();
  }
}

void Recording::FlushBaseLog() {
  std::string text;
  {
    std::lock_guard lock(buffer_.mutex);
    text.swap(buffer_.raw_log);
  }
  if (text.empty() || base_log_fd_ < 0) return;
  if (::write(base_log_fd_, text.data(), text.size()) != static_cast<ssize_t>(text.size())) {
    Log().warn("record: cannot append to {}: {}", BaseLogPath(paths_).string(), std::strerror(errno));
  }
}

RecorderStatus Recording::Status() {
  RecorderStatus s;
  const double now = MonotonicSeconds();
  const FrameWriterCounters w = writer_->counters();
  const KobukiDriverStatus b = driver_->status();
  s.sequence = paths_.id.ToString();
  s.elapsed_s = now - start_;
  if (now - fps_time_ >= 1.0) {
    fps_ = static_cast<double>(w.written - fps_frames_) / (now - fps_time_);
    fps_time_ = now;
    fps_frames_ = w.written;
  }
  s.fps = fps_;
  s.frames_captured = captured_;
  s.frames_written = w.written;
  s.dropped_queue_full = w.dropped_queue_full;
  s.camera_drops = camera_drops_;
  s.flagged_no_odometry = flagged_count_;
  s.skipped_min_travel = skipped_min_travel_;
  s.queue_depth = w.queue_depth;
  s.queue_capacity = w.queue_capacity;
  s.distance_m = b.state.distance;
  s.battery_volts = b.battery_volts;
  s.base_connected = b.connected;
  s.base_silent = b.silent;
  s.base_silent_for_s = b.silent && b.last_packet_age_s > 0 ? b.last_packet_age_s : 0.0;
  return s;
}

void Recording::WriteManifest(bool complete, const std::string& stop_reason) {
  using nlohmann::json;
  const double off = buffer_.unix_offset;
  const KobukiDriverStatus b = driver_->status();
  const FrameWriterCounters w = writer_->counters();
  const CameraInfo cam = camera_->info();
  json m;
  m["format"] = "org-capture-manifest/1";
  m["complete"] = complete;
  m["stop_reason"] = stop_reason;
  m["sequence"] = {{"split", paths_.id.split}, {"scene", paths_.id.scene}, {"seq", paths_.id.seq}};
  m["started_utc"] = started_utc_;
  m["updated_utc"] = IsoTimestampUtc();
  m["time_base"] = {{"written", "unix seconds = host CLOCK_MONOTONIC + unix_minus_monotonic_s"},
                    {"unix_minus_monotonic_s", off},
                    {"start_time", start_ + off}};
  m["files"] = {{"images", fs::relative(paths_.ImageDir(), paths_.root).string()},
                {"odometry", fs::relative(paths_.OdometryPath(), paths_.root).string()},
                {"timestamps", fs::relative(paths_.TimestampPath(), paths_.root).string()},
                {"base_log", fs::relative(BaseLogPath(paths_), paths_.root).string()}};
  json base = {{"device", base_options_.device}, {"connected", b.connected}};
  if (b.hardware_version) base["hardware_version"] = b.hardware_version->ToString();
  if (b.firmware_version) base["firmware_version"] = b.firmware_version->ToString();
  if (b.unique_id) base["unique_id"] = b.unique_id->ToString();
  json devices = devices_;
  devices["camera"].update(json{{"kind", cam.kind}, {"device", cam.device}, {"name", cam.name}, {"bus", cam.bus},
                                {"width", cam.width}, {"height", cam.height}, {"fps", cam.fps},
                                {"controls", cam.controls}, {"time_source", cam.time_source}});
  devices["base"].update(base);
  m["devices"] = devices;
  const DiffDriveOptions& o = base_options_.odometry;
  m["odometry"] = {{"meters_per_tick_left", o.meters_per_tick_left},
                   {"meters_per_tick_right", o.meters_per_tick_right},
                   {"wheel_base", o.wheel_base},
                   {"heading_source", o.heading_source == HeadingSource::kGyro ? "gyro" : "encoders"},
                   {"velocity_frame", "base"}};
  m["synchronisation"] = {{"method", "pose interpolated at the image time (linear position, shortest-arc heading)"},
                          {"max_gap_s", options_.interpolation.max_gap_s},
                          {"max_pose_wait_s", options_.max_pose_wait_s}};
  m["clock_model"] = {{"model", "host = offset + rate * firmware (lower envelope)"},
                      {"rate", b.clock_rate},
                      {"offset_s", b.clock_offset + off},
                      {"mean_delay_s", b.clock_mean_delay},
                      {"discontinuities", b.clock_discontinuities}};
  m["counters"] = {{"frames_captured", captured_},
                   {"frames_written", w.written},
                   {"frames_dropped_queue_full", w.dropped_queue_full},
                   {"frames_failed", w.failed},
                   {"camera_drops", camera_drops_},
                   {"frames_flagged_no_odometry", flagged_count_},
                   {"frames_skipped_min_travel", skipped_min_travel_},
                   {"frames_across_lost_base_packet", across_lost_packet_},
                   {"bytes_written", w.bytes},
                   {"base_packets", b.packets},
                   {"base_reconnects", b.reconnects},
                   {"parser_bytes", b.parser.bytes_in},
                   {"parser_garbage_bytes", b.parser.garbage_bytes},
                   {"parser_checksum_errors", b.parser.checksum_errors},
                   {"parser_bad_length", b.parser.bad_length},
                   {"parser_bad_structure", b.parser.bad_structure},
                   {"odometry_tick_jumps", b.odometry.tick_jumps},
                   {"distance_m", b.state.distance}};
  json gaps = json::array();
  for (const auto& g : b.gaps) {
    json j = {{"start", g.start + off}, {"reason", g.reason}};
    j["end"] = g.end > 0 ? json(g.end + off) : json(nullptr);
    gaps.push_back(j);
  }
  m["base_gaps"] = gaps;
  json flagged = json::array();
  for (const auto& f : flagged_) flagged.push_back({{"image_time", f.image_time}, {"camera_sequence", f.sequence}, {"reason", f.reason}});
  m["flagged_frames"] = flagged;
  m["options"] = {{"max_frames", options_.max_frames},
                  {"duration_s", options_.duration_s},
                  {"min_travel_m", options_.min_travel_m},
                  {"writer_threads", writer_->threads()},
                  {"queue_capacity", options_.writer.queue_capacity},
                  {"png_compression", options_.writer.png.zlib_level},
                  {"png_encoder", options_.writer.png.ToString()},
                  {"fsync_images", options_.writer.fsync_images}};
  if (!w.last_error.empty()) m["last_write_error"] = w.last_error;
  WriteFileAtomic(ManifestPath(paths_), m.dump(2) + "\n");
}

RecorderSummary Recording::Run(const std::atomic<bool>& stop,
                               const std::function<void(const RecorderStatus&)>& on_status) {
  SequenceId id{options_.split, options_.scene,
                options_.seq.empty() ? NextSequenceNumber(options_.root, options_.split, options_.scene) : options_.seq};
  paths_ = SequencePaths{options_.root, id};
  std::error_code ec;
  if (fs::exists(paths_.OdometryPath(), ec) || (fs::is_directory(paths_.ImageDir(), ec) && !fs::is_empty(paths_.ImageDir(), ec)))
    throw UsageError("record: sequence " + id.ToString() + " already exists under " + options_.root.string() +
                     " (leave --seq out to take the next free number)");
  started_utc_ = IsoTimestampUtc();
  buffer_.interpolator = PoseInterpolator(options_.interpolation);
  buffer_.unix_offset =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() - MonotonicSeconds();

  driver_ = std::make_unique<KobukiDriver>(base_options_, [this](const BaseSample& s) {
    PlanarState state = s.state;
    state.time = s.firmware_time;
    std::lock_guard lock(buffer_.mutex);
    buffer_.clock_rate = s.clock_rate;
    buffer_.clock_offset = s.clock_offset;
    if (s.odometry_ok) buffer_.interpolator.Add(state);
    buffer_.raw_log += RawLine(s, buffer_.unix_offset);
  });
  driver_->Start();
  if (!driver_->WaitForData(options_.base_connect_timeout_s)) {
    driver_->Stop();
    throw Error("record: no data from the base at " + base_options_.device + " within " +
                FormatDouble(options_.base_connect_timeout_s) + " s (is it switched on? run 'org devices')");
  }
  {
    // Let the clock model see a second of packets before the first image.
    const double warm_end = MonotonicSeconds() + options_.clock_warmup_s;
    while (MonotonicSeconds() < warm_end && !stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  writer_ = std::make_unique<FrameWriter>(paths_, options_.writer);
  fs::create_directories(BaseLogPath(paths_).parent_path());
  base_log_fd_ = ::open(BaseLogPath(paths_).c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (base_log_fd_ < 0) throw Error("cannot create " + BaseLogPath(paths_).string() + ": " + std::strerror(errno));
  if (::write(base_log_fd_, kBaseLogHeader, std::strlen(kBaseLogHeader)) < 0) {
    Log().warn("record: cannot write {}", BaseLogPath(paths_).string());
  }
  start_ = fps_time_ = MonotonicSeconds();
  WriteManifest(false, "");
  camera_->Start();

  std::string reason;
  double next_status = start_, next_manifest = start_ + options_.manifest_interval_s, last_sync = start_;
  while (reason.empty()) {
    const double now = MonotonicSeconds();
    if (stop) reason = "signal";
    else if (options_.duration_s > 0 && now - start_ >= options_.duration_s) reason = "duration";
    else if (options_.max_frames > 0 && accepted_ >= static_cast<uint64_t>(options_.max_frames)) reason = "max-frames";
    else if (camera_->finished() && pending_.empty()) reason = "camera ended";
    if (!reason.empty()) break;
    CameraFrame f;
    if (camera_->Grab(&f, 0.05)) {
      ++captured_;
      if (last_sequence_ && f.sequence > *last_sequence_ + 1) camera_drops_ += f.sequence - *last_sequence_ - 1;
      last_sequence_ = f.sequence;
      pending_.push_back(std::move(f));
    }
    ProcessPending(false);
    FlushBaseLog();
    if (now - last_sync >= options_.writer.text_sync_interval_s) {
      ::fsync(base_log_fd_);
      last_sync = now;
    }
    if (now >= next_status) {
      if (on_status) on_status(Status());
      next_status = now + options_.status_interval_s;
    }
    if (now >= next_manifest) {
      WriteManifest(false, "");
      next_manifest = now + options_.manifest_interval_s;
    }
  }
  camera_->Stop();
  ProcessPending(true);
  writer_->Finish();
  driver_->Stop();
  FlushBaseLog();
  ::fsync(base_log_fd_);
  ::close(base_log_fd_);
  base_log_fd_ = -1;
  RecorderSummary summary;
  summary.id = id;
  summary.status = Status();
  summary.stop_reason = reason;
  summary.manifest_path = ManifestPath(paths_);
  summary.base_log_path = BaseLogPath(paths_);
  WriteManifest(true, reason);
  return summary;
}

}  // namespace

RecorderSummary SequenceRecorder::Run(const std::atomic<bool>& stop,
                                      const std::function<void(const RecorderStatus&)>& on_status) {
  Recording recording(options_, camera_, base_, devices_);
  return recording.Run(stop, on_status);
}

}  // namespace org
