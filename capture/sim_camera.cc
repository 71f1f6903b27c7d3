#include "capture/sim_camera.h"

#include <chrono>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "capture/kobuki_simulator.h"
#include "core/error.h"

namespace org {

bool SimCameraOptions::Check(std::string* why) const {
  if (width < 16 || height < 16 || width > 8192 || height > 8192) {
    if (why) *why = "sim camera size must be 16..8192 pixels";
    return false;
  }
  if (!(fps > 0 && fps <= 1000)) {
    if (why) *why = "sim camera fps must be in (0, 1000]";
    return false;
  }
  if (drop_every < 0 || max_frames < 0) {
    if (why) *why = "drop_every and max_frames must be >= 0";
    return false;
  }
  return true;
}

SimCamera::SimCamera(SimCameraOptions options) : options_(options) {
  std::string why;
  if (!options_.Check(&why)) throw UsageError("camera: " + why);
  // A textured background with mild sensor noise, so PNG costs about what a
  // camera image costs (a flat image would compress for free).
  background_.create(options_.height, options_.width, CV_8UC3);
  cv::RNG rng(7);
  cv::Mat small(options_.height / 32 + 1, options_.width / 32 + 1, CV_8UC3);
  rng.fill(small, cv::RNG::UNIFORM, 0, 255);
  cv::resize(small, background_, background_.size(), 0, 0, cv::INTER_CUBIC);
  cv::Mat noisy, noise(background_.size(), CV_16SC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 2);
  background_.convertTo(noisy, CV_16SC3);
  noisy += noise;
  noisy.convertTo(background_, CV_8UC3);  // saturates at 0 and 255
}

void SimCamera::Start() {
  start_ = MonotonicSeconds();
  next_ = 0;
}

bool SimCamera::finished() const { return options_.max_frames > 0 && next_ >= static_cast<uint64_t>(options_.max_frames); }

bool SimCamera::Grab(CameraFrame* frame, double timeout_s) {
  for (;;) {
    if (finished()) return false;
    if (options_.drop_every > 0 && (next_ + 1) % static_cast<uint64_t>(options_.drop_every) == 0) {
      ++next_;  // the "device" lost this one
      continue;
    }
    break;
  }
  const double due = start_ + static_cast<double>(next_) / options_.fps;
  const double wait = due - MonotonicSeconds();
  if (wait > timeout_s) {
    std::this_thread::sleep_for(std::chrono::duration<double>(timeout_s));
    return false;
  }
  if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
  frame->bgr = background_.clone();
  const int x = static_cast<int>((next_ * 37) % static_cast<uint64_t>(options_.width));
  cv::rectangle(frame->bgr, cv::Rect(x, 0, std::max(4, options_.width / 64), options_.height), cv::Scalar(255, 255, 255),
                cv::FILLED);
  cv::putText(frame->bgr, std::to_string(next_), cv::Point(20, std::max(20, options_.height / 8)),
              cv::FONT_HERSHEY_SIMPLEX, std::max(0.5, options_.height / 360.0), cv::Scalar(0, 0, 255), 2);
  frame->time = due;
  frame->sequence = next_;
  ++next_;
  return true;
}

CameraInfo SimCamera::info() const {
  CameraInfo i;
  i.kind = "sim";
  i.device = "sim:" + std::to_string(options_.width) + "x" + std::to_string(options_.height);
  i.name = "synthetic camera";
  i.width = options_.width;
  i.height = options_.height;
  i.fps = options_.fps;
  i.time_source = "scheduled (start + n / fps, host monotonic)";
  i.controls = {{"drop_every", options_.drop_every}};
  return i;
}

}  // namespace org
