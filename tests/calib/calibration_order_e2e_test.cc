// A new robot calibrated in either order from a fresh bundle (formats.md
// s.3: only format and camera are required), on one rendered `sim
// calib-odom` recording (sim/calibration_recordings.h) with its
// ground_truth.json:
//   A (the paper's): intrinsics -> ground from pairs without poses and a
//     tape-measured height -> odom-camera -> ground again with the pairs'
//     poses, now that T_base_camera exists (d measured);
//   B: intrinsics -> odom-camera with a tape-measured height -> ground with
//     poses -> odom-camera again (the height now measured).
// The fresh bundle is what `org calib intrinsics` writes (calib/
// camera_export.h's WriteCameraToBundle) with the recording's true camera:
// each sim recording has a camera of its own, and the intrinsics step is
// tested on its own recordings elsewhere. The floor pairs are the marked
// points a person would click on two frames of the same drive: floor points
// projected with the true rig and exact poses plus 0.3 px of noise; their
// poses are the drive's odometry (with its noise), as `org annotate
// ground-pairs` writes them.

#include <cmath>
#include <cstdio>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "calib/aprilgrid_detector.h"
#include "calib/bundle_report.h"
#include "calib/camera_export.h"
#include "calib/planar_hand_eye.h"
#include "calib/rig_calibration.h"
#include "capture/dataset/calibration_target.h"
#include "capture/dataset/ground_pairs.h"
#include "capture/dataset/sequence.h"
#include "core/atomic_file.h"
#include "core/calibration_bundle.h"
#include "sim/calibration_recordings.h"
#include "tests/support/test_dir.h"

namespace org::calib {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using org::testing::ErrorOf;
constexpr double kDeg = M_PI / 180.0;

Rigid3 RigidFromJson(const nlohmann::json& j) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 9; ++i) r(i / 3, i % 3) = j.at("rotation").at(i).get<double>();
  const auto& t = j.at("translation");
  return Rigid3(r, Eigen::Vector3d(t.at(0).get<double>(), t.at(1).get<double>(), t.at(2).get<double>()));
}

// One small recording for the suite (320x240, 150 frames, one spin), its
// AprilGrid detections (made once, shared by every odom-camera run), and
// the floor pairs.
class CalibrationOrder : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new org::testing::TestDir;
    AprilgridParams grid;
    grid.tag_cols = 4;
    grid.tag_rows = 3;
    grid.tag_size = 0.2;
    grid.tag_spacing = 0.3;
    CalibrationTarget::Aprilgrid(grid).Write(target());
    sim::SimCalibOdomOptions so;
    so.target = target();
    so.out = drive();
    so.width = 320;
    so.height = 240;
    so.frames = 150;
    so.spins = 1;
    so.edge_samples_per_axis = 3;
    so.seed = 2;
    so.progress.quiet = true;
    sim::SimulateCalibOdom(so);
    truth_ = new nlohmann::json(nlohmann::json::parse(ReadTextFile(drive() / "ground_truth.json")));
    const CalibrationBundle sim_bundle = CalibrationBundle::Read(drive() / "calibration.yaml");
    camera_ = new CameraModel(sim_bundle.camera);

    const DatasetSelection sel = ResolveDatasetPath(drive());
    const Sequence seq = Sequence::Open(sel.root, sel.sequences.at(0));
    AprilgridDetector detector(CalibrationTarget::Read(target()), AprilgridDetectorOptions());
    views_ = new std::vector<TargetView>;
    for (size_t i = 0; i < seq.size(); ++i) views_->push_back(detector.Detect(seq.ReadImage(i), seq.frames()[i].name).view);
    MakePairs(seq);
  }
  static void TearDownTestSuite() {
    delete views_;
    delete camera_;
    delete truth_;
    delete dir_;
  }

  // Floor points seen in two frames 0.3 m or more apart, true projections + noise.
  static void MakePairs(const Sequence& seq) {
    const Rigid3 x = TrueRig();
    const auto& poses = truth_->at("poses");
    auto exact = [&](size_t i) {
      const auto& p = poses.at(i);
      return PlanarPose(p.at(2).get<double>(), p.at(3).get<double>(), p.at(4).get<double>());
    };
    size_t a = 0, b = 0;
    double best = 0;
    for (size_t i = 0; i < seq.size(); ++i) {
      for (size_t j = i + 1; j < seq.size() && j < i + 40; ++j) {
        const Rigid3 rel = exact(i).Inverse() * exact(j);
        const double turn = Eigen::AngleAxisd(rel.rotation).angle();
        const double score = rel.translation.norm() - 2.0 * turn;  // move, but not turn much
        if (score > best) {
          best = score;
          a = i;
          b = j;
        }
      }
    }
    ASSERT_GT(best, 0.2);
    std::mt19937_64 rng(11);
    std::normal_distribution<double> noise(0.0, 0.3);
    std::uniform_real_distribution<double> uu(10, camera_->width - 10), vv(0.4 * camera_->height, camera_->height - 10);
    const Rigid3 cam_a = exact(a) * x, cam_b = exact(b) * x;
    GroundPairs pairs;
    pairs.image_a = seq.frames()[a].image_path;
    pairs.image_b = seq.frames()[b].image_path;
    pairs.pose_a = seq.frames()[a].odometry.odom_from_base;
    pairs.pose_b = seq.frames()[b].odometry.odom_from_base;
    for (int tries = 0; tries < 5000 && pairs.pairs.size() < 30; ++tries) {
      const Eigen::Vector3d ray = cam_a.rotation * camera_->Unproject(Eigen::Vector2d(uu(rng), vv(rng)));
      if (!(ray.z() < -1e-3)) continue;
      const Eigen::Vector3d p = cam_a.translation - (cam_a.translation.z() / ray.z()) * ray;  // z = 0
      const Eigen::Vector3d in_a = cam_a.Inverse() * p, in_b = cam_b.Inverse() * p;
      if (in_b.z() < 0.3 || in_a.z() < 0.3) continue;
      const Eigen::Vector2d pa = camera_->Project(in_a), pb = camera_->Project(in_b);
      if (pb.x() < 10 || pb.y() < 10 || pb.x() > camera_->width - 10 || pb.y() > camera_->height - 10) continue;
      GroundPointPair g;
      g.pixel_a = pa + Eigen::Vector2d(noise(rng), noise(rng));
      g.pixel_b = pb + Eigen::Vector2d(noise(rng), noise(rng));
      pairs.pairs.push_back(g);
    }
    ASSERT_GE(pairs.pairs.size(), 20u);
    pairs.Write(dir_->path() / "pairs_with_poses.yaml");
    pairs.pose_a.reset();
    pairs.pose_b.reset();
    pairs.Write(dir_->path() / "pairs_without_poses.yaml");
  }

  static fs::path target() { return dir_->path() / "target.yaml"; }
  static fs::path drive() { return dir_->path() / "drive"; }
  static Rigid3 TrueRig() { return RigidFromJson(truth_->at("T_base_camera")); }
  static GroundPlane TrueGround() { return GroundPlaneFromExtrinsics(TrueRig()); }
  // A tape measure: 1.5 cm off.
  static double TapeHeight() { return TrueRig().translation.z() + 0.015; }

  fs::path FreshBundle(const std::string& name) {
    const fs::path path = dir_->path() / name / "calibration.yaml";
    YAML::Node prov;
    prov["tool"] = "org calib intrinsics (the recording's true camera)";
    WriteCameraToBundle(path, *camera_, prov);
    return path;
  }

  CalibGroundResult Ground(const fs::path& bundle, bool poses, std::optional<double> height) {
    CalibGroundOptions o;
    o.pairs = dir_->path() / (poses ? "pairs_with_poses.yaml" : "pairs_without_poses.yaml");
    o.calibration = bundle;
    o.camera_height = height;
    o.quiet = true;
    const CalibGroundResult r = RunCalibGroundImpl(o);
    std::printf("%s", r.summary.c_str());
    return r;
  }

  CalibOdomCameraResult OdomCamera(const fs::path& bundle, std::optional<double> height) {
    CalibOdomCameraOptions o;
    o.sequence = drive();
    o.calibration = bundle;
    o.target = target();
    o.camera_height = height;
    o.quiet = true;
    const std::vector<TargetView>* views = views_;
    const CalibOdomCameraResult r = RunCalibOdomCameraImpl(o, [views](size_t i, const Sequence&) { return (*views)[i]; });
    std::printf("%s", r.summary.c_str());
    return r;
  }

  // The mount against the truth: angles within 0.15 deg, x and y within 1 cm.
  void ExpectMount(const CalibrationBundle& b, const std::string& what) {
    ASSERT_TRUE(b.has_extrinsics) << what;
    const MountAngles e = MountAnglesOf(b.base_from_camera.RotationMatrix());
    const MountAngles t = MountAnglesOf(TrueRig().RotationMatrix());
    const Eigen::Vector3d de = b.base_from_camera.translation - TrueRig().translation;
    std::printf("%s: yaw %+.3f pitch %+.3f roll %+.3f deg off, x %+.1f y %+.1f z %+.1f mm off\n", what.c_str(),
                (e.yaw - t.yaw) / kDeg, (e.pitch - t.pitch) / kDeg, (e.roll - t.roll) / kDeg, de.x() * 1000,
                de.y() * 1000, de.z() * 1000);
    EXPECT_NEAR(e.yaw, t.yaw, 0.15 * kDeg) << what;
    EXPECT_NEAR(e.pitch, t.pitch, 0.15 * kDeg) << what;
    EXPECT_NEAR(e.roll, t.roll, 0.15 * kDeg) << what;
    EXPECT_NEAR(de.x(), 0.0, 0.01) << what;
    EXPECT_NEAR(de.y(), 0.0, 0.01) << what;
  }

  // The plane against the truth: within 1.5 deg and 3 % of d. Its own sigma
  // (0.28 deg, 7.5 mm here) takes the odometry between the two frames as
  // exact; the drive's 0.002 rad of rotation noise per frame over the ~40
  // frames between them is as large again, so the sigma is not the limit.
  void ExpectGround(const CalibrationBundle& b, const CalibGroundResult& g, const std::string& what) {
    const double angle = NormalAngle(b.ground, TrueGround()) / kDeg;
    const double dd = b.ground.distance - TrueGround().distance;
    std::printf("%s: normal %.3f deg off (sigma %.3f), d %+.1f mm off (sigma %.1f)\n", what.c_str(), angle,
                g.estimate.normal_sigma_deg, dd * 1000, g.estimate.distance_sigma_m * 1000);
    EXPECT_LT(angle, 1.5) << what;
    EXPECT_LT(std::abs(dd), 0.03 * TrueGround().distance) << what;
  }

  static org::testing::TestDir* dir_;
  static nlohmann::json* truth_;
  static CameraModel* camera_;
  static std::vector<TargetView>* views_;
};

org::testing::TestDir* CalibrationOrder::dir_ = nullptr;
nlohmann::json* CalibrationOrder::truth_ = nullptr;
CameraModel* CalibrationOrder::camera_ = nullptr;
std::vector<TargetView>* CalibrationOrder::views_ = nullptr;

TEST_F(CalibrationOrder, GroundFirstAsThePaperDoes) {
  const fs::path b = FreshBundle("ground_first");
  // Pairs with poses need T_base_camera (or a height to fit without them).
  EXPECT_THAT(ErrorOf([&] { Ground(b, true, std::nullopt); }),
              AllOf(HasSubstr("T_base_camera"), HasSubstr("org calib odom-camera"), HasSubstr("--camera-height")));
  Ground(b, false, TapeHeight());
  CalibrationBundle bundle = CalibrationBundle::ReadPartial(b);
  EXPECT_FALSE(bundle.has_extrinsics);
  ASSERT_TRUE(bundle.has_ground);
  std::printf("ground from pairs without poses: normal %.3f deg off\n", NormalAngle(bundle.ground, TrueGround()) / kDeg);
  EXPECT_LT(NormalAngle(bundle.ground, TrueGround()), 1.0 * kDeg);
  EXPECT_DOUBLE_EQ(bundle.ground.distance, TapeHeight());

  const CalibOdomCameraResult oc = OdomCamera(b, std::nullopt);
  EXPECT_THAT(oc.height_source, HasSubstr("not measured"));
  ASSERT_TRUE(oc.cross_check.has_value());
  bundle = CalibrationBundle::Read(b);
  ExpectMount(bundle, "ground first, then odom-camera");
  EXPECT_NEAR(bundle.base_from_camera.translation.z(), TapeHeight(), 1e-9);
  EXPECT_TRUE(bundle.odometry.has_value());

  // Now the pairs' poses can be used: d is measured.
  const CalibGroundResult g = Ground(b, true, std::nullopt);
  EXPECT_TRUE(g.estimate.distance_from_motion);
  bundle = CalibrationBundle::Read(b);
  ExpectGround(bundle, g, "ground with poses");
  const std::string shown = RunCalibShowImpl(b);
  std::printf("%s", shown.c_str());
  EXPECT_THAT(shown, HasSubstr("org calib intrinsics"));
  EXPECT_THAT(shown, HasSubstr("calib odom-camera"));
  EXPECT_THAT(shown, HasSubstr("calib ground"));
  EXPECT_THAT(shown, HasSubstr("not measured"));  // T_base_camera's z is still the tape's
}

TEST_F(CalibrationOrder, OdomCameraFirst) {
  const fs::path b = FreshBundle("odom_camera_first");
  // Without a height, odom-camera names what it misses and what writes it.
  EXPECT_THAT(ErrorOf([&] { OdomCamera(b, std::nullopt); }),
              AllOf(HasSubstr("ground"), HasSubstr("--camera-height"), HasSubstr("org calib ground")));
  OdomCamera(b, TapeHeight());
  CalibrationBundle bundle = CalibrationBundle::Read(b);
  ExpectMount(bundle, "odom-camera first");
  EXPECT_NEAR(bundle.ground.distance, TapeHeight(), 1e-9);  // derived from T_base_camera
  EXPECT_THAT(RunCalibShowImpl(b), HasSubstr("derived from T_base_camera"));

  const CalibGroundResult g = Ground(b, true, std::nullopt);
  EXPECT_TRUE(g.estimate.distance_from_motion);
  ASSERT_TRUE(g.cross_check.has_value());
  ExpectGround(CalibrationBundle::Read(b), g, "ground after odom-camera");
  const CalibOdomCameraResult oc = OdomCamera(b, std::nullopt);
  EXPECT_THAT(oc.height_source, HasSubstr("measured by org calib ground"));
  bundle = CalibrationBundle::Read(b);
  ExpectMount(bundle, "odom-camera, ground, odom-camera");
  EXPECT_NEAR(bundle.base_from_camera.translation.z(), TrueRig().translation.z(), 0.03 * TrueRig().translation.z());
  EXPECT_NEAR(bundle.base_from_camera.translation.z(), bundle.ground.distance, 1e-9);
  const std::string shown = RunCalibShowImpl(b);
  std::printf("%s", shown.c_str());
  EXPECT_THAT(shown, HasSubstr("measured by org calib ground"));
  EXPECT_THAT(shown, Not(HasSubstr("missing -")));
}

}  // namespace
}  // namespace org::calib
