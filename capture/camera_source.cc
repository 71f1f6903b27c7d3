#include "capture/camera_source.h"

#include <regex>

#include "capture/folder_camera.h"
#include "capture/opencv_camera.h"
#include "capture/sim_camera.h"
#include "capture/v4l2_camera.h"
#include "core/error.h"

namespace org {

bool CameraOptions::Check(std::string* why) const {
  if (width < 1 || height < 1 || !(fps > 0)) {
    if (why) *why = "camera width, height and fps must be > 0";
    return false;
  }
  return true;
}

std::unique_ptr<CameraSource> OpenCamera(const std::string& spec, const CameraOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("camera: " + why);
  if (spec.rfind("sim", 0) == 0) {
    // sim[:WxH][@FPS]
    static const std::regex re(R"(sim(?::(\d+)x(\d+))?(?:@([0-9.]+))?)");
    std::smatch m;
    if (!std::regex_match(spec, m, re)) throw UsageError("camera: expected sim[:WxH][@FPS], got '" + spec + "'");
    SimCameraOptions o;
    o.width = m[1].matched ? std::stoi(m[1]) : options.width;
    o.height = m[2].matched ? std::stoi(m[2]) : options.height;
    o.fps = m[3].matched ? std::stod(m[3]) : options.fps;
    return std::make_unique<SimCamera>(o);
  }
  if (spec.rfind("folder:", 0) == 0) {
    FolderCameraOptions o;
    o.folder = spec.substr(7);
    o.fps = options.fps;
    return std::make_unique<FolderCamera>(o);
  }
  if (spec.rfind("opencv:", 0) == 0) return std::make_unique<OpenCvCamera>(spec.substr(7), options);
  if (spec.rfind("/dev/", 0) == 0) return std::make_unique<V4l2Camera>(spec, options);
  throw UsageError("camera: unknown source '" + spec +
                   "' (expected /dev/videoN, opencv:<source>, folder:<dir> or sim[:WxH][@FPS])");
}

}  // namespace org
