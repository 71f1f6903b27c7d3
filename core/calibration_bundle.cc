#include "core/calibration_bundle.h"

#include <cmath>
#include <ctime>

#include <Eigen/Dense>

#include "core/atomic_file.h"
#include "core/camera_yaml.h"
#include "core/error.h"
#include "core/yaml_fields.h"

namespace org {

std::string BundleSectionKey(BundleSection section) {
  switch (section) {
    case BundleSection::kExtrinsics: return "T_base_camera";
    case BundleSection::kGround: return "ground";
    case BundleSection::kOdometry: return "odometry";
  }
  return "?";
}

std::string BundleSectionHelp(BundleSection section) {
  switch (section) {
    case BundleSection::kExtrinsics:
      return "T_base_camera (the camera's pose on the robot; `org calib odom-camera` writes it)";
    case BundleSection::kGround:
      return "ground (the floor plane in the camera frame; `org calib ground` writes it, and `org calib odom-camera` "
             "derives it from T_base_camera when it is missing)";
    case BundleSection::kOdometry:
      return "odometry (the wheel radii and base; `org calib odom-camera` writes it when the recording has wheel angles)";
  }
  return "?";
}

CameraModel CameraFromYaml(const YamlFields& f) {
  CameraModel cam;
  const std::string model = f.RequiredString("camera.model");
  try {
    cam.type = CameraModelTypeFromString(model);
  } catch (const Error& e) {
    f.Fail("camera.model", "expected pinhole-radtan or pinhole-equidistant, got '" + model + "'");
  }
  cam.width = f.RequiredInt("camera.width");
  cam.height = f.RequiredInt("camera.height");
  cam.fx = f.RequiredDouble("camera.fx");
  cam.fy = f.RequiredDouble("camera.fy");
  cam.cx = f.RequiredDouble("camera.cx");
  cam.cy = f.RequiredDouble("camera.cy");
  if (f.Has("camera.distortion")) {
    cam.distortion = f.RequiredDoubles("camera.distortion");
  }
  const std::string problem = cam.Validate();
  if (!problem.empty()) {
    f.Fail(problem.find("distortion") != std::string::npos ? "camera.distortion" : "camera", problem);
  }
  return cam;
}

YAML::Node CameraToYaml(const CameraModel& camera) {
  YAML::Node cam(YAML::NodeType::Map);
  cam["model"] = CameraModelTypeToString(camera.type);
  cam["width"] = camera.width;
  cam["height"] = camera.height;
  cam["fx"] = DoubleNode(camera.fx);
  cam["fy"] = DoubleNode(camera.fy);
  cam["cx"] = DoubleNode(camera.cx);
  cam["cy"] = DoubleNode(camera.cy);
  std::vector<double> dist = camera.distortion;
  if (dist.empty()) dist.assign(NumDistortionParams(camera.type), 0.0);
  cam["distortion"] = DoublesNode(dist);
  return cam;
}

namespace {

Rigid3 ReadExtrinsics(const YamlFields& f) {
  const std::vector<double> r = f.RequiredDoubles("T_base_camera.rotation", 9);
  const std::vector<double> t = f.RequiredDoubles("T_base_camera.translation", 3);
  Eigen::Matrix3d rot;
  rot << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
  const double orth = (rot * rot.transpose() - Eigen::Matrix3d::Identity()).norm();
  if (orth > 1e-6 || std::abs(rot.determinant() - 1.0) > 1e-6) {
    f.Fail("T_base_camera.rotation", "expected a rotation matrix (orthonormal, det +1), |R R^T - I| = " +
                                          std::to_string(orth));
  }
  return Rigid3(rot, Eigen::Vector3d(t[0], t[1], t[2]));
}

GroundPlane ReadGround(const YamlFields& f) {
  GroundPlane g;
  const std::vector<double> n = f.RequiredDoubles("ground.normal", 3);
  g.normal = Eigen::Vector3d(n[0], n[1], n[2]);
  g.distance = f.RequiredDouble("ground.distance");
  if (std::abs(g.normal.norm() - 1.0) > 1e-6) {
    f.Fail("ground.normal", "expected a unit vector, |n| = " + FormatDouble(g.normal.norm()));
  }
  if (!(g.distance > 0)) {
    f.Fail("ground.distance", "expected a positive camera height above the floor (m), got " + FormatDouble(g.distance));
  }
  return g;
}

// True when `node` holds 9 numbers equal to `r` to 1e-14 (matrix -> quaternion
// -> matrix round-off).
bool SameRotationAsWritten(const YAML::Node& node, const Eigen::Matrix3d& r) {
  if (!node.IsDefined() || !node.IsSequence() || node.size() != 9) return false;
  try {
    for (int i = 0; i < 9; ++i) {
      if (std::abs(node[i].as<double>() - r(i / 3, i % 3)) > 1e-14) return false;
    }
  } catch (const YAML::Exception&) {
    return false;
  }
  return true;
}

}  // namespace

CalibrationBundle CalibrationBundle::Read(const std::filesystem::path& path) {
  return Parse(ReadTextFile(path), path.string());
}

namespace {

void CheckFormat(const YamlFields& f) {
  const std::string format = f.RequiredString("format");
  if (format != kCalibrationFormat) {
    f.Fail("format", std::string("unknown format version '") + format + "' (expected " + kCalibrationFormat + ")");
  }
}

std::optional<WheelOdometryParams> ReadOdometry(const YamlFields& f);

}  // namespace

CalibrationBundle CalibrationBundle::ReadPartial(const std::filesystem::path& path) {
  return ParsePartial(ReadTextFile(path), path.string());
}

CalibrationBundle CalibrationBundle::ParsePartial(const std::string& text, const std::string& name) {
  const YamlFields f = YamlFields::Parse(text, name);
  CheckFormat(f);
  CalibrationBundle b;
  b.camera = CameraFromYaml(f);
  b.has_extrinsics = f.Has("T_base_camera");
  if (b.has_extrinsics) b.base_from_camera = ReadExtrinsics(f);
  b.has_ground = f.Has("ground");
  if (b.has_ground) b.ground = ReadGround(f);
  b.odometry = ReadOdometry(f);
  b.document = YAML::Clone(f.root());
  return b;
}

CalibrationBundle CalibrationBundle::ReadCameraOnly(const std::filesystem::path& path, bool* has_rig) {
  return ParseCameraOnly(ReadTextFile(path), path.string(), has_rig);
}

CalibrationBundle CalibrationBundle::ParseCameraOnly(const std::string& text, const std::string& name, bool* has_rig) {
  CalibrationBundle b = ParsePartial(text, name);
  if (has_rig) *has_rig = b.has_extrinsics && b.has_ground;
  return b;
}

bool CalibrationBundle::Has(BundleSection section) const {
  switch (section) {
    case BundleSection::kExtrinsics: return has_extrinsics;
    case BundleSection::kGround: return has_ground;
    case BundleSection::kOdometry: return odometry.has_value();
  }
  return false;
}

void CalibrationBundle::Require(BundleSection section, const std::string& file, const std::string& needed_by) const {
  if (Has(section)) return;
  throw FormatError(file, BundleSectionKey(section),
                    "section missing: " + needed_by + " needs " + BundleSectionHelp(section));
}

namespace {

std::optional<WheelOdometryParams> ReadOdometry(const YamlFields& f) {
  if (!f.Has("odometry")) return std::nullopt;
  WheelOdometryParams o;
  o.wheel_radius_left = f.RequiredDouble("odometry.wheel_radius_left");
  o.wheel_radius_right = f.RequiredDouble("odometry.wheel_radius_right");
  o.wheel_base = f.RequiredDouble("odometry.wheel_base");
  if (!(o.wheel_radius_left > 0) || !(o.wheel_radius_right > 0) || !(o.wheel_base > 0)) {
    f.Fail("odometry", "wheel radii and wheel base must be positive");
  }
  return o;
}

}  // namespace

CalibrationBundle CalibrationBundle::Parse(const std::string& text, const std::string& name) {
  const YamlFields f = YamlFields::Parse(text, name);
  CheckFormat(f);
  CalibrationBundle b;
  b.camera = CameraFromYaml(f);
  for (BundleSection section : {BundleSection::kExtrinsics, BundleSection::kGround}) {
    if (!f.Has(BundleSectionKey(section))) {
      f.Fail(BundleSectionKey(section), "section missing: the whole rig is needed here; " + BundleSectionHelp(section));
    }
  }
  b.base_from_camera = ReadExtrinsics(f);
  b.ground = ReadGround(f);
  b.odometry = ReadOdometry(f);
  b.document = YAML::Clone(f.root());
  return b;
}

void CalibrationBundle::Validate(const std::string& context) const {
  const std::string cam = camera.Validate();
  if (!cam.empty()) throw Error(context + ": camera: " + cam);
  if (has_ground) {
    const std::string g = ground.Validate();
    if (!g.empty()) throw Error(context + ": ground: " + g);
  }
}

std::string CalibrationBundle::ToYaml() const {
  YAML::Node doc = document.IsDefined() && document.IsMap() ? YAML::Clone(document) : YAML::Node(YAML::NodeType::Map);
  doc["format"] = kCalibrationFormat;

  // Merge into the existing section so that unknown camera keys survive.
  YAML::Node cam = doc["camera"].IsMap() ? doc["camera"] : YAML::Node(YAML::NodeType::Map);
  const YAML::Node fresh = CameraToYaml(camera);
  for (auto it = fresh.begin(); it != fresh.end(); ++it) cam[it->first.Scalar()] = it->second;
  doc["camera"] = cam;

  if (has_extrinsics) {
    YAML::Node ext = doc["T_base_camera"].IsMap() ? doc["T_base_camera"] : YAML::Node(YAML::NodeType::Map);
    const Eigen::Matrix3d r = base_from_camera.RotationMatrix();
    // Keep the rotation as read when it still is the same rotation: the
    // quaternion inside Rigid3 would change its last bits on every rewrite.
    if (!SameRotationAsWritten(ext["rotation"], r)) {
      ext["rotation"] = DoublesNode({r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)});
    }
    const Eigen::Vector3d& t = base_from_camera.translation;
    ext["translation"] = DoublesNode({t.x(), t.y(), t.z()});
    doc["T_base_camera"] = ext;
  } else if (doc["T_base_camera"].IsDefined()) {
    doc.remove("T_base_camera");
  }

  if (has_ground) {
    YAML::Node g = doc["ground"].IsMap() ? doc["ground"] : YAML::Node(YAML::NodeType::Map);
    g["normal"] = DoublesNode({ground.normal.x(), ground.normal.y(), ground.normal.z()});
    g["distance"] = DoubleNode(ground.distance);
    doc["ground"] = g;
  } else if (doc["ground"].IsDefined()) {
    doc.remove("ground");
  }

  if (odometry) {
    YAML::Node o = doc["odometry"].IsMap() ? doc["odometry"] : YAML::Node(YAML::NodeType::Map);
    o["wheel_radius_left"] = DoubleNode(odometry->wheel_radius_left);
    o["wheel_radius_right"] = DoubleNode(odometry->wheel_radius_right);
    o["wheel_base"] = DoubleNode(odometry->wheel_base);
    doc["odometry"] = o;
  }

  // Known sections first, in the order of formats.md, then everything else.
  YAML::Node ordered(YAML::NodeType::Map);
  for (const char* key : {"format", "camera", "T_base_camera", "ground", "odometry"}) {
    if (doc[key].IsDefined() && !doc[key].IsNull()) ordered[key] = doc[key];
  }
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (!ordered[key].IsDefined() || ordered[key].IsNull()) ordered[key] = it->second;
  }
  YAML::Emitter out;
  out << ordered;
  return std::string(out.c_str()) + "\n";
}

void CalibrationBundle::Write(const std::filesystem::path& path) const {
  Validate(path.string());
  WriteFileAtomic(path, ToYaml());
}

void CalibrationBundle::AddProvenance(const std::string& section, const YAML::Node& entry) {
  if (!document.IsDefined() || !document.IsMap()) document = YAML::Node(YAML::NodeType::Map);
  YAML::Node prov = document["provenance"];
  if (!prov.IsMap()) {
    prov = YAML::Node(YAML::NodeType::Map);
  }
  YAML::Node e = YAML::Clone(entry);
  if (!e["date"]) e["date"] = IsoTimestampUtc();
  prov[section] = e;
  document["provenance"] = prov;
}

std::string IsoTimestampUtc() {
  std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace org
