#include "calib/camera_export.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "core/atomic_file.h"
#include "core/calibration_bundle.h"
#include "core/error.h"
#include "tests/support/test_dir.h"

namespace org::calib {
namespace {

CameraModel Camera() {
  CameraModel c;
  c.width = 1280;
  c.height = 720;
  c.fx = 900.5;
  c.fy = 899.25;
  c.cx = 640.1;
  c.cy = 361.2;
  c.distortion = {-0.2, 0.05, 0.001, -0.002, 0.01};
  return c;
}

YAML::Node Prov() {
  YAML::Node p;
  p["rms_px"] = 0.12;
  return p;
}

TEST(CameraExport, CreatesCameraOnlyBundle) {
  org::testing::TestDir dir;
  WriteCameraToBundle(dir / "calibration.yaml", Camera(), Prov());
  const CameraModel back = ReadCameraSection(dir / "calibration.yaml");
  EXPECT_EQ(back.fx, 900.5);
  EXPECT_EQ(back.distortion, Camera().distortion);
  const YAML::Node doc = YAML::LoadFile((dir / "calibration.yaml").string());
  EXPECT_EQ(doc["format"].as<std::string>(), "org-calibration/1");
  EXPECT_DOUBLE_EQ(doc["provenance"]["intrinsics"]["rms_px"].as<double>(), 0.12);
  EXPECT_TRUE(doc["provenance"]["intrinsics"]["date"].IsDefined());
}

TEST(CameraExport, UpdatesFullBundleKeepingOtherSections) {
  org::testing::TestDir dir;
  CalibrationBundle b;
  b.camera = Camera();
  b.camera.fx = 1;
  b.base_from_camera = Rigid3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.1, 0, 0.3));
  b.ground.normal = Eigen::Vector3d(0, -1, 0);
  b.ground.distance = 0.3;
  b.document = YAML::Load("custom_key: 42\n");
  b.Write(dir / "calibration.yaml");
  WriteCameraToBundle(dir / "calibration.yaml", Camera(), Prov());
  const CalibrationBundle back = CalibrationBundle::Read(dir / "calibration.yaml");
  EXPECT_EQ(back.camera.fx, 900.5);
  EXPECT_DOUBLE_EQ(back.ground.distance, 0.3);
  EXPECT_DOUBLE_EQ(back.base_from_camera.translation.x(), 0.1);
  EXPECT_EQ(back.document["custom_key"].as<int>(), 42);
  EXPECT_TRUE(back.document["provenance"]["intrinsics"].IsDefined());
}

TEST(CameraExport, BrokenBundleIsNotOverwritten) {
  org::testing::TestDir dir;
  const std::string broken = "format: org-calibration/1\nT_base_camera: {rotation: [1, 2], translation: [0, 0, 0]}\n"
                             "ground: {normal: [0, -1, 0], distance: 0.3}\n";
  WriteFileAtomic(dir / "calibration.yaml", broken);
  EXPECT_THROW(WriteCameraToBundle(dir / "calibration.yaml", Camera(), Prov()), Error);
  EXPECT_EQ(ReadTextFile(dir / "calibration.yaml"), broken);
}

TEST(CameraExport, InvalidCameraIsNotWritten) {
  org::testing::TestDir dir;
  CameraModel c = Camera();
  c.fx = -1;
  EXPECT_THROW(WriteCameraToBundle(dir / "calibration.yaml", c, Prov()), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "calibration.yaml"));
}

TEST(CameraExport, RosCameraInfoHasTheStandardKeys) {
  const YAML::Node doc = YAML::Load(RosCameraInfoYaml(Camera(), "front"));
  EXPECT_EQ(doc["image_width"].as<int>(), 1280);
  EXPECT_EQ(doc["image_height"].as<int>(), 720);
  EXPECT_EQ(doc["camera_name"].as<std::string>(), "front");
  EXPECT_EQ(doc["distortion_model"].as<std::string>(), "plumb_bob");
  EXPECT_EQ(doc["camera_matrix"]["data"].size(), 9u);
  EXPECT_DOUBLE_EQ(doc["camera_matrix"]["data"][2].as<double>(), 640.1);
  EXPECT_EQ(doc["distortion_coefficients"]["cols"].as<int>(), 5);
  EXPECT_DOUBLE_EQ(doc["distortion_coefficients"]["data"][4].as<double>(), 0.01);
  EXPECT_EQ(doc["rectification_matrix"]["data"].size(), 9u);
  EXPECT_EQ(doc["projection_matrix"]["rows"].as<int>(), 3);
  EXPECT_EQ(doc["projection_matrix"]["cols"].as<int>(), 4);
  EXPECT_DOUBLE_EQ(doc["projection_matrix"]["data"][5].as<double>(), 899.25);
}

TEST(CameraExport, KalibrCamchainWarnsAboutK3) {
  std::string warning;
  const YAML::Node doc = YAML::Load(KalibrCamchainYaml(Camera(), "/cam0/image_raw", &warning));
  const YAML::Node cam = doc["cam0"];
  EXPECT_EQ(cam["camera_model"].as<std::string>(), "pinhole");
  EXPECT_EQ(cam["distortion_model"].as<std::string>(), "radtan");
  EXPECT_EQ(cam["intrinsics"].size(), 4u);
  EXPECT_DOUBLE_EQ(cam["intrinsics"][0].as<double>(), 900.5);
  EXPECT_EQ(cam["distortion_coeffs"].size(), 4u);
  EXPECT_EQ(cam["resolution"][0].as<int>(), 1280);
  EXPECT_NE(warning.find("k3"), std::string::npos);

  CameraModel fish = Camera();
  fish.type = CameraModelType::kPinholeEquidistant;
  fish.distortion = {0.1, 0.01, 0.001, 0.0001};
  const YAML::Node f = YAML::Load(KalibrCamchainYaml(fish, ""))["cam0"];
  EXPECT_EQ(f["distortion_model"].as<std::string>(), "equidistant");
}

}  // namespace
}  // namespace org::calib
