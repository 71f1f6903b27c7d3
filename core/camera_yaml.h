#pragma once

// The `camera:` section of the calibration bundle (formats.md s.3) on its
// own: what CalibrationBundle reads and writes, and what tools that write a
// bundle with only a camera so far (`org calib intrinsics` on a new rig) use.

#include <yaml-cpp/yaml.h>

#include "core/camera_model.h"
#include "core/yaml_fields.h"

namespace org {

// Reads the camera.* keys of `fields`; FormatError names the file, line and
// key (camera.model, camera.fx, camera.distortion, ...) of what is wrong.
CameraModel CameraFromYaml(const YamlFields& fields);

// The section's map: model, width, height, fx, fy, cx, cy, distortion
// (zeros of the model's length when the camera has none).
YAML::Node CameraToYaml(const CameraModel& camera);

}  // namespace org
