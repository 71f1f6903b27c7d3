#pragma once

// Synthetic rig data for the odometry-camera and ground tests, generated in
// process (no renderer): a differential-drive robot weaving in front of a
// wall target, wheel-encoder noise, corner pixels projected with core's
// CameraModel plus Gaussian noise; and floor point pairs seen from two poses.

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "calib/ground_from_pairs.h"
#include "calib/motion_pairs.h"
#include "calib/planar_hand_eye.h"
#include "calib/target_view_pose.h"
#include "calib/wheel_odometry.h"
#include "core/calibration_bundle.h"
#include "core/camera_model.h"
#include "core/ground_homography.h"

namespace org::calib::testing {

inline constexpr double kDeg = M_PI / 180.0;

inline CameraModel SyntheticCamera() {
  CameraModel c;
  c.type = CameraModelType::kPinholeRadtan;
  c.width = 640;
  c.height = 480;
  c.fx = 500;
  c.fy = 500;
  c.cx = 319.5;
  c.cy = 239.5;
  c.distortion = {-0.08, 0.015, 0.0008, -0.0004, 0.0};
  return c;
}

// A camera like ORG's (1920 x 1080, Xue et al.'s intrinsics rounded).
inline CameraModel OrgLikeCamera() {
  CameraModel c;
  c.type = CameraModelType::kPinholeRadtan;
  c.width = 1920;
  c.height = 1080;
  c.fx = 1415;
  c.fy = 1416;
  c.cx = 986.5;
  c.cy = 543.2;
  c.distortion = {-0.05, 0.01, 0.0, 0.0, 0.0};
  return c;
}

struct SyntheticRig {
  CameraModel camera = SyntheticCamera();
  MountAngles angles{2.0 * kDeg, 12.0 * kDeg, -1.5 * kDeg};
  Eigen::Vector3d translation = Eigen::Vector3d(0.12, -0.03, 0.55);
  WheelOdometryParams true_wheels{0.0355, 0.0349, 0.232};
  Rigid3 BaseFromCamera() const { return Rigid3(BaseFromCameraRotation(angles), translation); }
};

// The bundle a user has before `org calib odom-camera`: the rig's camera, a
// nominal mount (level, 0.5 m above the base) and the floor it implies, with
// an empty document for the caller's own keys.
inline CalibrationBundle NominalRigBundle(const SyntheticRig& rig) {
  CalibrationBundle bundle;
  bundle.camera = rig.camera;
  bundle.base_from_camera = Rigid3(BaseFromCameraRotation({}), Eigen::Vector3d(0, 0, 0.5));
  bundle.ground = GroundPlaneFromExtrinsics(bundle.base_from_camera);
  bundle.document = YAML::Node(YAML::NodeType::Map);
  return bundle;
}

struct DriveOptions {
  int frames = 300;
  double dt = 0.1;
  uint64_t seed = 1;
  double pixel_noise = 0.3;           // px (Gaussian)
  double wheel_noise_rel = 0.01;      // relative noise of each wheel increment
  double wheel_noise_abs = 0.002;     // rad per step
  bool straight_only = false;         // drive back and forth without turning
  double turn_scale = 1.0;            // scales the turning rate (1: heading swings of about +-25 deg)
  bool record_wheels = false;         // fill RigFrame::wheel_angles
  // Wheel parameters the odometry file was computed with (nominal); by
  // default the true ones (only noise, no calibration error).
  std::optional<WheelOdometryParams> odometry_wheels;
};

struct SyntheticDrive {
  std::vector<RigFrame> frames;
  std::vector<Rigid3> true_odom_from_base;
  Rigid3 odom_from_target;
};

// Target: 11 x 8 corners, 9 cm apart, on a wall 2.2 m ahead, centred at 0.45 m.
inline std::vector<Eigen::Vector3d> TargetPoints() {
  std::vector<Eigen::Vector3d> p;
  for (int r = 0; r < 8; ++r) {
    for (int c = 0; c < 11; ++c) p.emplace_back(c * 0.09, r * 0.09, 0.0);
  }
  return p;
}

inline Rigid3 WallTarget() {
  Eigen::Matrix3d r;
  // Target x -> odom -y, target y -> odom -z, target z -> odom +x.
  r.col(0) = Eigen::Vector3d(0, -1, 0);
  r.col(1) = Eigen::Vector3d(0, 0, -1);
  r.col(2) = Eigen::Vector3d(1, 0, 0);
  return Rigid3(r, Eigen::Vector3d(2.2, 0.45, 0.45 + 0.315));
}

inline SyntheticDrive SimulateDrive(const SyntheticRig& rig, const DriveOptions& o) {
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  SyntheticDrive out;
  out.odom_from_target = WallTarget();
  const WheelOdometryParams tw = rig.true_wheels;
  const WheelOdometryParams ow = o.odometry_wheels.value_or(tw);
  const Rigid3 X = rig.BaseFromCamera();
  const std::vector<Eigen::Vector3d> points = TargetPoints();
  Rigid3 truth;          // odom_from_base
  Rigid3 odom;           // as the odometry reports it
  Eigen::Vector2d wheel_angles = Eigen::Vector2d::Zero();
  const double phase = 0.3 * static_cast<double>(o.seed % 7);
  for (int k = 0; k < o.frames; ++k) {
    if (k > 0) {
      const double t = k * o.dt + phase;
      const double v = 0.2 * std::sin(2 * M_PI * t / 11.0);
      const double w = o.straight_only ? 0.0
                                       : o.turn_scale * (0.38 * std::sin(2 * M_PI * t / 6.7) + 0.1 * std::sin(2 * M_PI * t / 2.3));
      const double dl = (v - w * tw.wheel_base / 2) * o.dt / tw.wheel_radius_left;
      const double dr = (v + w * tw.wheel_base / 2) * o.dt / tw.wheel_radius_right;
      truth = truth * IntegrateDiffDrive(tw, {Eigen::Vector2d(dl, dr)});
      const double ml = dl * (1 + o.wheel_noise_rel * gauss(rng)) + o.wheel_noise_abs * gauss(rng);
      const double mr = dr * (1 + o.wheel_noise_rel * gauss(rng)) + o.wheel_noise_abs * gauss(rng);
      wheel_angles += Eigen::Vector2d(ml, mr);
      odom = odom * IntegrateDiffDrive(ow, {Eigen::Vector2d(ml, mr)});
    }
    RigFrame f;
    f.name = "frame " + std::to_string(k + 1);
    f.odom_from_base = odom;
    if (o.record_wheels) f.wheel_angles = wheel_angles;
    const Rigid3 cam_from_target = X.Inverse() * truth.Inverse() * out.odom_from_target;
    f.view.name = f.name;
    f.view.image_width = rig.camera.width;
    f.view.image_height = rig.camera.height;
    for (size_t id = 0; id < points.size(); ++id) {
      const Eigen::Vector3d pc = cam_from_target * points[id];
      if (pc.z() < 0.1) continue;
      Eigen::Vector2d px = rig.camera.Project(pc);
      if (px.x() < 2 || px.y() < 2 || px.x() > rig.camera.width - 3 || px.y() > rig.camera.height - 3) continue;
      px += o.pixel_noise * Eigen::Vector2d(gauss(rng), gauss(rng));
      f.view.corners.push_back({static_cast<int>(id), points[id], px});
    }
    if (f.view.corners.size() >= 12) {
      f.cam_from_target = EstimateCameraFromTarget(rig.camera, f.view);
      if (f.cam_from_target) f.pnp_rms_px = ViewReprojectionRms(rig.camera, f.view, *f.cam_from_target);
    } else {
      f.view.corners.clear();
    }
    out.frames.push_back(std::move(f));
    out.true_odom_from_base.push_back(truth);
  }
  return out;
}

// Floor pairs: camera at base poses a and b; points on a grid of image a's
// lower half that land inside image b; uniform noise of +-noise px.
struct SyntheticGround {
  GroundFromPairsInput input;
  GroundPlane truth;
  Rigid3 odom_from_base_a, odom_from_base_b;
};

inline SyntheticGround MakeGroundPairs(const SyntheticRig& rig, const Rigid3& odom_from_base_a,
                                       const Rigid3& odom_from_base_b, int num_pairs, double noise_px,
                                       uint64_t seed = 3) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  SyntheticGround g;
  g.truth = GroundPlaneFromExtrinsics(rig.BaseFromCamera());
  g.odom_from_base_a = odom_from_base_a;
  g.odom_from_base_b = odom_from_base_b;
  const Rigid3 b_from_a = RelativeCameraMotion(odom_from_base_a, odom_from_base_b, rig.BaseFromCamera());
  g.input.camera = rig.camera;
  g.input.cam_b_from_cam_a = b_from_a;
  // A spread of pixels in the lower part of image a: a wide quadrilateral
  // first (so that any 4 pairs are in general position), then random ones.
  // (Laid out for 640 x 480 and scaled to the camera's size.)
  std::vector<Eigen::Vector2d> grid = {{90, 190}, {550, 195}, {570, 440}, {60, 445}};
  std::uniform_real_distribution<double> u_dist(60, 580), v_dist(180, 450);
  const int candidates = std::max(40, 3 * num_pairs);  // 40 keeps the small cases' random streams
  for (int i = 0; i < candidates; ++i) grid.emplace_back(u_dist(rng), v_dist(rng));
  for (Eigen::Vector2d& p : grid) p = p.cwiseProduct(Eigen::Vector2d(rig.camera.width / 640.0, rig.camera.height / 480.0));
  for (const Eigen::Vector2d& pa : grid) {
    if (static_cast<int>(g.input.pairs.size()) >= num_pairs) break;
    const auto X = g.truth.IntersectRay(rig.camera.Unproject(pa));
    if (!X) continue;
    const Eigen::Vector3d Xb = b_from_a * *X;
    if (Xb.z() < 0.1) continue;
    const Eigen::Vector2d pb = rig.camera.Project(Xb);
    if (pb.x() < 0 || pb.y() < 0 || pb.x() > rig.camera.width - 1 || pb.y() > rig.camera.height - 1) continue;
    GroundPointPair pair;
    pair.pixel_a = pa + noise_px * Eigen::Vector2d(uni(rng), uni(rng));
    pair.pixel_b = pb + noise_px * Eigen::Vector2d(uni(rng), uni(rng));
    g.input.pairs.push_back(pair);
  }
  return g;
}

}  // namespace org::calib::testing
