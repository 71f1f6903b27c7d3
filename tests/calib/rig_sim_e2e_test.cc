// End to end on rendered recordings (sim/calibration_recordings.h): the
// ground plane from `sim ground-pairs` and T_base_camera from a rendered
// `sim calib-odom` drive with real AprilGrid detection, against the
// renderer's ground_truth.json.

#include <cstdlib>
#include <random>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "calib/aprilgrid_detector.h"
#include "calib/rig_calibration.h"
#include "capture/dataset/calibration_target.h"
#include "capture/dataset/sequence.h"
#include "core/atomic_file.h"
#include "core/calibration_bundle.h"
#include "sim/calibration_recordings.h"
#include "tests/support/test_dir.h"

namespace org::calib {
namespace {

constexpr double kDeg = M_PI / 180.0;

Rigid3 RigidFromJson(const nlohmann::json& j) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 9; ++i) r(i / 3, i % 3) = j.at("rotation").at(i).get<double>();
  const auto& t = j.at("translation");
  return Rigid3(r, Eigen::Vector3d(t.at(0).get<double>(), t.at(1).get<double>(), t.at(2).get<double>()));
}

TEST(RigSimE2E, GroundPlaneFromRenderedPairs) {
  org::testing::TestDir dir;
  sim::SimGroundPairsOptions so;
  so.out = dir.path();
  so.points = 8;
  so.pixel_noise = 0.5;
  sim::SimulateGroundPairs(so);
  const nlohmann::json truth = nlohmann::json::parse(ReadTextFile(dir / "ground_truth.json"));
  GroundPlane true_plane;
  for (int i = 0; i < 3; ++i) true_plane.normal(i) = truth.at("ground").at("normal").at(i).get<double>();
  true_plane.distance = truth.at("ground").at("distance").get<double>();

  CalibGroundOptions o;
  o.pairs = dir / "ground_pairs.yaml";
  o.calibration = dir / "calibration.yaml";
  o.quiet = true;
  const CalibGroundResult r = RunCalibGroundImpl(o);
  const CalibrationBundle b = CalibrationBundle::Read(dir / "calibration.yaml");
  const double angle_deg = NormalAngle(b.ground, true_plane) / kDeg;
  std::printf("sim ground-pairs: normal off by %.4f deg, d %.4f vs %.4f m, rms %.3f px\n", angle_deg,
              b.ground.distance, true_plane.distance, r.estimate.rms_px);
  EXPECT_LT(angle_deg, 0.3);
  EXPECT_NEAR(b.ground.distance, true_plane.distance, 0.01 * true_plane.distance);
  EXPECT_TRUE(std::filesystem::exists(dir / "ground_report" / "ground_pairs.png"));
}

// One rendered `sim calib-odom` recording with the defaults (640 x 480,
// 240 frames: swings facing the board, two whole spins in place, then arcs;
// anti-aliased edges; wheel angles with slip and per-frame rotation noise)
// calibrated by `calib odom-camera` with real AprilGrid detection.
struct RenderedDriveResult {
  Rigid3 truth, estimate;
  nlohmann::json true_wheels;
  CalibrationBundle bundle;
  OdomCameraRefinementResult refined;
  std::string summary;
};

RenderedDriveResult CalibrateRenderedDrive(const org::testing::TestDir& dir, const std::string& name,
                                           uint64_t noise_seed) {
  AprilgridParams grid;
  grid.tag_cols = 4;
  grid.tag_rows = 3;
  grid.tag_size = 0.2;
  grid.tag_spacing = 0.3;
  CalibrationTarget::Aprilgrid(grid).Write(dir / "target.yaml");
  sim::SimCalibOdomOptions so;
  so.target = dir / "target.yaml";
  so.out = dir / name;
  so.seed = 1;  // the rig
  so.noise_seed = noise_seed;
  so.progress.quiet = true;
  sim::SimulateCalibOdom(so);
  const nlohmann::json truth = nlohmann::json::parse(ReadTextFile(dir / name / "ground_truth.json"));

  CalibOdomCameraOptions o;
  o.sequence = dir / name;
  o.calibration = dir / name / "calibration.yaml";
  o.target = dir / "target.yaml";
  o.quiet = true;
  const CalibOdomCameraResult r = RunCalibOdomCameraImpl(o);
  // The spins pin the wheel base (no warning); a demand of 0.1 % is warned
  // of, and a dry run writes nothing.
  EXPECT_EQ(r.summary.find("pins the wheel base only"), std::string::npos) << r.summary;
  const std::string written = ReadTextFile(o.calibration);
  CalibOdomCameraOptions demanding = o;
  demanding.max_wheel_base_sigma = 0.001;
  demanding.dry_run = true;
  const CalibOdomCameraResult warned = RunCalibOdomCameraImpl(demanding);
  EXPECT_NE(warned.summary.find("pins the wheel base only"), std::string::npos) << warned.summary;
  EXPECT_EQ(ReadTextFile(o.calibration), written);
  RenderedDriveResult out;
  out.truth = RigidFromJson(truth.at("T_base_camera"));
  out.true_wheels = truth.at("wheels");
  out.bundle = CalibrationBundle::Read(o.calibration);
  out.estimate = out.bundle.base_from_camera;
  out.refined = r.refined;
  out.summary = r.summary;
  return out;
}

// Two recordings of one rig (the sim's seed 1; noise seeds 0 and 2), each
// rendered in ~55 s on two cores. Measured 2026-12-14: yaw -0.020 / -0.031
// deg, pitch and roll within 0.001 deg, x -0.8 / -0.9 mm, y -0.5 / -0.1 mm,
// wheel base -0.22 / -0.17 % (sigma 0.31 %). Before the anti-aliasing and
// the spins, the aliased corners (0.41 px RMS, the same in every recording)
// put the yaw 0.18 deg off, and the board-only drive pinned the wheel base
// to 1.2 % (1 sigma) only.
TEST(RigSimE2E, OdomCameraFromRenderedDrives) {
  org::testing::TestDir dir;
  const RenderedDriveResult runs[2] = {CalibrateRenderedDrive(dir, "drive_a", 0),
                                       CalibrateRenderedDrive(dir, "drive_b", 2)};
  for (const RenderedDriveResult& r : runs) {
    std::printf("%s", r.summary.c_str());
    const MountAngles est = MountAnglesOf(r.estimate.RotationMatrix());
    const MountAngles tru = MountAnglesOf(r.truth.RotationMatrix());
    const nlohmann::json& w = r.true_wheels;
    ASSERT_TRUE(r.bundle.odometry.has_value());
    const WheelOdometryParams& e = *r.bundle.odometry;
    std::printf("sim calib-odom: yaw %+.3f pitch %+.3f roll %+.3f deg off, x %+.1f y %+.1f mm off, "
                "wheels %+.2f %+.2f %+.2f %%\n",
                (est.yaw - tru.yaw) / kDeg, (est.pitch - tru.pitch) / kDeg, (est.roll - tru.roll) / kDeg,
                (r.estimate.translation.x() - r.truth.translation.x()) * 1000,
                (r.estimate.translation.y() - r.truth.translation.y()) * 1000,
                100 * (e.wheel_radius_left / w.at("wheel_radius_left").get<double>() - 1),
                100 * (e.wheel_radius_right / w.at("wheel_radius_right").get<double>() - 1),
                100 * (e.wheel_base / w.at("wheel_base").get<double>() - 1));
    EXPECT_NEAR(est.yaw / kDeg, tru.yaw / kDeg, 0.1);
    EXPECT_NEAR(est.pitch / kDeg, tru.pitch / kDeg, 0.1);
    EXPECT_NEAR(est.roll / kDeg, tru.roll / kDeg, 0.1);
    EXPECT_NEAR(r.estimate.translation.x(), r.truth.translation.x(), 0.005);
    EXPECT_NEAR(r.estimate.translation.y(), r.truth.translation.y(), 0.005);
    // The height is not observable: it stays the bundle's ground.distance (the true height here).
    EXPECT_NEAR(r.estimate.translation.z(), r.truth.translation.z(), 1e-9);
    EXPECT_NE(r.summary.find("not observable"), std::string::npos);
    // The recording has wheel angles: the wheel parameters within 0.5 %.
    EXPECT_NEAR(e.wheel_radius_left, w.at("wheel_radius_left").get<double>(), 0.005 * w.at("wheel_radius_left").get<double>());
    EXPECT_NEAR(e.wheel_radius_right, w.at("wheel_radius_right").get<double>(),
                0.005 * w.at("wheel_radius_right").get<double>());
    EXPECT_NEAR(e.wheel_base, w.at("wheel_base").get<double>(), 0.005 * w.at("wheel_base").get<double>());
    ASSERT_TRUE(r.refined.covariance_ok);
  }
  // Two recordings of the same rig (other odometry and sensor noise): the
  // same answer within 3 sigma of the difference.
  const OdomCameraRefinementResult& a = runs[0].refined;
  const OdomCameraRefinementResult& b = runs[1].refined;
  auto agree = [](const char* what, double va, double vb, double sa, double sb) {
    const double s = std::sqrt(sa * sa + sb * sb);
    std::printf("two recordings: %s differ by %.4f, %.1f sigma\n", what, va - vb, std::abs(va - vb) / s);
    EXPECT_LT(std::abs(va - vb), 3 * s) << what;
  };
  agree("yaw (deg)", a.angles.yaw / kDeg, b.angles.yaw / kDeg, a.sigma_angles_deg(0), b.sigma_angles_deg(0));
  agree("pitch (deg)", a.angles.pitch / kDeg, b.angles.pitch / kDeg, a.sigma_angles_deg(1), b.sigma_angles_deg(1));
  agree("roll (deg)", a.angles.roll / kDeg, b.angles.roll / kDeg, a.sigma_angles_deg(2), b.sigma_angles_deg(2));
  agree("x (m)", a.base_from_camera.translation.x(), b.base_from_camera.translation.x(), a.sigma_xy_m(0), b.sigma_xy_m(0));
  agree("y (m)", a.base_from_camera.translation.y(), b.base_from_camera.translation.y(), a.sigma_xy_m(1), b.sigma_xy_m(1));
  ASSERT_TRUE(a.wheels && b.wheels);
  agree("wheel base (m)", a.wheels->wheel_base, b.wheels->wheel_base, a.sigma_wheels_m(2), b.sigma_wheels_m(2));
}

// Diagnostic (not run by default): on an existing `org sim calib-odom`
// recording (ORG_RIG_DRIVE=dir, target.yaml inside), replaces the detected
// corners by the true ones plus N(0, ORG_RIG_PIXEL_NOISE) and calibrates,
// which separates the corner detector's error from the drive's geometry and
// the odometry noise.
TEST(RigSimE2E, DISABLED_ProjectedCornersOnARecordedDrive) {
  const char* env = std::getenv("ORG_RIG_DRIVE");
  if (env == nullptr) GTEST_SKIP() << "set ORG_RIG_DRIVE";
  const std::filesystem::path drive(env);
  const double noise = std::getenv("ORG_RIG_PIXEL_NOISE") ? std::atof(std::getenv("ORG_RIG_PIXEL_NOISE")) : 0.0;
  const nlohmann::json truth = nlohmann::json::parse(ReadTextFile(drive / "ground_truth.json"));
  const Rigid3 true_x = RigidFromJson(truth.at("T_base_camera"));
  const Rigid3 odom_from_target = RigidFromJson(truth.at("T_odom_target"));
  const CalibrationTarget target = CalibrationTarget::Read(drive / "target.yaml");
  const CalibrationBundle nominal = CalibrationBundle::Read(drive / "calibration.yaml");
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gauss(0.0, 1.0);
  TargetViewSource source = [&](size_t i, const Sequence&) {
    const auto& p = truth.at("poses").at(i);
    const Rigid3 base = PlanarPose(p.at(2).get<double>(), p.at(3).get<double>(), p.at(4).get<double>());
    const Rigid3 cam_from_target = true_x.Inverse() * base.Inverse() * odom_from_target;
    TargetView view;
    view.image_width = nominal.camera.width;
    view.image_height = nominal.camera.height;
    for (size_t k = 0; k < target.points.size(); ++k) {
      const Eigen::Vector2d px = nominal.camera.Project(cam_from_target * target.points[k]) +
                                 noise * Eigen::Vector2d(gauss(rng), gauss(rng));
      view.corners.push_back({static_cast<int>(k), target.points[k], px});
    }
    return view;
  };
  org::testing::TestDir dir;
  nominal.Write(dir / "calibration.yaml");
  CalibOdomCameraOptions o;
  o.sequence = drive;
  o.calibration = dir / "calibration.yaml";
  o.target = drive / "target.yaml";
  o.quiet = true;
  o.refine.wheel_rotation_in_wheel_units = std::getenv("ORG_RIG_WHEEL_UNITS") != nullptr;
  const CalibOdomCameraResult r = RunCalibOdomCameraImpl(o, source);
  std::printf("%s", r.summary.c_str());
  const MountAngles est = MountAnglesOf(r.refined.base_from_camera.RotationMatrix());
  const MountAngles tru = MountAnglesOf(true_x.RotationMatrix());
  const nlohmann::json& w = truth.at("wheels");
  std::printf("projected corners (noise %.2f px): yaw %+.3f pitch %+.3f roll %+.3f deg, x %+.1f y %+.1f mm, "
              "wheels %+.2f %+.2f %+.2f %%\n",
              noise, (est.yaw - tru.yaw) / kDeg, (est.pitch - tru.pitch) / kDeg, (est.roll - tru.roll) / kDeg,
              (r.refined.base_from_camera.translation.x() - true_x.translation.x()) * 1000,
              (r.refined.base_from_camera.translation.y() - true_x.translation.y()) * 1000,
              r.refined.wheels ? 100 * (r.refined.wheels->wheel_radius_left / w.at("wheel_radius_left").get<double>() - 1) : 0.0,
              r.refined.wheels ? 100 * (r.refined.wheels->wheel_radius_right / w.at("wheel_radius_right").get<double>() - 1) : 0.0,
              r.refined.wheels ? 100 * (r.refined.wheels->wheel_base / w.at("wheel_base").get<double>() - 1) : 0.0);
}

// Diagnostic (not run by default): on an existing `org sim calib-odom`
// recording (ORG_RIG_DRIVE=dir), the AprilGrid detector's corners against
// the true projections: overall mean and RMS of the error, and the mean
// horizontal error against the frame's yaw rate (a bias that follows the
// turns would bias the extrinsic yaw).
TEST(RigSimE2E, DISABLED_DetectedCornersAgainstTruth) {
  const char* env = std::getenv("ORG_RIG_DRIVE");
  if (env == nullptr) GTEST_SKIP() << "set ORG_RIG_DRIVE";
  const std::filesystem::path drive(env);
  const nlohmann::json truth = nlohmann::json::parse(ReadTextFile(drive / "ground_truth.json"));
  const Rigid3 true_x = RigidFromJson(truth.at("T_base_camera"));
  const Rigid3 odom_from_target = RigidFromJson(truth.at("T_odom_target"));
  const CalibrationTarget target = CalibrationTarget::Read(drive / "target.yaml");
  const CalibrationBundle nominal = CalibrationBundle::Read(drive / "calibration.yaml");
  const DatasetSelection sel = ResolveDatasetPath(drive);
  ASSERT_EQ(sel.sequences.size(), 1u);
  const Sequence seq = Sequence::Open(sel.root, sel.sequences[0]);
  AprilgridDetector detector(target);
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double sq = 0;
  size_t n = 0;
  for (size_t i = 0; i < seq.size(); ++i) {
    const auto& p = truth.at("poses").at(i);
    const Rigid3 base = PlanarPose(p.at(2).get<double>(), p.at(3).get<double>(), p.at(4).get<double>());
    const Rigid3 cam_from_target = true_x.Inverse() * base.Inverse() * odom_from_target;
    const TargetView view = detector.Detect(seq.ReadImage(i), seq.frames()[i].name).view;
    Eigen::Vector2d fsum = Eigen::Vector2d::Zero();
    for (const CornerObservation& c : view.corners) {
      const Eigen::Vector2d e = c.pixel - nominal.camera.Project(cam_from_target * c.p_in_target);
      fsum += e;
      sq += e.squaredNorm();
    }
    sum += fsum;
    n += view.corners.size();
    const double yaw_rate = i + 1 < seq.size() ? truth.at("poses").at(i + 1).at(4).get<double>() - p.at(4).get<double>() : 0;
    std::printf("frame %3zu: %2zu corners, mean error %+.3f %+.3f px, yaw step %+.4f rad\n", i, view.corners.size(),
                view.corners.empty() ? 0.0 : fsum.x() / view.corners.size(),
                view.corners.empty() ? 0.0 : fsum.y() / view.corners.size(), yaw_rate);
  }
  ASSERT_GT(n, 0u);
  std::printf("all frames: %zu corners, mean error %+.4f %+.4f px, rms %.4f px\n", n, sum.x() / n, sum.y() / n,
              std::sqrt(sq / n));
}

}  // namespace
}  // namespace org::calib
