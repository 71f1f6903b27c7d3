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
// Only format and camera are required (formats.md s.3): a new rig's bundle
// grows one section per calibration step, in either order. ReadPartial()
// reads whatever sections are there (each one validated) and says which;
// Read() is for the tools that need the whole rig (detect, eval, train) and
// names the missing section and the command that writes it.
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

// The optional sections of a bundle, for messages that name them.
enum class BundleSection { kExtrinsics, kGround, kOdometry };
// "T_base_camera", "ground", "odometry".
std::string BundleSectionKey(BundleSection section);
// What the section is and which command writes it, for error messages:
// "T_base_camera (the camera's pose on the robot; `org calib odom-camera` writes it)".
std::string BundleSectionHelp(BundleSection section);

struct CalibrationBundle {
  CameraModel camera;
  Rigid3 base_from_camera;  // T_base_camera (meaningful when has_extrinsics)
  GroundPlane ground;       // in the camera frame (meaningful when has_ground)
  std::optional<WheelOdometryParams> odometry;
  // Which optional sections the bundle holds. A bundle made in code holds
  // both; ReadPartial() sets them from the file; Write() writes only those
  // held (a section the file had is then dropped only if cleared here).
  bool has_extrinsics = true;
  bool has_ground = true;
  // The document as read (unknown keys, provenance); Write() merges into it.
  YAML::Node document;

  // Reads and validates; throws FormatError naming the file, line and key.
  static CalibrationBundle Read(const std::filesystem::path& path);
  static CalibrationBundle Parse(const std::string& text, const std::string& name);
  // Any bundle from a camera-only one (format, camera, provenance: what `org
  // calib intrinsics` writes) to a full one. The camera is required and
  // checked as by Read(); T_base_camera, ground and odometry are each read
  // and validated when present (has_extrinsics, has_ground tell which).
  static CalibrationBundle ReadPartial(const std::filesystem::path& path);
  static CalibrationBundle ParsePartial(const std::string& text, const std::string& name);
  // ReadPartial(); `has_rig` (optional) tells whether both T_base_camera and
  // ground were there.
  static CalibrationBundle ReadCameraOnly(const std::filesystem::path& path, bool* has_rig = nullptr);
  static CalibrationBundle ParseCameraOnly(const std::string& text, const std::string& name, bool* has_rig = nullptr);

  bool Has(BundleSection section) const;
  // Throws FormatError naming `file`, the missing section, what `needed_by`
  // needs it for and which command writes it, unless the bundle has it.
  void Require(BundleSection section, const std::string& file, const std::string& needed_by) const;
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
