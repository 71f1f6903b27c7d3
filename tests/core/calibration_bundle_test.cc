#include "core/calibration_bundle.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "tests/support/test_dir.h"

namespace org {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

using org::testing::ErrorOf;

CalibrationBundle TestBundle() {
  CalibrationBundle b;
  b.camera.type = CameraModelType::kPinholeRadtan;
  b.camera.width = 1920;
  b.camera.height = 1080;
  b.camera.fx = 1415.31;
  b.camera.fy = 1416.2;
  b.camera.cx = 986.48;
  b.camera.cy = 543.15;
  b.camera.distortion = {-0.1, 0.01, 0.001, -0.002, 1.0 / 3.0};
  Eigen::Matrix3d r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  b.base_from_camera = Rigid3(Eigen::Matrix3d(r * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix()),
                              Eigen::Vector3d(0.1, 0.02, 0.6));
  b.ground = GroundPlaneFromExtrinsics(b.base_from_camera);
  b.odometry = WheelOdometryParams{0.0351, 0.0353, 0.231};
  return b;
}

// A valid bundle text with unknown keys, for edits by the bad-input cases.
const char* kBundleText = R"(format: org-calibration/1
camera:
  model: pinhole-radtan
  width: 640
  height: 480
  fx: 500
  fy: 501
  cx: 320
  cy: 240
  distortion: [0.1, -0.05, 0, 0, 0]
  serial: cam-42
T_base_camera:
  rotation: [0, 0, 1, -1, 0, 0, 0, -1, 0]
  translation: [0.1, 0, 0.5]
ground:
  normal: [0, -1, 0]
  distance: 0.5
provenance:
  intrinsics: {tool: kalibr, residual_px: 0.21}
site_notes: {room: lab 3}
)";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(CalibrationBundle, RoundTripIsExact) {
  testing::TestDir dir;
  const CalibrationBundle b = TestBundle();
  b.Write(dir / "calibration.yaml");
  const CalibrationBundle back = CalibrationBundle::Read(dir / "calibration.yaml");
  EXPECT_EQ(back.camera.type, b.camera.type);
  EXPECT_EQ(back.camera.width, b.camera.width);
  EXPECT_EQ(back.camera.fx, b.camera.fx);
  EXPECT_EQ(back.camera.cy, b.camera.cy);
  EXPECT_EQ(back.camera.distortion, b.camera.distortion);
  EXPECT_THAT(back.base_from_camera.RotationMatrix(), EigenNear(b.base_from_camera.RotationMatrix(), 1e-15));
  EXPECT_EQ(back.base_from_camera.translation, b.base_from_camera.translation);
  EXPECT_EQ(back.ground.normal, b.ground.normal);
  EXPECT_EQ(back.ground.distance, b.ground.distance);
  ASSERT_TRUE(back.odometry);
  EXPECT_EQ(back.odometry->wheel_radius_right, 0.0353);
  // Writing what was read gives the same bytes.
  back.Write(dir / "again.yaml");
  EXPECT_EQ(ReadTextFile(dir / "again.yaml"), ReadTextFile(dir / "calibration.yaml"));
}

TEST(CalibrationBundle, EquidistantRoundTrip) {
  testing::TestDir dir;
  CalibrationBundle b = TestBundle();
  b.camera.type = CameraModelType::kPinholeEquidistant;
  b.camera.distortion = {0.01, -0.02, 0.003, -0.0004};
  b.odometry.reset();
  b.Write(dir / "c.yaml");
  const CalibrationBundle back = CalibrationBundle::Read(dir / "c.yaml");
  EXPECT_EQ(back.camera.type, CameraModelType::kPinholeEquidistant);
  EXPECT_EQ(back.camera.distortion, b.camera.distortion);
  EXPECT_FALSE(back.odometry);
}

TEST(CalibrationBundle, UnknownKeysSurviveARewriteAndProvenanceIsAdded) {
  testing::TestDir dir;
  WriteFileAtomic(dir / "c.yaml", kBundleText);
  CalibrationBundle b = CalibrationBundle::Read(dir / "c.yaml");
  b.ground.distance = 0.55;
  YAML::Node entry;
  entry["tool"] = "org calib ground";
  entry["pairs"] = 12;
  b.AddProvenance("ground", entry);
  b.Write(dir / "c.yaml");
  const CalibrationBundle back = CalibrationBundle::Read(dir / "c.yaml");
  EXPECT_EQ(back.ground.distance, 0.55);
  EXPECT_EQ(back.document["camera"]["serial"].as<std::string>(), "cam-42");
  EXPECT_EQ(back.document["site_notes"]["room"].as<std::string>(), "lab 3");
  EXPECT_EQ(back.document["provenance"]["intrinsics"]["tool"].as<std::string>(), "kalibr");
  EXPECT_EQ(back.document["provenance"]["ground"]["tool"].as<std::string>(), "org calib ground");
  EXPECT_EQ(back.document["provenance"]["ground"]["pairs"].as<int>(), 12);
  EXPECT_TRUE(back.document["provenance"]["ground"]["date"].IsDefined());
}

struct BadCase {
  std::string from, to, expected;
};

TEST(CalibrationBundle, EachBadInputGivesItsSpecificError) {
  const std::vector<BadCase> cases = {
      {"format: org-calibration/1", "format: org-calibration/2",
       "c.yaml:1: key 'format': unknown format version 'org-calibration/2'"},
      {"  normal: [0, -1, 0]", "  normal: [0, -0.9, 0]", "c.yaml:16: key 'ground.normal': expected a unit vector"},
      {"  distance: 0.5", "  distance: -0.5", "c.yaml:17: key 'ground.distance': expected a positive camera height"},
      {"  fx: 500", "  fx: abc", "c.yaml:6: key 'camera.fx': expected a number, got 'abc'"},
      {"  fy: 501\n", "", "key 'camera.fy': required key is missing"},
      {"  model: pinhole-radtan", "  model: fisheye", "key 'camera.model': expected pinhole-radtan or"},
      {"[0.1, -0.05, 0, 0, 0]", "[0.1, -0.05, 0]", "key 'camera.distortion': pinhole-radtan takes 4 or 5"},
      {"[0, 0, 1, -1, 0, 0, 0, -1, 0]", "[0, 0, 1, -1, 0, 0, 0, -1, 0.5]",
       "c.yaml:13: key 'T_base_camera.rotation': expected a rotation matrix"},
      {"[0.1, 0, 0.5]", "[0.1, 0]", "key 'T_base_camera.translation': expected 3 numbers, got 2"},
      {"  width: 640", "  width: 640.5", "key 'camera.width': expected an integer"},
      {"  cx: 320", "  cx: .nan", "key 'camera.cx': expected a number"},
      {"camera:\n", "camera: [\n", "c.yaml:"},
  };
  for (const auto& c : cases) {
    const std::string text = Replace(kBundleText, c.from, c.to);
    EXPECT_THAT(ErrorOf([&] { CalibrationBundle::Parse(text, "c.yaml"); }), HasSubstr(c.expected)) << c.to;
  }
}

// formats.md s.3: only format and camera are required; a bundle grows one
// section per calibration step, in either order.
TEST(CalibrationBundle, PartialBundlesReadAndWriteOnlyTheirSections) {
  const std::string camera_only = Replace(Replace(kBundleText, "T_base_camera:\n  rotation: [0, 0, 1, -1, 0, 0, 0, -1, 0]\n"
                                                               "  translation: [0.1, 0, 0.5]\n", ""),
                                          "ground:\n  normal: [0, -1, 0]\n  distance: 0.5\n", "");
  CalibrationBundle b = CalibrationBundle::ParsePartial(camera_only, "c.yaml");
  EXPECT_FALSE(b.has_extrinsics);
  EXPECT_FALSE(b.has_ground);
  EXPECT_EQ(b.camera.fx, 500);
  // The ground alone (as `org calib ground` adds it first) is written alone.
  b.ground.normal = Eigen::Vector3d(0, -1, 0);
  b.ground.distance = 0.6;
  b.has_ground = true;
  testing::TestDir dir;
  b.Write(dir / "c.yaml");
  const std::string written = ReadTextFile(dir / "c.yaml");
  EXPECT_THAT(written, HasSubstr("ground:"));
  EXPECT_THAT(written, Not(HasSubstr("T_base_camera")));
  EXPECT_THAT(written, HasSubstr("site_notes"));
  const CalibrationBundle back = CalibrationBundle::ReadPartial(dir / "c.yaml");
  EXPECT_TRUE(back.has_ground);
  EXPECT_FALSE(back.has_extrinsics);
  EXPECT_EQ(back.ground.distance, 0.6);
  // A present section is still validated.
  EXPECT_THAT(ErrorOf([&] { CalibrationBundle::ParsePartial(Replace(kBundleText, "  distance: 0.5", "  distance: -1"), "c.yaml"); }),
              HasSubstr("key 'ground.distance'"));
}

TEST(CalibrationBundle, AMissingSectionIsNamedWithTheCommandThatWritesIt) {
  const std::string no_rig = Replace(kBundleText, "T_base_camera:\n  rotation: [0, 0, 1, -1, 0, 0, 0, -1, 0]\n"
                                                  "  translation: [0.1, 0, 0.5]\n", "");
  // Read() is for the tools that need the whole rig.
  EXPECT_THAT(ErrorOf([&] { CalibrationBundle::Parse(no_rig, "c.yaml"); }),
              AllOf(HasSubstr("c.yaml"), HasSubstr("key 'T_base_camera'"), HasSubstr("org calib odom-camera")));
  const CalibrationBundle b = CalibrationBundle::ParsePartial(no_rig, "c.yaml");
  EXPECT_TRUE(b.Has(BundleSection::kGround));
  EXPECT_NO_THROW(b.Require(BundleSection::kGround, "c.yaml", "x"));
  EXPECT_THAT(ErrorOf([&] { b.Require(BundleSection::kExtrinsics, "c.yaml", "calib check"); }),
              AllOf(HasSubstr("key 'T_base_camera'"), HasSubstr("calib check needs"), HasSubstr("org calib odom-camera")));
  const std::string no_ground = Replace(kBundleText, "ground:\n  normal: [0, -1, 0]\n  distance: 0.5\n", "");
  EXPECT_THAT(ErrorOf([&] { CalibrationBundle::Parse(no_ground, "c.yaml"); }),
              AllOf(HasSubstr("key 'ground'"), HasSubstr("org calib ground")));
}

TEST(CalibrationBundle, InvalidBundleDoesNotReplaceAGoodFile) {
  testing::TestDir dir;
  TestBundle().Write(dir / "calibration.yaml");
  const std::string before = ReadTextFile(dir / "calibration.yaml");
  CalibrationBundle bad = TestBundle();
  bad.ground.normal = Eigen::Vector3d(0, 2, 0);
  EXPECT_THAT(ErrorOf([&] { bad.Write(dir / "calibration.yaml"); }), HasSubstr("normal must be a unit vector"));
  bad = TestBundle();
  bad.ground.distance = -1;
  EXPECT_THAT(ErrorOf([&] { bad.Write(dir / "calibration.yaml"); }), HasSubstr("distance must be positive"));
  bad = TestBundle();
  bad.camera.fx = 0;
  EXPECT_THROW(bad.Write(dir / "calibration.yaml"), Error);
  EXPECT_EQ(ReadTextFile(dir / "calibration.yaml"), before);
  // No temporary files are left behind.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(AtomicFile, ReplacesWholeFilesAndCreatesFolders) {
  testing::TestDir dir;
  WriteFileAtomic(dir / "a/b/c.txt", "one");
  EXPECT_EQ(ReadTextFile(dir / "a/b/c.txt"), "one");
  WriteFileAtomic(dir / "a/b/c.txt", "two");
  EXPECT_EQ(ReadTextFile(dir / "a/b/c.txt"), "two");
  EXPECT_THAT(ErrorOf([&] { ReadTextFile(dir / "missing.txt"); }), HasSubstr("missing.txt"));
  // A folder in the way: the write fails and names the path.
  std::filesystem::create_directories(dir / "d/e.txt");
  EXPECT_THAT(ErrorOf([&] { WriteFileAtomic(dir / "d/e.txt", "x"); }), HasSubstr("e.txt"));
}

}  // namespace
}  // namespace org
