#include "calib/rig_calibration.h"

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/ground_homography.h"
#include "tests/calib/rig_synthetic.h"
#include "tests/support/test_dir.h"

namespace org::calib {
namespace {

using testing::DriveOptions;
using testing::kDeg;
using testing::SimulateDrive;
using testing::SyntheticDrive;
using testing::SyntheticRig;

const SequenceId kId{"train", "01_CalibHall", "001"};

// Writes the drive as an ORG sequence (tiny blank images: the corners come
// from the injected source) and a bundle with the rig's camera and a wrong
// extrinsic, plus an unknown key that must survive.
void WriteRecording(const org::testing::TestDir& dir, const SyntheticRig& rig, const SyntheticDrive& drive) {
  SequenceWriter writer(dir.path() / "rec", kId);
  const cv::Mat blank(24, 32, CV_8UC3, cv::Scalar(128, 128, 128));
  for (size_t i = 0; i < drive.frames.size(); ++i) {
    OdometryRecord o;
    o.time = 0.1 * i;
    o.odom_from_base = drive.frames[i].odom_from_base;
    TimestampRecord t;
    t.image_time = o.time;
    t.odometry_time = o.time;
    writer.AddFrame(blank, o, t);
  }
  writer.Finish();
  CalibrationBundle bundle = testing::NominalRigBundle(rig);
  bundle.document["custom_key"] = 42;
  bundle.Write(dir / "calibration.yaml");
}

TargetViewSource SourceOf(const SyntheticDrive& drive) {
  return [&drive](size_t i, const Sequence&) { return drive.frames[i].view; };
}

CalibOdomCameraOptions OdomOptions(const org::testing::TestDir& dir, double height) {
  CalibOdomCameraOptions o;
  o.sequence = dir.path() / "rec" / "image" / kId.split / kId.scene / kId.seq;
  o.calibration = dir / "calibration.yaml";
  o.target = dir / "target.yaml";  // not read: the source is injected
  o.camera_height = height;
  o.quiet = true;
  return o;
}

TEST(RigCalibration, OdomCameraThenGroundRoundTrip) {
  org::testing::TestDir dir;
  SyntheticRig rig;
  rig.angles.pitch = 14 * kDeg;
  DriveOptions d;
  d.frames = 220;
  const SyntheticDrive drive = SimulateDrive(rig, d);
  WriteRecording(dir, rig, drive);

  const CalibOdomCameraResult r = RunCalibOdomCameraImpl(OdomOptions(dir, rig.translation.z()), SourceOf(drive));
  EXPECT_NE(r.summary.find("not observable"), std::string::npos);
  CalibrationBundle b = CalibrationBundle::Read(dir / "calibration.yaml");
  EXPECT_LT(AngleBetween(b.base_from_camera.rotation, rig.BaseFromCamera().rotation) / kDeg, 0.15);
  EXPECT_LT((b.base_from_camera.translation - rig.translation).norm(), 0.006);
  EXPECT_EQ(b.document["custom_key"].as<int>(), 42);
  EXPECT_TRUE(b.document["provenance"]["odom_camera"]["results"]["reprojection_rms_px"].IsDefined());
  EXPECT_TRUE(std::filesystem::exists(dir / "odom_camera_report" / "drive_top_view.png"));

  // Ground pairs at two poses of the drive, marked with 0.5 px noise.
  const Rigid3 pose_a = PlanarPose(0.1, 0.0, 0.0), pose_b = PlanarPose(0.45, 0.05, 7 * kDeg);
  const auto g = testing::MakeGroundPairs(rig, pose_a, pose_b, 8, 0.5);
  GroundPairs pairs;
  pairs.image_a = dir / "a.png";
  pairs.image_b = dir / "b.png";
  pairs.pose_a = pose_a;
  pairs.pose_b = pose_b;
  pairs.pairs = g.input.pairs;
  pairs.Write(dir / "ground_pairs.yaml");
  CalibGroundOptions go;
  go.pairs = dir / "ground_pairs.yaml";
  go.calibration = dir / "calibration.yaml";
  go.quiet = true;
  const CalibGroundResult gr = RunCalibGroundImpl(go);
  ASSERT_TRUE(gr.cross_check.has_value());
  EXPECT_TRUE(gr.cross_check->ok) << gr.cross_check->message;
  b = CalibrationBundle::Read(dir / "calibration.yaml");
  EXPECT_TRUE(b.document["provenance"]["ground"].IsDefined());
  EXPECT_TRUE(b.document["provenance"]["odom_camera"].IsDefined());
  EXPECT_TRUE(std::filesystem::exists(dir / "ground_report" / "ground_pairs.png"));

  // formats.md s.4 with the written bundle: floor pixels of frame t map into frame s within 0.5 px.
  const Rigid3 odom_t = PlanarPose(0.3, -0.02, -4 * kDeg), odom_s = PlanarPose(0.05, 0.03, 3 * kDeg);
  const Eigen::Matrix3d H = GroundHomographyFromOdometry(b.camera.K(), odom_t, odom_s, b.base_from_camera, b.ground);
  const Rigid3 s_from_t = RelativeCameraMotion(odom_t, odom_s, rig.BaseFromCamera());
  const GroundPlane truth = GroundPlaneFromExtrinsics(rig.BaseFromCamera());
  int checked = 0;
  for (double u = 60; u < 600; u += 90) {
    for (double v = 300; v < 470; v += 40) {
      const Eigen::Vector2d pt(u, v);
      const auto X = truth.IntersectRay(rig.camera.Unproject(pt));
      ASSERT_TRUE(X.has_value());
      const Eigen::Vector3d Xs = s_from_t * *X;
      const Eigen::Vector2d expected = rig.camera.UndistortPixel(rig.camera.Project(Xs));
      const Eigen::Vector2d mapped = ApplyHomography(H, rig.camera.UndistortPixel(pt));
      EXPECT_LT((mapped - expected).norm(), 0.5) << "pixel " << u << ", " << v;
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
}

TEST(RigCalibration, StraightLineDriveWritesNothing) {
  org::testing::TestDir dir;
  SyntheticRig rig;
  DriveOptions d;
  d.frames = 80;
  d.straight_only = true;
  const SyntheticDrive drive = SimulateDrive(rig, d);
  WriteRecording(dir, rig, drive);
  const std::string before = ReadTextFile(dir / "calibration.yaml");
  EXPECT_THROW(RunCalibOdomCameraImpl(OdomOptions(dir, 0.55), SourceOf(drive)), Error);
  EXPECT_EQ(ReadTextFile(dir / "calibration.yaml"), before);
  EXPECT_FALSE(std::filesystem::exists(dir / "odom_camera_report"));
}

TEST(RigCalibration, DegenerateGroundPairsWriteNothing) {
  org::testing::TestDir dir;
  SyntheticRig rig;
  CalibrationBundle bundle;
  bundle.camera = rig.camera;
  bundle.base_from_camera = rig.BaseFromCamera();
  bundle.ground = GroundPlaneFromExtrinsics(bundle.base_from_camera);
  bundle.Write(dir / "calibration.yaml");
  const std::string before = ReadTextFile(dir / "calibration.yaml");
  const Rigid3 pose = PlanarPose(0.2, 0.1, 0.3);
  const auto g = testing::MakeGroundPairs(rig, pose, pose, 6, 0.0);  // identical poses
  GroundPairs pairs;
  pairs.image_a = dir / "a.png";
  pairs.image_b = dir / "b.png";
  pairs.pose_a = pose;
  pairs.pose_b = pose;
  pairs.pairs = g.input.pairs;
  pairs.Write(dir / "ground_pairs.yaml");
  CalibGroundOptions go;
  go.pairs = dir / "ground_pairs.yaml";
  go.calibration = dir / "calibration.yaml";
  go.quiet = true;
  try {
    RunCalibGroundImpl(go);
    FAIL() << "identical poses accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ground_pairs.yaml"), std::string::npos) << e.what();
  }
  EXPECT_EQ(ReadTextFile(dir / "calibration.yaml"), before);
}

TEST(RigCalibration, OptionsCheckNamesTheProblem) {
  CalibOdomCameraOptions o;
  std::string why;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("SEQUENCE"), std::string::npos);
  CalibGroundOptions g;
  g.pairs = "p.yaml";
  g.calibration = "c.yaml";
  g.camera_height = -1;
  EXPECT_FALSE(g.Check(&why));
  EXPECT_NE(why.find("camera-height"), std::string::npos);
}

}  // namespace
}  // namespace org::calib
