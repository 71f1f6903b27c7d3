#include "capture/frame_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include <algorithm>

#include "capture/dataset/wheel_angles.h"
#include "capture/kobuki_simulator.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/yaml_fields.h"

namespace org {
namespace {

int OpenAppend(const std::filesystem::path& path, const std::string& header) {
  std::filesystem::create_directories(path.parent_path());
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw Error("cannot open " + path.string() + " for appending: " + std::strerror(errno));
  if (::lseek(fd, 0, SEEK_END) == 0) {
    const std::string h = header + "\n";
    if (::write(fd, h.data(), h.size()) != static_cast<ssize_t>(h.size())) {
      ::close(fd);
      throw Error("cannot write " + path.string() + ": " + std::strerror(errno));
    }
  }
  return fd;
}

// Writes a whole file; returns its descriptor, still open, when `keep_open`
// (its write-back started, for a later fdatasync), else closes it and returns -1.
int WriteWhole(const std::filesystem::path& path, const std::vector<uint8_t>& data, bool keep_open) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error("cannot create " + path.string() + ": " + std::strerror(errno));
  size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      throw Error("cannot write " + path.string() + ": " + std::strerror(err));
    }
    done += static_cast<size_t>(n);
  }
  if (!keep_open) {
    ::close(fd);
    return -1;
  }
  ::sync_file_range(fd, 0, 0, SYNC_FILE_RANGE_WRITE);  // start write-back now; the commit waits for it
  return fd;
}

}  // namespace

bool FrameWriterOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (threads < 0 || threads > 64) return fail("writer threads must be 0..64 (0: one per core)");
  if (queue_capacity < 1) return fail("writer queue_capacity must be >= 1");
  std::string png_why;
  if (!png.Check(&png_why)) {
    if (why) *why = png_why;
    return false;
  }
  if (!(text_sync_interval_s >= 0)) return fail("text_sync_interval_s must be >= 0");
  return true;
}

OdometryRecord PlanarOdometryRecord(const std::string& frame_name, double time, const PlanarState& pose) {
  OdometryRecord r;
  r.frame_name = frame_name;
  r.time = time;
  r.odom_from_base = PlanarPose(pose.x, pose.y, pose.yaw);
  r.linear_velocity = Eigen::Vector3d(pose.v, 0, 0);
  r.angular_velocity = Eigen::Vector3d(0, 0, pose.w);
  return r;
}

FrameWriter::FrameWriter(const SequencePaths& paths, FrameWriterOptions options)
    : paths_(paths), options_(options) {
  std::string why;
  if (!options_.Check(&why)) throw UsageError("writer: " + why);
  std::filesystem::create_directories(paths_.ImageDir());
  pending_dir_ = paths_.root / "capture" / paths_.id.split / paths_.id.scene / ("." + paths_.id.seq + ".pending");
  std::filesystem::create_directories(pending_dir_);
  odometry_fd_ = OpenAppend(paths_.OdometryPath(), "# name t x y z qx qy qz qw vx vy vz wx wy wz");
  timestamp_fd_ = OpenAppend(paths_.TimestampPath(), "# name image_time odometry_time");
  if (options_.write_wheel_angles) wheels_fd_ = OpenAppend(WheelAnglesPath(paths_), kWheelAnglesHeader);
  counters_.queue_capacity = options_.queue_capacity;
  last_sync_ = MonotonicSeconds();
  const int threads = options_.threads > 0 ? options_.threads
                                           : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  for (int i = 0; i < threads; ++i) workers_.emplace_back([this] { Worker(); });
  committer_ = std::thread([this] { Committer(); });
}

FrameWriter::~FrameWriter() {
  try {
    Finish();
  } catch (const std::exception& e) {
    Log().error("writer: {}", e.what());
  }
}

bool FrameWriter::TryPush(FrameJob job) {
  std::lock_guard lock(queue_mutex_);
  ORG_CHECK(!stopping_) << "TryPush after Finish";
  if (static_cast<int>(queue_.size()) >= options_.queue_capacity) {
    std::lock_guard c(commit_mutex_);
    ++counters_.dropped_queue_full;
    return false;
  }
  queue_.emplace_back(next_id_++, std::move(job));
  {
    std::lock_guard c(commit_mutex_);
    ++counters_.pushed;
  }
  queue_cv_.notify_one();
  return true;
}

void FrameWriter::Worker() {
  for (;;) {
    std::pair<uint64_t, FrameJob> item;
    {
      std::unique_lock lock(queue_mutex_);
      queue_cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;
      item = std::move(queue_.front());
      queue_.pop_front();
    }
    Done done;
    std::string error;
    try {
      const std::vector<uint8_t> png = EncodePng(item.second.bgr, options_.png);
      done.pending = pending_dir_ / ("frame_" + std::to_string(item.first) + ".png");
      done.fd = WriteWhole(done.pending, png, options_.fsync_images);
      std::lock_guard c(commit_mutex_);
      counters_.bytes += png.size();
    } catch (const std::exception& e) {
      done.pending.clear();
      error = e.what();
    }
    item.second.bgr.release();
    done.meta = std::move(item.second);
    std::lock_guard c(commit_mutex_);
    if (!error.empty()) {
      counters_.last_error = error;
      Log().error("writer: {}", error);
    }
    done_.emplace(item.first, std::move(done));
    commit_cv_.notify_one();
  }
}

void FrameWriter::Committer() {
  std::unique_lock lock(commit_mutex_);
  for (;;) {
    commit_cv_.wait(lock, [&] { return encoders_done_ || done_.count(next_commit_) > 0; });
    auto it = done_.find(next_commit_);
    if (it == done_.end()) {
      if (encoders_done_) break;  // everything encoded is committed
      continue;
    }
    Done d = std::move(it->second);
    done_.erase(it);
    ++next_commit_;
    lock.unlock();
    Commit(&d);  // the disk wait happens here, with no lock held
    lock.lock();
  }
}

void FrameWriter::Commit(Done* d) {
  std::string error;
  bool ok = false;
  int number = 0;
  try {
    if (d->pending.empty()) throw Error("");  // encoding failed (counted and logged already)
    if (d->fd >= 0) {
      const int rc = ::fdatasync(d->fd);
      const int err = errno;
      ::close(d->fd);
      d->fd = -1;
      if (rc != 0) throw Error("cannot sync " + d->pending.string() + ": " + std::strerror(err));
    }
    {
      std::lock_guard c(commit_mutex_);
      number = next_frame_number_;
    }
    const std::filesystem::path image = paths_.ImagePath(number);
    std::filesystem::rename(d->pending, image);
    const std::string name = FrameName(paths_.id.scene, paths_.id.seq, number);
    const OdometryRecord r = PlanarOdometryRecord(name, d->meta.image_time, d->meta.pose);
    const Eigen::Quaterniond& q = r.odom_from_base.rotation;
    const Eigen::Vector3d& p = r.odom_from_base.translation;
    std::string line = name;
    for (double v : {r.time, p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w(), r.linear_velocity.x(),
                     r.linear_velocity.y(), r.linear_velocity.z(), r.angular_velocity.x(), r.angular_velocity.y(),
                     r.angular_velocity.z()}) {
      line += ' ' + FormatDouble(v);
    }
    AppendLine(odometry_fd_, line);
    AppendLine(timestamp_fd_, name + ' ' + FormatDouble(d->meta.image_time) + ' ' + FormatDouble(d->meta.odometry_time));
    if (wheels_fd_ >= 0) {
      AppendLine(wheels_fd_, WheelAnglesLine({name, d->meta.image_time, d->meta.pose.wheel_left_rad,
                                              d->meta.pose.wheel_right_rad}));
    }
    ok = true;
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (d->fd >= 0) ::close(d->fd);
  {
    std::lock_guard c(commit_mutex_);
    if (ok) {
      ++next_frame_number_;
      ++counters_.written;
    } else {
      ++counters_.failed;
      if (!error.empty()) {
        counters_.last_error = error;
        Log().error("writer: {}", error);
      }
    }
  }
  SyncText(false);  // only this thread syncs while recording: no lock needed
}

void FrameWriter::AppendLine(int fd, const std::string& line) {
  const std::string text = line + "\n";
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw Error(std::string("cannot append to the odometry/timestamp files: ") + std::strerror(errno));
    done += static_cast<size_t>(n);
  }
}

void FrameWriter::SyncText(bool force) {
  const double now = MonotonicSeconds();
  if (!force && now - last_sync_ < options_.text_sync_interval_s) return;
  last_sync_ = now;
  if (odometry_fd_ >= 0) ::fsync(odometry_fd_);
  if (timestamp_fd_ >= 0) ::fsync(timestamp_fd_);
  if (wheels_fd_ >= 0) ::fsync(wheels_fd_);
}

void FrameWriter::Finish() {
  {
    std::lock_guard lock(queue_mutex_);
    if (finished_) return;
    finished_ = true;
    stopping_ = true;
  }
  queue_cv_.notify_all();
  for (auto& t : workers_) t.join();
  {
    std::lock_guard c(commit_mutex_);
    encoders_done_ = true;
  }
  commit_cv_.notify_all();
  if (committer_.joinable()) committer_.join();
  std::lock_guard c(commit_mutex_);
  SyncText(true);
  if (odometry_fd_ >= 0) ::close(odometry_fd_);
  if (timestamp_fd_ >= 0) ::close(timestamp_fd_);
  if (wheels_fd_ >= 0) ::close(wheels_fd_);
  odometry_fd_ = timestamp_fd_ = wheels_fd_ = -1;
  std::error_code ec;
  std::filesystem::remove(pending_dir_, ec);  // only if empty
}

FrameWriterCounters FrameWriter::counters() const {
  FrameWriterCounters c;
  {
    std::lock_guard lock(commit_mutex_);
    c = counters_;
  }
  std::lock_guard lock(queue_mutex_);
  c.queue_depth = static_cast<int>(queue_.size());
  return c;
}

}  // namespace org
