#pragma once

// Writing a calibrated camera: into the calibration bundle and to other tools.
//
// calibration.yaml (formats.md s.3): the `camera:` section is created or
// replaced and a provenance entry added; every other section is kept as it
// was. A file holding a full bundle (T_base_camera and ground) is read and
// validated with core's CalibrationBundle; a new file, or one without the
// extrinsics yet (the rig calibration comes later), is a camera-only
// bundle: format + camera + provenance, which `org calib odom-camera` and
// `org calib ground` complete. CalibrationBundle::Read needs the extrinsics;
// ReadCameraSection() below reads either kind with core's
// CalibrationBundle::ReadCameraOnly.
//
// ROS camera_info YAML (camera_calibration_parsers' keys): image_width,
// image_height, camera_name, camera_matrix, distortion_model ("plumb_bob"
// for radtan, "equidistant" for equidistant), distortion_coefficients,
// rectification_matrix (identity), projection_matrix ([K | 0]); matrices as
// {rows, cols, data}.
//
// Kalibr camchain YAML: cam0: {camera_model: pinhole, intrinsics: [fu fv pu
// pv], distortion_model: radtan | equidistant, distortion_coeffs, resolution:
// [w, h]}. Kalibr's radtan has 4 coefficients: a fitted k3 is left out (with
// a warning returned to the caller when it is not zero).

#include <filesystem>
#include <string>

#include <yaml-cpp/yaml.h>

#include "core/camera_model.h"

namespace org::calib {

// Creates or updates `path` (atomically). `provenance` goes under
// provenance.intrinsics. Throws org::Error (file not written) when the
// existing file is not a valid bundle or the camera is invalid.
void WriteCameraToBundle(const std::filesystem::path& path, const CameraModel& camera, const YAML::Node& provenance);

// The camera section of a bundle, full or camera-only (FormatError naming the key).
CameraModel ReadCameraSection(const std::filesystem::path& path);

std::string RosCameraInfoYaml(const CameraModel& camera, const std::string& camera_name);
// `warning` (optional) receives a note when the export loses information.
std::string KalibrCamchainYaml(const CameraModel& camera, const std::string& topic, std::string* warning = nullptr);

}  // namespace org::calib
