// `org calib ground` and `org calib odom-camera` run as commands (the built
// `org` binary) on generated inputs: the sim's ground pairs, and a drive in
// front of an AprilGrid rendered here (calib/target_render.h) with the real
// detector in the loop. The bundle gets the result with a provenance entry
// and keeps its other sections; degenerate inputs (collinear points,
// identical poses, a straight-line drive) end with a clear error and leave
// the bundle byte-identical.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "calib/target_render.h"
#include "capture/dataset/calibration_target.h"
#include "capture/dataset/ground_pairs.h"
#include "capture/dataset/sequence.h"
#include "core/atomic_file.h"
#include "core/calibration_bundle.h"
#include "tests/calib/rig_synthetic.h"
#include "tests/support/test_dir.h"

namespace org::calib {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::kDeg;

std::string Org(const std::string& args, int* status) {
  std::string output;
  *status = org::testing::RunCommand(org::testing::OrgBinary() + " " + args, &output);
  return output;
}

std::string Quoted(const fs::path& p) { return "'" + p.string() + "'"; }

class RigCli : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_FALSE(org::testing::OrgBinary().empty()) << "ORG_BINARY is not set (run through ctest)"; }
  org::testing::TestDir dir_;
};

// ------------------------------------------------------------------ ground

class GroundCli : public RigCli {
 protected:
  void SetUp() override {
    RigCli::SetUp();
    int status = -1;
    const std::string out = Org("--quiet sim ground-pairs --out " + Quoted(dir_.path()) + " --points 8 --seed 1", &status);
    ASSERT_EQ(status, 0) << out;
    const nlohmann::json truth = nlohmann::json::parse(ReadTextFile(dir_ / "ground_truth.json"));
    for (int i = 0; i < 3; ++i) truth_.normal(i) = truth.at("ground").at("normal").at(i).get<double>();
    truth_.distance = truth.at("ground").at("distance").get<double>();
    // A bundle whose ground is off and that has a section of its own.
    CalibrationBundle b = CalibrationBundle::Read(dir_ / "calibration.yaml");
    b.ground.distance *= 1.2;
    b.document["custom_section"]["kept"] = "yes";
    b.Write(dir_ / "calibration.yaml");
  }
  GroundPlane truth_;
};

TEST_F(GroundCli, WritesTheGroundWithProvenanceAndKeepsTheRest) {
  const CalibrationBundle before = CalibrationBundle::Read(dir_ / "calibration.yaml");
  int status = -1;
  const std::string out =
      Org("--quiet calib ground " + Quoted(dir_ / "ground_pairs.yaml") + " --calib " + Quoted(dir_ / "calibration.yaml"), &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_THAT(out, HasSubstr("transfer error rms"));
  EXPECT_THAT(out, HasSubstr("pixel noise"));
  const CalibrationBundle b = CalibrationBundle::Read(dir_ / "calibration.yaml");
  std::printf("org calib ground on sim pairs: normal off %.3f deg, d %.4f vs %.4f m\n", NormalAngle(b.ground, truth_) / kDeg,
              b.ground.distance, truth_.distance);
  const YAML::Node prov = b.document["provenance"]["ground"];
  ASSERT_TRUE(prov.IsDefined());
  // The sim's 640 x 360 views give sigmas of ~0.5 deg and ~1.5 %: the check
  // is against the reported sigma (its calibration is tested in
  // ground_from_pairs_test), with a loose absolute bound.
  const double sigma_deg = prov["results"]["normal_sigma_deg"].as<double>();
  const double sigma_m = prov["results"]["distance_sigma_m"].as<double>();
  EXPECT_LT(NormalAngle(b.ground, truth_) / kDeg, std::min(1.0, 3 * sigma_deg));
  EXPECT_LT(std::abs(b.ground.distance - truth_.distance), std::min(0.03 * truth_.distance, 3 * sigma_m));
  EXPECT_THAT(prov["tool"].as<std::string>(), HasSubstr("calib ground"));
  EXPECT_FALSE(prov["date"].as<std::string>().empty());
  EXPECT_THAT(prov["inputs"]["pairs_file"].as<std::string>(), HasSubstr("ground_pairs.yaml"));
  EXPECT_EQ(prov["results"]["residual_px"].size(), 8u);
  EXPECT_GT(prov["results"]["distance_sigma_m"].as<double>(), 0.0);
  EXPECT_EQ(b.document["custom_section"]["kept"].as<std::string>(), "yes");
  EXPECT_EQ(b.camera.fx, before.camera.fx);
  EXPECT_EQ(b.base_from_camera.translation, before.base_from_camera.translation);
  EXPECT_TRUE(fs::exists(dir_ / "ground_report" / "ground_pairs.png"));
}

TEST_F(GroundCli, CollinearPointsAreAnErrorAndTheBundleIsUntouched) {
  GroundPairs pairs = GroundPairs::Read(dir_ / "ground_pairs.yaml");
  for (size_t i = 0; i < pairs.pairs.size(); ++i) {  // every point on one image line
    pairs.pairs[i].pixel_a = Eigen::Vector2d(100 + 50.0 * i, 250 + 8.0 * i);
    pairs.pairs[i].pixel_b = Eigen::Vector2d(110 + 52.0 * i, 240 + 9.0 * i);
  }
  pairs.Write(dir_ / "collinear.yaml");
  const std::string before = ReadTextFile(dir_ / "calibration.yaml");
  int status = -1;
  const std::string out =
      Org("--quiet calib ground " + Quoted(dir_ / "collinear.yaml") + " --calib " + Quoted(dir_ / "calibration.yaml"), &status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_THAT(out, HasSubstr("collinear"));
  EXPECT_THAT(out, HasSubstr("collinear.yaml"));
  EXPECT_EQ(ReadTextFile(dir_ / "calibration.yaml"), before);
  EXPECT_FALSE(fs::exists(dir_ / "ground_report"));
}

TEST_F(GroundCli, IdenticalPosesAreAnErrorAndTheBundleIsUntouched) {
  GroundPairs pairs = GroundPairs::Read(dir_ / "ground_pairs.yaml");
  ASSERT_TRUE(pairs.pose_a.has_value());
  pairs.pose_b = pairs.pose_a;
  pairs.Write(dir_ / "same_pose.yaml");
  const std::string before = ReadTextFile(dir_ / "calibration.yaml");
  int status = -1;
  const std::string out =
      Org("--quiet calib ground " + Quoted(dir_ / "same_pose.yaml") + " --calib " + Quoted(dir_ / "calibration.yaml"), &status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_THAT(out, HasSubstr("poses are the same"));
  EXPECT_EQ(ReadTextFile(dir_ / "calibration.yaml"), before);
  EXPECT_FALSE(fs::exists(dir_ / "ground_report"));
}

// ------------------------------------------------------------- odom-camera

const SequenceId kDriveId{"train", "00_RigDrive", "001"};

// The board faces the robot (printed face towards -x of the odometry frame,
// its x to the robot's right, y up), 2.2 m ahead, centred at 0.45 m height.
Rigid3 FacingBoard(const CalibrationTarget& target) {
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(0, -1, 0);
  r.col(1) = Eigen::Vector3d(0, 0, 1);
  r.col(2) = Eigen::Vector3d(-1, 0, 0);
  double max_x = 0, max_y = 0;
  for (const Eigen::Vector3d& p : target.points) {
    max_x = std::max(max_x, p.x());
    max_y = std::max(max_y, p.y());
  }
  return Rigid3(r, Eigen::Vector3d(2.2, max_x / 2, 0.45 - max_y / 2));
}

// Renders the synthetic drive's true poses as images of the board and
// writes the recording (odometry as the drive's noisy odometry), target.yaml
// and a bundle with the right camera, a wrong mount and a section of its own.
fs::path WriteRenderedDrive(const org::testing::TestDir& dir, const testing::SyntheticRig& rig,
                            const testing::DriveOptions& options) {
  AprilgridParams grid;
  grid.tag_cols = 6;
  grid.tag_rows = 4;
  grid.tag_size = 0.12;
  grid.tag_spacing = 0.3;
  const CalibrationTarget target = CalibrationTarget::Aprilgrid(grid);
  target.Write(dir / "target.yaml");
  const testing::SyntheticDrive drive = testing::SimulateDrive(rig, options);
  const Rigid3 odom_from_target = FacingBoard(target);
  const Rigid3 X = rig.BaseFromCamera();
  TargetViewRenderOptions render;
  render.noise_sigma = 2;
  {
    SequenceWriter writer(dir.path() / "drive", kDriveId);
    for (size_t i = 0; i < drive.frames.size(); ++i) {
      render.seed = static_cast<unsigned>(i + 1);
      const Rigid3 cam_from_target = X.Inverse() * drive.true_odom_from_base[i].Inverse() * odom_from_target;
      cv::Mat gray = RenderTargetView(target, rig.camera, cam_from_target, render);
      OdometryRecord o;
      o.time = options.dt * static_cast<double>(i);
      o.odom_from_base = drive.frames[i].odom_from_base;
      TimestampRecord t;
      t.image_time = o.time;
      t.odometry_time = o.time;
      writer.AddFrame(gray, o, t);
    }
    writer.Finish();
  }
  CalibrationBundle bundle = testing::NominalRigBundle(rig);
  bundle.document["custom_section"]["kept"] = "yes";
  bundle.Write(dir / "calibration.yaml");
  return dir.path() / "drive" / "image" / kDriveId.split / kDriveId.scene / kDriveId.seq;
}

std::string OdomCameraArgs(const org::testing::TestDir& dir, const fs::path& sequence) {
  return "--quiet calib odom-camera " + Quoted(sequence) + " --calib " + Quoted(dir / "calibration.yaml") + " --target " +
         Quoted(dir / "target.yaml") + " --camera-height 0.55";
}

TEST_F(RigCli, OdomCameraOnARenderedDrive) {
  testing::SyntheticRig rig;
  rig.translation.z() = 0.55;
  testing::DriveOptions d;
  d.frames = 80;
  d.turn_scale = 0.6;  // heading within about +-15 deg: the whole board stays in view
  const fs::path seq = WriteRenderedDrive(dir_, rig, d);
  int status = -1;
  const std::string out = Org(OdomCameraArgs(dir_, seq), &status);
  ASSERT_EQ(status, 0) << out;
  std::printf("%s", out.c_str());
  EXPECT_THAT(out, HasSubstr("not observable"));
  const CalibrationBundle b = CalibrationBundle::Read(dir_ / "calibration.yaml");
  const MountAngles est = MountAnglesOf(b.base_from_camera.RotationMatrix());
  std::printf("org calib odom-camera on a rendered drive: yaw %+.3f pitch %+.3f roll %+.3f deg off, x %+.1f y %+.1f mm off\n",
              (est.yaw - rig.angles.yaw) / kDeg, (est.pitch - rig.angles.pitch) / kDeg, (est.roll - rig.angles.roll) / kDeg,
              (b.base_from_camera.translation.x() - rig.translation.x()) * 1000,
              (b.base_from_camera.translation.y() - rig.translation.y()) * 1000);
  // The tolerances (measured 2026-12-13: yaw -0.06 deg, pitch and
  // roll 0.001 deg, x -0.8 mm, y -0.7 mm).
  EXPECT_NEAR(est.yaw / kDeg, rig.angles.yaw / kDeg, 0.1);
  EXPECT_NEAR(est.pitch / kDeg, rig.angles.pitch / kDeg, 0.1);
  EXPECT_NEAR(est.roll / kDeg, rig.angles.roll / kDeg, 0.1);
  EXPECT_NEAR(b.base_from_camera.translation.x(), rig.translation.x(), 0.005);
  EXPECT_NEAR(b.base_from_camera.translation.y(), rig.translation.y(), 0.005);
  EXPECT_DOUBLE_EQ(b.base_from_camera.translation.z(), 0.55);
  const YAML::Node prov = b.document["provenance"]["odom_camera"];
  ASSERT_TRUE(prov.IsDefined());
  EXPECT_THAT(prov["tool"].as<std::string>(), HasSubstr("calib odom-camera"));
  EXPECT_EQ(prov["inputs"]["frames"].as<int>(), d.frames);
  EXPECT_GT(prov["results"]["corners"].as<int>(), 1000);
  EXPECT_EQ(b.document["custom_section"]["kept"].as<std::string>(), "yes");
  EXPECT_EQ(b.camera.fx, rig.camera.fx);
  EXPECT_TRUE(fs::exists(dir_ / "odom_camera_report" / "drive_top_view.png"));
}

TEST_F(RigCli, OdomCameraRefusesAStraightLineDrive) {
  testing::SyntheticRig rig;
  testing::DriveOptions d;
  d.frames = 24;
  d.straight_only = true;
  const fs::path seq = WriteRenderedDrive(dir_, rig, d);
  const std::string before = ReadTextFile(dir_ / "calibration.yaml");
  int status = -1;
  const std::string out = Org(OdomCameraArgs(dir_, seq), &status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_THAT(out, HasSubstr("straight line"));
  EXPECT_EQ(ReadTextFile(dir_ / "calibration.yaml"), before);
  EXPECT_FALSE(fs::exists(dir_ / "odom_camera_report"));
}

}  // namespace
}  // namespace org::calib
