#pragma once

// A synthetic camera: frames of a fixed size at a fixed rate, stamped with
// the instant they were due (start + n / fps on the host monotonic clock),
// each showing its number (a moving bar and digits) so that tests can tell
// frames apart. It can drop every n-th frame (a gap in sequence numbers, as
// a real driver reports) to exercise drop counting.

#include <vector>

#include "capture/camera_source.h"

namespace org {

struct SimCameraOptions {
  int width = 1920;
  int height = 1080;
  double fps = 10.0;
  // Skip every n-th frame number (0: never).
  int drop_every = 0;
  // Stop after this many frames (0: never).
  int max_frames = 0;
  bool Check(std::string* why) const;
};

class SimCamera : public CameraSource {
 public:
  explicit SimCamera(SimCameraOptions options);
  void Start() override;
  bool Grab(CameraFrame* frame, double timeout_s) override;
  bool finished() const override;
  CameraInfo info() const override;

 private:
  SimCameraOptions options_;
  cv::Mat background_;
  double start_ = 0.0;
  uint64_t next_ = 0;
};

}  // namespace org
