#include "capture/folder_camera.h"

#include <algorithm>
#include <chrono>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/kobuki_simulator.h"
#include "core/error.h"

namespace org {

bool FolderCameraOptions::Check(std::string* why) const {
  if (folder.empty() || !(fps > 0 && fps <= 1000)) {
    if (why) *why = "folder camera needs a folder and fps in (0, 1000]";
    return false;
  }
  return true;
}

FolderCamera::FolderCamera(FolderCameraOptions options) : options_(std::move(options)) {
  std::string why;
  if (!options_.Check(&why)) throw UsageError("camera: " + why);
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(options_.folder, ec)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (e.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg")) files_.push_back(e.path());
  }
  if (ec) throw Error("camera: cannot list " + options_.folder.string() + ": " + ec.message());
  std::sort(files_.begin(), files_.end());
  if (files_.empty()) throw Error("camera: no .png or .jpg image in " + options_.folder.string());
  const cv::Mat first = cv::imread(files_.front().string(), cv::IMREAD_COLOR);
  if (first.empty()) throw Error("camera: cannot read " + files_.front().string());
  size_ = first.size();
}

void FolderCamera::Start() {
  start_ = MonotonicSeconds();
  next_ = 0;
}

bool FolderCamera::finished() const { return !options_.loop && next_ >= files_.size(); }

bool FolderCamera::Grab(CameraFrame* frame, double timeout_s) {
  if (finished()) return false;
  const double due = start_ + static_cast<double>(next_) / options_.fps;
  const double wait = due - MonotonicSeconds();
  if (wait > timeout_s) {
    std::this_thread::sleep_for(std::chrono::duration<double>(timeout_s));
    return false;
  }
  if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
  const auto& path = files_[next_ % files_.size()];
  cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (image.empty()) throw Error("camera: cannot read " + path.string());
  if (image.size() != size_) throw Error("camera: " + path.string() + " differs in size from the first image");
  frame->bgr = image;
  frame->time = due;
  frame->sequence = next_++;
  return true;
}

CameraInfo FolderCamera::info() const {
  CameraInfo i;
  i.kind = "folder";
  i.device = options_.folder.string();
  i.name = std::to_string(files_.size()) + " images";
  i.width = size_.width;
  i.height = size_.height;
  i.fps = options_.fps;
  i.time_source = "scheduled (start + n / fps, host monotonic)";
  return i;
}

}  // namespace org
