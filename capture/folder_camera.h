#pragma once

// Images of a folder (.png/.jpg, in name order) played as a camera at a
// fixed rate, stamped when each was due; e.g. frames rendered by `org sim`.
// Ends after the last image (or loops).

#include <filesystem>
#include <vector>

#include "capture/camera_source.h"

namespace org {

struct FolderCameraOptions {
  std::filesystem::path folder;
  double fps = 10.0;
  bool loop = false;  // start again after the last image
  bool Check(std::string* why) const;
};

class FolderCamera : public CameraSource {
 public:
  // Throws org::Error if the folder holds no image.
  explicit FolderCamera(FolderCameraOptions options);
  void Start() override;
  bool Grab(CameraFrame* frame, double timeout_s) override;
  bool finished() const override;
  CameraInfo info() const override;

 private:
  FolderCameraOptions options_;
  std::vector<std::filesystem::path> files_;
  cv::Size size_;
  double start_ = 0.0;
  uint64_t next_ = 0;
};

}  // namespace org
