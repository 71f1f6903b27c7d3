#include "capture/v4l2_camera.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/logging.h"

namespace org {
namespace {

int Xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do {
    r = ::ioctl(fd, request, arg);
  } while (r == -1 && errno == EINTR);
  return r;
}

std::string FourCc(uint32_t f) {
  return std::string{static_cast<char>(f & 0xFF), static_cast<char>((f >> 8) & 0xFF),
                     static_cast<char>((f >> 16) & 0xFF), static_cast<char>((f >> 24) & 0xFF)};
}

}  // namespace

V4l2Camera::V4l2Camera(const std::string& device, const CameraOptions& options) : device_(device), options_(options) {
  std::string why;
  if (!options_.Check(&why)) throw UsageError("camera: " + why);
  fd_ = ::open(device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw Error("camera: cannot open " + device + ": " + std::strerror(errno));
  try {
    Configure();
    LockExposure();
    MapBuffers();
  } catch (...) {
    Stop();
    for (auto& b : buffers_) ::munmap(b.start, b.length);
    ::close(fd_);
    fd_ = -1;
    throw;
  }
}

V4l2Camera::~V4l2Camera() {
  Stop();
  for (auto& b : buffers_) ::munmap(b.start, b.length);
  if (fd_ >= 0) ::close(fd_);
}

void V4l2Camera::Configure() {
  v4l2_capability cap{};
  if (Xioctl(fd_, VIDIOC_QUERYCAP, &cap) < 0) throw Error("camera: " + device_ + " is not a V4L2 device (VIDIOC_QUERYCAP)");
  const uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE)) throw Error("camera: " + device_ + " cannot capture video");
  if (!(caps & V4L2_CAP_STREAMING)) throw Error("camera: " + device_ + " does not support streaming I/O");
  info_.kind = "v4l2";
  info_.device = device_;
  info_.name = reinterpret_cast<const char*>(cap.card);
  info_.bus = reinterpret_cast<const char*>(cap.bus_info);
  info_.controls["driver"] = reinterpret_cast<const char*>(cap.driver);

  // YUYV keeps every pixel; MJPEG is what USB 2 cameras need for 1080p at speed.
  std::vector<V4l2FormatOffer> offers;
  for (uint32_t format : {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG}) {
    v4l2_format fmt{};
    fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    fmt.fmt.pix.width = static_cast<uint32_t>(options_.width);
    fmt.fmt.pix.height = static_cast<uint32_t>(options_.height);
    fmt.fmt.pix.pixelformat = format;
    fmt.fmt.pix.field = V4L2_FIELD_NONE;
    V4l2FormatOffer offer;
    offer.requested_format = format;
    // TRY_FMT asks without changing the device; a driver without it is asked with S_FMT.
    if (Xioctl(fd_, VIDIOC_TRY_FMT, &fmt) == 0 || (errno == ENOTTY && Xioctl(fd_, VIDIOC_S_FMT, &fmt) == 0)) {
      offer.pixel_format = fmt.fmt.pix.pixelformat;
      offer.width = static_cast<int>(fmt.fmt.pix.width);
      offer.height = static_cast<int>(fmt.fmt.pix.height);
    }
    offers.push_back(offer);
  }
  const int pick = PickV4l2Format(offers, options_.width, options_.height);
  if (pick >= 0) {
    v4l2_format fmt{};
    fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    fmt.fmt.pix.width = static_cast<uint32_t>(offers[pick].width);
    fmt.fmt.pix.height = static_cast<uint32_t>(offers[pick].height);
    fmt.fmt.pix.pixelformat = offers[pick].pixel_format;
    fmt.fmt.pix.field = V4L2_FIELD_NONE;
    if (Xioctl(fd_, VIDIOC_S_FMT, &fmt) < 0 || fmt.fmt.pix.pixelformat != offers[pick].pixel_format)
      throw Error("camera: " + device_ + ": VIDIOC_S_FMT refused " + FourCc(offers[pick].pixel_format));
    pixel_format_ = fmt.fmt.pix.pixelformat;
    info_.width = static_cast<int>(fmt.fmt.pix.width);
    info_.height = static_cast<int>(fmt.fmt.pix.height);
  }
  if (pixel_format_ == 0) throw Error("camera: " + device_ + " offers neither YUYV nor MJPEG (VIDIOC_S_FMT)");
  if (info_.width != options_.width || info_.height != options_.height) {
    Log().warn("camera: {} gives {}x{} instead of {}x{}", device_, info_.width, info_.height, options_.width,
               options_.height);
  }
  info_.controls["pixel_format"] = FourCc(pixel_format_);

  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  parm.parm.capture.timeperframe.numerator = 1000;
  parm.parm.capture.timeperframe.denominator = static_cast<uint32_t>(options_.fps * 1000.0);
  if (Xioctl(fd_, VIDIOC_S_PARM, &parm) == 0) {
    info_.fps = FpsFromTimePerFrame(parm.parm.capture.timeperframe.numerator,
                                    parm.parm.capture.timeperframe.denominator, options_.fps);
  } else {
    info_.fps = options_.fps;
  }
}

void V4l2Camera::LockExposure() {
  auto set = [&](uint32_t id, int value, const char* name) {
    v4l2_control c{id, value};
    const bool ok = Xioctl(fd_, VIDIOC_S_CTRL, &c) == 0;
    if (!ok) Log().warn("camera: {}: cannot set {} ({})", device_, name, std::strerror(errno));
    return ok;
  };
  auto get = [&](uint32_t id, const char* name) {
    v4l2_control c{id, 0};
    if (Xioctl(fd_, VIDIOC_G_CTRL, &c) == 0) info_.controls[name] = c.value;
  };
  if (options_.lock_exposure) {
    set(V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL, "exposure_auto");
    if (options_.exposure >= 0) set(V4L2_CID_EXPOSURE_ABSOLUTE, options_.exposure, "exposure_absolute");
    set(V4L2_CID_AUTO_WHITE_BALANCE, 0, "white_balance_automatic");
  }
  get(V4L2_CID_EXPOSURE_AUTO, "exposure_auto");
  get(V4L2_CID_EXPOSURE_ABSOLUTE, "exposure_absolute");
  get(V4L2_CID_GAIN, "gain");
  get(V4L2_CID_AUTO_WHITE_BALANCE, "white_balance_automatic");
  get(V4L2_CID_WHITE_BALANCE_TEMPERATURE, "white_balance_temperature");
  get(V4L2_CID_BRIGHTNESS, "brightness");
  info_.controls["exposure_locked"] = options_.lock_exposure;
}

void V4l2Camera::MapBuffers() {
  v4l2_requestbuffers req{};
  req.count = 4;
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (Xioctl(fd_, VIDIOC_REQBUFS, &req) < 0 || req.count < 2)
    throw Error("camera: " + device_ + ": cannot get mmap buffers (VIDIOC_REQBUFS)");
  for (uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = i;
    if (Xioctl(fd_, VIDIOC_QUERYBUF, &buf) < 0) throw Error("camera: " + device_ + ": VIDIOC_QUERYBUF failed");
    void* p = ::mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buf.m.offset);
    if (p == MAP_FAILED) throw Error("camera: " + device_ + ": mmap failed: " + std::strerror(errno));
    buffers_.push_back({p, buf.length});
    monotonic_stamps_ = (buf.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
    V4l2FrameTime(1, 0, buf.flags, 0.0, &info_.time_source);
  }
}

void V4l2Camera::Start() {
  for (uint32_t i = 0; i < buffers_.size(); ++i) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = i;
    if (Xioctl(fd_, VIDIOC_QBUF, &buf) < 0) throw Error("camera: " + device_ + ": VIDIOC_QBUF failed");
  }
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (Xioctl(fd_, VIDIOC_STREAMON, &type) < 0) throw Error("camera: " + device_ + ": VIDIOC_STREAMON failed");
  streaming_ = true;
}

void V4l2Camera::Stop() {
  if (!streaming_) return;
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  Xioctl(fd_, VIDIOC_STREAMOFF, &type);
  streaming_ = false;
}

bool V4l2Camera::Grab(CameraFrame* frame, double timeout_s) {
  pollfd pfd{fd_, POLLIN, 0};
  const int r = ::poll(&pfd, 1, static_cast<int>(timeout_s * 1000));
  if (r <= 0) return false;
  v4l2_buffer buf{};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  if (Xioctl(fd_, VIDIOC_DQBUF, &buf) < 0) {
    if (errno == EAGAIN) return false;
    throw Error("camera: " + device_ + ": VIDIOC_DQBUF failed: " + std::strerror(errno));
  }
  timespec now{};
  ::clock_gettime(CLOCK_MONOTONIC, &now);
  frame->time = V4l2FrameTime(buf.timestamp.tv_sec, buf.timestamp.tv_usec, buf.flags, now.tv_sec + now.tv_nsec * 1e-9);
  frame->sequence = buf.sequence;
  const auto* data = static_cast<const uint8_t*>(buffers_[buf.index].start);
  if (pixel_format_ == V4L2_PIX_FMT_YUYV) {
    const cv::Mat yuyv(info_.height, info_.width, CV_8UC2, const_cast<uint8_t*>(data));
    cv::cvtColor(yuyv, frame->bgr, cv::COLOR_YUV2BGR_YUYV);
  } else {
    const cv::Mat jpeg(1, static_cast<int>(buf.bytesused), CV_8UC1, const_cast<uint8_t*>(data));
    frame->bgr = cv::imdecode(jpeg, cv::IMREAD_COLOR);
  }
  Xioctl(fd_, VIDIOC_QBUF, &buf);
  return !frame->bgr.empty();
}

int PickV4l2Format(const std::vector<V4l2FormatOffer>& offers, int width, int height) {
  int last_accepted = -1;
  for (size_t i = 0; i < offers.size(); ++i) {
    const V4l2FormatOffer& o = offers[i];
    if (o.pixel_format == 0 || o.pixel_format != o.requested_format) continue;  // refused or substituted
    if (o.width == width && o.height == height) return static_cast<int>(i);
    last_accepted = static_cast<int>(i);
  }
  return last_accepted;
}

double V4l2FrameTime(long stamp_sec, long stamp_usec, uint32_t flags, double arrival_s, std::string* time_source) {
  const bool monotonic = (flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
  const bool stamped = stamp_sec != 0 || stamp_usec != 0;
  const bool soe = (flags & V4L2_BUF_FLAG_TSTAMP_SRC_MASK) == V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
  if (time_source) {
    *time_source = !monotonic ? "arrival (driver stamps not monotonic)"
                   : !stamped ? "arrival (driver left the stamp empty)"
                   : soe      ? "driver monotonic, start of exposure"
                              : "driver monotonic, end of frame";
  }
  if (!monotonic || !stamped) return arrival_s;
  return static_cast<double>(stamp_sec) + static_cast<double>(stamp_usec) * 1e-6;
}

double FpsFromTimePerFrame(uint32_t numerator, uint32_t denominator, double fallback) {
  if (numerator == 0 || denominator == 0) return fallback;
  return static_cast<double>(denominator) / static_cast<double>(numerator);
}

std::vector<V4l2DeviceInfo> ListV4l2Devices() {
  std::vector<V4l2DeviceInfo> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("video", 0) != 0) continue;
    V4l2DeviceInfo d;
    d.path = e.path().string();
    const int fd = ::open(d.path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd >= 0) {
      v4l2_capability cap{};
      if (Xioctl(fd, VIDIOC_QUERYCAP, &cap) == 0) {
        d.card = reinterpret_cast<const char*>(cap.card);
        d.driver = reinterpret_cast<const char*>(cap.driver);
        d.bus_info = reinterpret_cast<const char*>(cap.bus_info);
        const uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
        d.capture = (caps & V4L2_CAP_VIDEO_CAPTURE) != 0;
      }
      ::close(fd);
    }
    out.push_back(d);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.path < b.path; });
  return out;
}

}  // namespace org
