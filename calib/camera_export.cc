#include "calib/camera_export.h"

#include "core/atomic_file.h"
#include "core/camera_yaml.h"
#include "core/calibration_bundle.h"
#include "core/error.h"
#include "core/yaml_fields.h"

namespace org::calib {

namespace {

std::string Emit(const YAML::Node& node) {
  YAML::Emitter out;
  out << node;
  return std::string(out.c_str()) + "\n";
}

YAML::Node RosMatrix(int rows, int cols, const std::vector<double>& data) {
  YAML::Node m(YAML::NodeType::Map);
  m["rows"] = rows;
  m["cols"] = cols;
  m["data"] = DoublesNode(data);
  return m;
}

}  // namespace

void WriteCameraToBundle(const std::filesystem::path& path, const CameraModel& camera, const YAML::Node& provenance) {
  const std::string problem = camera.Validate();
  if (!problem.empty()) throw Error(path.string() + ": not written: camera: " + problem);
  YAML::Node entry = YAML::Clone(provenance);
  if (std::filesystem::exists(path)) {
    const YamlFields f = YamlFields::Load(path);
    if (!f.root().IsMap()) f.Fail("", "expected a calibration bundle (a YAML map)");
    if (f.Has("camera") && (f.Has("T_base_camera") || f.Has("ground") || f.Has("odometry"))) {
      // A bundle with rig sections: core reads, validates and rewrites it
      // (the sections it has and unknown keys kept).
      CalibrationBundle bundle = CalibrationBundle::ReadPartial(path);
      bundle.camera = camera;
      bundle.AddProvenance("intrinsics", entry);
      bundle.Write(path);
      return;
    }
    if (f.Has("format") && f.RequiredString("format") != kCalibrationFormat) {
      f.Fail("format", std::string("unknown format version '") + f.RequiredString("format") + "' (expected " +
                           kCalibrationFormat + ")");
    }
    YAML::Node doc = YAML::Clone(f.root());
    doc["format"] = kCalibrationFormat;
    doc["camera"] = CameraToYaml(camera);
    if (!doc["provenance"].IsMap()) doc["provenance"] = YAML::Node(YAML::NodeType::Map);
    if (!entry["date"]) entry["date"] = IsoTimestampUtc();
    doc["provenance"]["intrinsics"] = entry;
    // Rig sections written by other tools without a camera yet: checked as
    // the bundle reader checks them, so that a broken one is reported and
    // the file left as it is.
    if (f.Has("T_base_camera") || f.Has("ground") || f.Has("odometry")) {
      CalibrationBundle::ParsePartial(Emit(doc), path.string());
    }
    WriteFileAtomic(path, Emit(doc));
    return;
  }
  YAML::Node doc(YAML::NodeType::Map);
  doc["format"] = kCalibrationFormat;
  doc["camera"] = CameraToYaml(camera);
  if (!entry["date"]) entry["date"] = IsoTimestampUtc();
  doc["provenance"]["intrinsics"] = entry;
  WriteFileAtomic(path, Emit(doc));
}

CameraModel ReadCameraSection(const std::filesystem::path& path) {
  return CalibrationBundle::ReadCameraOnly(path).camera;
}

std::string RosCameraInfoYaml(const CameraModel& camera, const std::string& camera_name) {
  YAML::Node doc(YAML::NodeType::Map);
  doc["image_width"] = camera.width;
  doc["image_height"] = camera.height;
  doc["camera_name"] = camera_name;
  doc["camera_matrix"] = RosMatrix(3, 3, {camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1});
  std::vector<double> d = camera.distortion;
  if (camera.type == CameraModelType::kPinholeRadtan) {
    d.resize(5, 0.0);  // plumb_bob: k1 k2 p1 p2 k3
    doc["distortion_model"] = "plumb_bob";
  } else {
    d.resize(4, 0.0);
    doc["distortion_model"] = "equidistant";
  }
  doc["distortion_coefficients"] = RosMatrix(1, static_cast<int>(d.size()), d);
  doc["rectification_matrix"] = RosMatrix(3, 3, {1, 0, 0, 0, 1, 0, 0, 0, 1});
  doc["projection_matrix"] =
      RosMatrix(3, 4, {camera.fx, 0, camera.cx, 0, 0, camera.fy, camera.cy, 0, 0, 0, 1, 0});
  return Emit(doc);
}

std::string KalibrCamchainYaml(const CameraModel& camera, const std::string& topic, std::string* warning) {
  YAML::Node cam(YAML::NodeType::Map);
  cam["camera_model"] = "pinhole";
  cam["intrinsics"] = DoublesNode({camera.fx, camera.fy, camera.cx, camera.cy});
  std::vector<double> d = camera.distortion;
  if (camera.type == CameraModelType::kPinholeRadtan) {
    cam["distortion_model"] = "radtan";
    if (d.size() > 4) {
      if (d[4] != 0.0 && warning) {
        *warning = "Kalibr's radtan model has no k3: k3 = " + FormatDouble(d[4]) + " is left out of the camchain";
      }
      d.resize(4);
    }
    d.resize(4, 0.0);
  } else {
    cam["distortion_model"] = "equidistant";
    d.resize(4, 0.0);
  }
  cam["distortion_coeffs"] = DoublesNode(d);
  YAML::Node res(YAML::NodeType::Sequence);
  res.SetStyle(YAML::EmitterStyle::Flow);
  res.push_back(camera.width);
  res.push_back(camera.height);
  cam["resolution"] = res;
  if (!topic.empty()) cam["rostopic"] = topic;
  YAML::Node doc(YAML::NodeType::Map);
  doc["cam0"] = cam;
  return Emit(doc);
}

}  // namespace org::calib
