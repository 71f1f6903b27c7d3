#include "capture/opencv_camera.h"

#include <cctype>

#include "capture/kobuki_simulator.h"
#include "core/error.h"

namespace org {

OpenCvCamera::OpenCvCamera(const std::string& source, const CameraOptions& options) {
  const bool index = !source.empty() && std::all_of(source.begin(), source.end(), ::isdigit);
  const bool ok = index ? capture_.open(std::stoi(source)) : capture_.open(source);
  if (!ok || !capture_.isOpened()) throw Error("camera: OpenCV cannot open '" + source + "'");
  capture_.set(cv::CAP_PROP_FRAME_WIDTH, options.width);
  capture_.set(cv::CAP_PROP_FRAME_HEIGHT, options.height);
  capture_.set(cv::CAP_PROP_FPS, options.fps);
  if (options.lock_exposure) {
    capture_.set(cv::CAP_PROP_AUTO_EXPOSURE, 1);  // V4L2 backend: 1 = manual
    if (options.exposure >= 0) capture_.set(cv::CAP_PROP_EXPOSURE, options.exposure);
  }
  info_.kind = "opencv";
  info_.device = source;
  info_.name = capture_.getBackendName();
  info_.width = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_WIDTH));
  info_.height = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_HEIGHT));
  info_.fps = capture_.get(cv::CAP_PROP_FPS);
  info_.controls = {{"exposure", capture_.get(cv::CAP_PROP_EXPOSURE)},
                    {"auto_exposure", capture_.get(cv::CAP_PROP_AUTO_EXPOSURE)},
                    {"gain", capture_.get(cv::CAP_PROP_GAIN)}};
  info_.time_source = "arrival (host monotonic; VideoCapture hides driver stamps)";
}

bool OpenCvCamera::Grab(CameraFrame* frame, double /*timeout_s*/) {
  if (finished_) return false;
  if (!capture_.read(frame->bgr) || frame->bgr.empty()) {
    finished_ = true;
    return false;
  }
  frame->time = MonotonicSeconds();
  frame->sequence = next_++;
  return true;
}

}  // namespace org
