#pragma once

// A source of time-stamped camera frames, one interface for every device:
// V4L2 (v4l2_camera.h: driver time stamps and sequence numbers), OpenCV's
// VideoCapture (opencv_camera.h: any other source, stamped on arrival), a
// folder of images (folder_camera.h) and a synthetic camera (sim_camera.h).
//
// Times are host monotonic seconds (steady_clock, CLOCK_MONOTONIC), the clock
// the base's odometry is mapped to. `sequence` counts frames as the device
// numbered them: a gap in it is a frame the device dropped.

#include <memory>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

namespace org {

struct CameraFrame {
  cv::Mat bgr;            // 8-bit, 3 channels
  double time = 0.0;      // capture time, host monotonic s
  uint64_t sequence = 0;  // device frame counter
};

struct CameraInfo {
  std::string kind;    // "v4l2", "opencv", "folder", "sim"
  std::string device;  // path or spec
  std::string name;    // card / driver name
  std::string bus;     // bus info or serial, when known
  int width = 0, height = 0;
  double fps = 0.0;
  // Controls as set and read back (exposure, gain, white balance...).
  nlohmann::json controls = nlohmann::json::object();
  // How times were obtained ("driver monotonic", "arrival", "scheduled").
  std::string time_source;
};

struct CameraOptions {
  int width = 1920;          // requested size (the device may refuse)
  int height = 1080;
  double fps = 10.0;         // requested frame rate
  bool lock_exposure = true; // manual exposure at the value found at start
  int exposure = -1;         // manual exposure (device units); -1: keep the current one
  bool Check(std::string* why) const;
};

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  virtual void Start() = 0;
  virtual void Stop() {}
  // Waits up to timeout_s for the next frame; false on timeout or when the
  // source has ended (see finished()).
  virtual bool Grab(CameraFrame* frame, double timeout_s) = 0;
  virtual bool finished() const { return false; }
  virtual CameraInfo info() const = 0;
};

// Opens a camera by spec:
//   /dev/videoN                     V4L2
//   opencv:<index or url or file>   OpenCV VideoCapture
//   folder:<dir>                    images of a folder, in name order, at options.fps
//   sim[:WxH][@FPS]                 synthetic frames (e.g. sim:1920x1080@10)
// Throws UsageError for an unknown spec, Error when the device cannot open.
std::unique_ptr<CameraSource> OpenCamera(const std::string& spec, const CameraOptions& options);

}  // namespace org
