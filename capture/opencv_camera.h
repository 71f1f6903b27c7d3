#pragma once

// Any source OpenCV's VideoCapture opens (a camera index, a video file, a
// network stream), as a fallback where V4L2 is not available. VideoCapture
// hides the driver's time stamps and sequence numbers, so frames are stamped
// on arrival (host monotonic) and numbered as they come: drops inside the
// driver cannot be counted. Prefer V4l2Camera for recording.

#include <opencv2/videoio.hpp>

#include "capture/camera_source.h"

namespace org {

class OpenCvCamera : public CameraSource {
 public:
  // `source`: an integer index ("0") or a path / URL. Throws if it cannot open.
  OpenCvCamera(const std::string& source, const CameraOptions& options);
  void Start() override {}
  bool Grab(CameraFrame* frame, double timeout_s) override;
  bool finished() const override { return finished_; }
  CameraInfo info() const override { return info_; }

 private:
  cv::VideoCapture capture_;
  CameraInfo info_;
  uint64_t next_ = 0;
  bool finished_ = false;
};

}  // namespace org
