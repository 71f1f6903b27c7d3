#pragma once

// The calibration bundle (`calibration.yaml`, formats.md s.3): everything the
// detector needs to know about one robot rig, written by `org calib ...` and
// `org sim ...`, read by `org detect`, `org eval` and `org train`.
//
//   format: org-calibration/1
//   camera: {model, width, height, fx, fy, cx, cy, distortion}
//   T_base_camera: {rotation: [9, row-major], translation: [3]}   (base_from_camera)
//   ground: {normal: [3], distance}     n . X + d = 0 in the camera frame
//   odometry: {wheel_radius_left, wheel_radius_right, wheel_base}  (optional)
//   provenance: free-form
//
// Unknown keys are kept: Read() remembers the whole document and Write()
// updates only the sections it knows, so a bundle edited by hand or by a
// newer tool survives a rewrite by an older one.

#include <filesystem>
#include <optional>
#include <string>

#include <yaml-cpp/yaml.h>

#include "core/camera_model.h"
#include "core/ground_plane.h"
#include "core/rigid3.h"

namespace org {

inline constexpr const char* kCalibrationFormat = "org-calibration/1";

struct WheelOdometryParams {
  double wheel_radius_left = 0.0352;
  double wheel_radius_right = 0.0352;
  double wheel_base = 0.230;
};

struct CalibrationBundle {
  CameraModel camera;
  Rigid3 base_from_camera;  // T_base_camera
  GroundPlane ground;       // in the camera frame
  std::optional<WheelOdometryParams> odometry;
  // The document as read (unknown keys, provenance); Write() merges into it.
  YAML::Node document;

  // Reads and validates; throws FormatError naming the file, line and key.
  static CalibrationBundle Read(const std::filesystem::path& path);
  static CalibrationBundle Parse(const std::string& text, const std::string& name);
  // A camera-only bundle (format, camera, provenance: what `org calib
  // intrinsics` writes before the rig is calibrated) or a full one. The
  // camera is required and checked as by Read(); T_base_camera and ground
  // are read when either is present (then both are required), odometry when
  // present. `has_rig` (optional) tells whether they were.
  static CalibrationBundle ReadCameraOnly(const std::filesystem::path& path, bool* has_rig = nullptr);
  static CalibrationBundle ParseCameraOnly(const std::string& text, const std::string& name, bool* has_rig = nullptr);
  // Writes atomically (the old file is intact if anything fails).
  void Write(const std::filesystem::path& path) const;
  std::string ToYaml() const;

  // Adds an entry under provenance.<section> (tool, date, and the given map).
  void AddProvenance(const std::string& section, const YAML::Node& entry);

  // Throws org::Error if the values are inconsistent (used before writing).
  void Validate(const std::string& context) const;
};

// Current UTC time as ISO 8601 ("2026-12-13T15:40:00Z"), for provenance.
std::string IsoTimestampUtc();

}  // namespace org
