#include "sim/calibration_recordings.h"

#include <chrono>
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "capture/dataset/calibration_target.h"
#include "capture/dataset/ground_pairs.h"
#include "capture/dataset/sequence.h"
#include "capture/dataset/wheel_angles.h"
#include "core/atomic_file.h"
#include "core/calibration_bundle.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/yaml_fields.h"
#include "sim/board_pattern.h"
#include "sim/renderer.h"
#include "sim/rig.h"
#include "sim/scene_generator.h"
#include "sim/sim_sequence.h"
#include "sim/trajectory.h"

namespace org::sim {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

json RigidJson(const Rigid3& t) {
  const Eigen::Matrix3d r = t.RotationMatrix();
  json rot = json::array();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) rot.push_back(r(i, j));
  return {{"rotation", rot}, {"translation", {t.translation.x(), t.translation.y(), t.translation.z()}}};
}

json CameraJson(const CameraModel& c) {
  return {{"model", CameraModelTypeToString(c.type)}, {"width", c.width}, {"height", c.height}, {"fx", c.fx},
          {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy}, {"distortion", c.distortion}};
}

std::string DistortionOfModel(const std::string& model) {
  if (model == "pinhole-radtan") return "radtan";
  if (model == "pinhole-equidistant") return "equidistant";
  throw UsageError("--model must be pinhole-radtan or pinhole-equidistant, got '" + model + "'");
}

bool CheckCommon(int width, int height, double hfov, const std::string& distortion, std::string* why) {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (width < 32 || height < 32 || width > 8192 || height > 8192) return fail("image size must be 32..8192 px");
  if (!(hfov > 20 && hfov < 140)) return fail("hfov must be in (20, 140) deg");
  if (distortion != "none" && distortion != "radtan" && distortion != "equidistant")
    return fail("distortion must be none, radtan or equidistant");
  return true;
}

// A camera pose looking at the board from a random direction, with every
// target point inside the image (margin 8 px); nullopt after many tries.
// corner 0..3 aims the board at an image corner (x right if bit 0, y down if
// bit 1), as far out as it fits; -1 anywhere near the centre.
std::optional<Rigid3> RandomBoardView(const CalibrationTarget& target, const CameraModel& camera, int corner,
                                      SimRng& rng) {
  const TargetRect extent = target.Extent();
  const Eigen::Vector3d centre(0.5 * (extent.min.x() + extent.max.x()), 0.5 * (extent.min.y() + extent.max.y()), 0);
  const double size = std::max(extent.max.x() - extent.min.x(), extent.max.y() - extent.min.y());
  for (int attempt = 0; attempt < 400; ++attempt) {
    const double frac = corner < 0 ? rng.Uniform(0.35, 0.7) : rng.Uniform(0.3, 0.45);
    const double dist = camera.fx * size / (frac * camera.width);
    const double tilt = rng.Uniform(0.0, 40.0) * kDeg, azimuth = rng.Uniform(-kPi, kPi);
    const Eigen::Vector3d dir(std::sin(tilt) * std::cos(azimuth), std::sin(tilt) * std::sin(azimuth), std::cos(tilt));
    const Eigen::Vector3d pos = centre + dist * dir;
    const Eigen::Vector3d look = centre + Eigen::Vector3d(rng.Uniform(-0.25, 0.25) * size, rng.Uniform(-0.25, 0.25) * size, 0);
    const Eigen::Vector3d z = (look - pos).normalized();
    Eigen::Vector3d y = -Eigen::Vector3d::UnitY();  // image down = target -y
    y = (y - y.dot(z) * z).normalized();
    Eigen::Vector3d x = y.cross(z);
    const double roll = rng.Uniform(-30.0, 30.0) * kDeg;
    const Eigen::Vector3d xr = std::cos(roll) * x + std::sin(roll) * y;
    const Eigen::Vector3d yr = -std::sin(roll) * x + std::cos(roll) * y;
    Eigen::Matrix3d r;
    r.col(0) = xr;
    r.col(1) = yr;
    r.col(2) = z;
    // Turn the camera so that the board lands there (the distortion must be
    // observed out to the image corners).
    Eigen::Vector2d aim(camera.cx, camera.cy);
    if (corner < 0) {
      aim += Eigen::Vector2d(rng.Uniform(-0.3, 0.3) * 0.5 * camera.width, rng.Uniform(-0.3, 0.3) * 0.5 * camera.height);
    } else {
      const double reach = 0.85 - 0.6 * attempt / 400.0;
      aim += Eigen::Vector2d(((corner & 1) ? 1 : -1) * reach * 0.5 * camera.width,
                             ((corner & 2) ? 1 : -1) * reach * 0.5 * camera.height);
    }
    const Eigen::Vector3d d = camera.Unproject(aim).normalized();
    // q: the camera's new frame from the old one, q * d = z (the board's
    // direction z in the old frame is seen along d in the new one).
    const Eigen::Matrix3d q = Eigen::Quaterniond::FromTwoVectors(d, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    r = r * q;
    const Rigid3 target_from_camera(r, pos);
    const Rigid3 camera_from_target = target_from_camera.Inverse();
    bool inside = true;
    for (const Eigen::Vector3d& p : target.points) {
      const Eigen::Vector3d pc = camera_from_target * p;
      if (pc.z() < 0.05) inside = false;
      if (!inside) break;
      const Eigen::Vector2d uv = camera.Project(pc);
      inside = uv.x() >= 8 && uv.y() >= 8 && uv.x() <= camera.width - 9 && uv.y() <= camera.height - 9;
      if (!inside) break;
    }
    if (inside) return target_from_camera;
  }
  return std::nullopt;
}

double BoardMargin(const CalibrationTarget& target) {
  if (target.type == TargetType::kAprilgrid) {
    return std::max(0.02, target.aprilgrid.tag_spacing * target.aprilgrid.tag_size);
  }
  return 0.5 * std::max(target.checkerboard.row_spacing, target.checkerboard.col_spacing);
}


// Every target point in front of the camera and inside the image.
bool WholeTargetInView(const CalibrationTarget& target, const CameraModel& camera, const Rigid3& cam_from_target) {
  for (const Eigen::Vector3d& p : target.points) {
    const Eigen::Vector3d pc = cam_from_target * p;
    if (pc.z() < 0.05) return false;
    const Eigen::Vector2d uv = camera.Project(pc);
    if (!(uv.x() >= 0 && uv.y() >= 0 && uv.x() <= camera.width - 1 && uv.y() <= camera.height - 1)) return false;
  }
  return true;
}

// Where the calib-odom drive keeps the board: the nominal base-to-board
// distance (the board spans ~40% of the image width there), how far the
// heading may swing off the board's bearing, and the height of the board's
// centre. The drive ranges over [0.85, 1.15] x distance.
struct BoardDrive {
  double distance = 2.0;
  double max_heading_offset = 0.2;  // rad
  double board_centre_height = 0.5;
};

BoardDrive PlanBoardDrive(const CameraModel& camera, const BoardPattern& pattern, double cam_h, double forward,
                          double* pitch) {
  const double board_w = pattern.rect().max.x() - pattern.rect().min.x();
  const double board_h = pattern.rect().max.y() - pattern.rect().min.y();
  const double half_hfov = std::atan(0.5 * camera.width / camera.fx);
  const double half_vfov = std::atan(0.5 * camera.height / camera.fy);
  const double margin = 3.0 * kDeg;
  BoardDrive plan;
  plan.distance = camera.fx * board_w / (0.4 * camera.width);
  plan.distance = std::max(plan.distance, 0.5 * board_h / std::tan(half_vfov - 3 * margin) / 0.85 + forward);
  plan.distance = std::min(plan.distance, 5.0);
  const double near = 0.85 * plan.distance - forward, far = 1.15 * plan.distance - forward;
  plan.max_heading_offset = std::max(0.05, half_hfov - std::atan(0.5 * board_w / near) - margin);
  // Lower the pitch until the board fits vertically over the whole range.
  for (;; *pitch -= 0.5 * kDeg) {
    plan.board_centre_height = std::max(0.5 * board_h + 0.05, cam_h - plan.distance * std::tan(*pitch));
    bool fits = true;
    for (double dist : {near, far}) {
      const double top = std::atan((plan.board_centre_height + 0.5 * board_h - cam_h) / dist);
      const double bottom = std::atan((plan.board_centre_height - 0.5 * board_h - cam_h) / dist);
      fits = fits && top + *pitch <= half_vfov - margin && bottom + *pitch >= -(half_vfov - margin);
    }
    if (fits || *pitch < 2.0 * kDeg) break;
  }
  return plan;
}

// One frame-to-frame step of a differential drive: an arc of length ds
// turning the heading by dth (the model of calib/wheel_odometry.h).
struct ArcStep {
  double ds = 0, dth = 0;
};

Pose2 ApplyArc(const Pose2& p, const ArcStep& a) {
  const double half = 0.5 * a.dth;
  const double sinc = std::abs(half) < 1e-9 ? 1.0 - half * half / 6.0 : std::sin(half) / half;
  const double fx = a.ds * sinc * std::cos(half), fy = a.ds * sinc * std::sin(half);
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  return Pose2{p.x + c * fx - s * fy, p.y + s * fx + c * fy, p.yaw + a.dth};
}

std::vector<Pose2> IntegrateArcs(const Pose2& start, const std::vector<ArcStep>& arcs) {
  std::vector<Pose2> poses{start};
  for (const ArcStep& a : arcs) poses.push_back(ApplyArc(poses.back(), a));
  return poses;
}

// The drive in front of the board (frames - 1 arcs):
//  1. in-place turns left and right of the bearing (about a quarter of the
//     board-drive frames, at least one whole swing of 24 frames);
//  2. `spins` whole turns in place, alternating left and right, at about
//     spin_step rad per frame (the board is out of view for most of each):
//     2 pi of known rotation is what pins the wheel base;
//  3. arcs driven forwards towards the board and backwards away from it
//     (distance 1.15 -> 0.85 -> 1.15 x plan.distance, speed ~ sin), the
//     heading swinging about the bearing at an incommensurate period, so
//     rotations of both signs come with translations of varied direction.
// Outside the spins the heading stays within plan.max_heading_offset of the
// bearing to the board's centre.
int SpinFrames(double spin_step) { return static_cast<int>(std::ceil(2 * kPi / spin_step)); }

std::vector<ArcStep> BoardDriveArcs(const BoardDrive& plan, Pose2 pose, const Eigen::Vector2d& board_xy, double step,
                                    int frames, int spins, double spin_step) {
  auto bearing = [&](const Pose2& p) { return std::atan2(board_xy.y() - p.y, board_xy.x() - p.x); };
  auto wrap = [](double a) { return std::remainder(a, 2 * kPi); };
  const double swing = std::clamp(0.75 * plan.max_heading_offset, 0.05, 0.3);
  const int turn_period = 24;
  const int per_spin = SpinFrames(spin_step);
  const int n_spin = spins * per_spin;
  const int n_turn = std::max(turn_period, ((frames - n_spin) / 4) / turn_period * turn_period);
  const double drive_period = std::max(24.0, 2 * kPi * 0.15 * plan.distance / step);
  const double heading_period = 0.37 * drive_period;
  const double max_turn = 0.08;  // rad per frame
  pose.yaw = bearing(pose);
  const double yaw0 = pose.yaw;
  std::vector<ArcStep> arcs;
  for (int k = 1; k < frames; ++k) {
    ArcStep a;
    double want;
    if (k <= n_turn) {
      want = yaw0 + swing * std::sin(2 * kPi * k / turn_period);
    } else if (k <= n_turn + n_spin) {
      // Exactly 2 pi per spin (the swings end at yaw0), left first.
      const int spin = (k - n_turn - 1) / per_spin;
      a.dth = (spin % 2 == 0 ? 1.0 : -1.0) * 2 * kPi / per_spin;
      arcs.push_back(a);
      pose = ApplyArc(pose, a);
      continue;
    } else {
      const double j = k - n_turn - n_spin;
      a.ds = step * std::sin(2 * kPi * j / drive_period) * (2 * kPi * 0.15 * plan.distance / step / drive_period);
      want = bearing(pose) + swing * std::sin(2 * kPi * j / heading_period);
    }
    a.dth = std::clamp(wrap(want - pose.yaw), -max_turn, max_turn);
    arcs.push_back(a);
    pose = ApplyArc(pose, a);
  }
  return arcs;
}

// Cumulative wheel angles (left, right; rad) per frame for the true wheels,
// with slip (relative noise on each step's travel, and rotation noise sized
// for the nominal wheels) and encoder quantisation (0 ticks: none).
std::vector<Eigen::Vector2d> EncoderAngles(const std::vector<ArcStep>& arcs, const WheelOdometryParams& truth,
                                           const WheelOdometryParams& nominal, double sigma_translation,
                                           double sigma_rotation, int ticks_per_rev, SimRng& rng) {
  std::vector<Eigen::Vector2d> angles{Eigen::Vector2d::Zero()};
  Eigen::Vector2d exact = Eigen::Vector2d::Zero();
  for (const ArcStep& a : arcs) {
    double dl = (a.ds - 0.5 * truth.wheel_base * a.dth) / truth.wheel_radius_left;
    double dr = (a.ds + 0.5 * truth.wheel_base * a.dth) / truth.wheel_radius_right;
    const double slip = 1.0 + (sigma_translation > 0 ? rng.Normal(0.0, sigma_translation) : 0.0);
    const double turn = sigma_rotation > 0 ? rng.Normal(0.0, sigma_rotation) : 0.0;
    dl = dl * slip - 0.5 * nominal.wheel_base * turn / nominal.wheel_radius_left;
    dr = dr * slip + 0.5 * nominal.wheel_base * turn / nominal.wheel_radius_right;
    exact += Eigen::Vector2d(dl, dr);
    Eigen::Vector2d q = exact;
    if (ticks_per_rev > 0) {
      const double tick = 2 * kPi / ticks_per_rev;
      q = (exact / tick).array().round().matrix() * tick;
    }
    angles.push_back(q);
  }
  return angles;
}

// The arcs the wheel angles imply for the given wheels.
std::vector<ArcStep> ArcsFromWheels(const std::vector<Eigen::Vector2d>& angles, const WheelOdometryParams& wheels) {
  std::vector<ArcStep> arcs;
  for (size_t i = 1; i < angles.size(); ++i) {
    const Eigen::Vector2d d = angles[i] - angles[i - 1];
    arcs.push_back({0.5 * (wheels.wheel_radius_left * d.x() + wheels.wheel_radius_right * d.y()),
                    (wheels.wheel_radius_right * d.y() - wheels.wheel_radius_left * d.x()) / wheels.wheel_base});
  }
  return arcs;
}
}  // namespace

bool SimCalibIntrinsicsOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (target.empty()) return fail("--target (target.yaml) is required");
  if (out.empty()) return fail("--out is required");
  if (views < 1 || views > 9999) return fail("views must be in 1..9999");
  if (model != "pinhole-radtan" && model != "pinhole-equidistant")
    return fail("model must be pinhole-radtan or pinhole-equidistant, got '" + model + "'");
  if (samples_per_axis < 1 || samples_per_axis > 8) return fail("samples per axis must be in 1..8");
  if (edge_samples_per_axis < 0 || edge_samples_per_axis > 32) return fail("edge samples per axis must be in 0..32");
  if (!(noise_sigma >= 0)) return fail("noise must be >= 0");
  if (!(blur_sigma_px >= 0 && blur_sigma_px <= 5)) return fail("blur must be in [0, 5] px");
  return CheckCommon(width, height, hfov_deg, "none", why);
}

bool SimCalibOdomOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (target.empty()) return fail("--target (target.yaml) is required");
  if (out.empty()) return fail("--out is required");
  if (frames < 10) return fail("frames must be >= 10");
  if (!(speed > 0 && speed < 2)) return fail("speed must be in (0, 2) m/s");
  if (!(frame_rate > 0)) return fail("frame_rate must be > 0");
  if (spins < 0 || spins > 20) return fail("spins must be in 0..20");
  if (!(spin_rate > 0.1 && spin_rate <= 4)) return fail("spin rate must be in (0.1, 4] rad/s");
  if (spins > 0 && frames - spins * SpinFrames(spin_rate / frame_rate) < 48) {
    return fail(std::to_string(spins) + " spins at " + FormatDouble(spin_rate) + " rad/s take " +
                std::to_string(spins * SpinFrames(spin_rate / frame_rate)) + " of the " + std::to_string(frames) +
                " frames; at least 48 must be left for the drive facing the board (raise frames or spin rate)");
  }
  if (!(odom_noise_translation >= 0 && odom_noise_rotation >= 0)) return fail("odometry noise must be >= 0");
  if (!(wheel_param_error >= 0 && wheel_param_error < 0.2)) return fail("wheel parameter error must be in [0, 0.2)");
  if (encoder_ticks_per_rev < 0) return fail("encoder ticks per revolution must be >= 0");
  if (edge_samples_per_axis < 0 || edge_samples_per_axis > 32) return fail("edge samples per axis must be in 0..32");
  return CheckCommon(width, height, hfov_deg, distortion, why);
}

bool SimGroundPairsOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (out.empty()) return fail("--out is required");
  if (points < 4 || points > 500) return fail("points must be in 4..500");
  if (!(pixel_noise >= 0)) return fail("pixel noise must be >= 0");
  return CheckCommon(width, height, hfov_deg, distortion, why);
}

SimRecordingSummary SimulateCalibIntrinsics(const SimCalibIntrinsicsOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("sim calib-intrinsics: " + why);
  const auto start = std::chrono::steady_clock::now();
  const CalibrationTarget target = CalibrationTarget::Read(options.target);
  SimRng rng(options.seed);
  const CameraModel camera = MakeCamera(options.width, options.height, options.hfov_deg * kDeg,
                                        DistortionOfModel(options.model), rng);
  // Scene: the board (world = target frame) in front of a grey wall, lit from the front.
  Scene scene;
  scene.has_floor = false;
  auto pattern = std::make_shared<BoardPattern>(target, BoardMargin(target));
  AddBoard(&scene, pattern, Rigid3());
  Material wall;
  wall.kind = TextureKind::kPlaster;
  wall.base = Color(0.45f, 0.45f, 0.43f);
  wall.scale = 0.3;
  wall.seed = rng.Next();
  const int wall_mat = scene.AddMaterial(wall);
  const Eigen::Vector2d c = 0.5 * (pattern->rect().min + pattern->rect().max);
  scene.AddShape(MakeBox(Rigid3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(c.x(), c.y(), -0.3)),
                         Eigen::Vector3d(20, 20, 0.05), wall_mat));
  scene.lights.push_back(PointLight{Eigen::Vector3d(c.x() + 0.5, c.y() + 0.8, 2.5), Color(0.5f, 0.5f, 0.5f), 10.0});
  scene.ambient = Color(0.6f, 0.6f, 0.6f);
  scene.background = Color(0.3f, 0.3f, 0.3f);
  scene.Build();

  fs::create_directories(options.out / "images");
  target.Write(options.out / "target.yaml");
  json views = json::array();
  Progress progress("sim calib-intrinsics", options.views, options.progress);
  for (int v = 1; v <= options.views; ++v) {
    // Two of every three views in an image corner, in turn.
    const int corner = v % 3 == 0 ? -1 : (v - 1 - (v - 1) / 3) % 4;
    const std::optional<Rigid3> pose = RandomBoardView(target, camera, corner, rng);
    if (!pose) throw Error("sim calib-intrinsics: found no camera pose that sees the whole board; widen --hfov");
    RenderOptions render;
    render.samples_per_axis = options.samples_per_axis;
    render.edge_samples_per_axis = options.edge_samples_per_axis;
    render.noise_sigma = options.noise_sigma;
    render.blur_sigma_px = options.blur_sigma_px;
    render.seed = HashMix(options.seed, static_cast<uint64_t>(v));
    const RenderedView view = RenderView(scene, camera, *pose, render);
    char name[32];
    std::snprintf(name, sizeof(name), "view_%04d.png", v);
    WriteImageAtomic(options.out / "images" / name, view.bgr);
    const Rigid3 camera_from_target = pose->Inverse();
    json corners = json::array();
    for (int i = 0; i < target.NumPoints(); ++i) {
      const Eigen::Vector2d uv = camera.Project(camera_from_target * target.points[i]);
      corners.push_back({i, uv.x(), uv.y()});
    }
    views.push_back({{"image", std::string("images/") + name}, {"T_camera_target", RigidJson(camera_from_target)},
                     {"corners", corners}});
    progress.Add(1);
  }
  progress.Finish();
  const json truth = {{"generator", "org sim calib-intrinsics"}, {"seed", options.seed}, {"target", target.Describe()},
                      {"camera", CameraJson(camera)}, {"samples_per_axis", options.samples_per_axis},
                      {"edge_samples_per_axis", options.edge_samples_per_axis},
                      {"noise_sigma", options.noise_sigma}, {"blur_sigma_px", options.blur_sigma_px}, {"views", views}};
  SimRecordingSummary summary;
  summary.ground_truth = options.out / "ground_truth.json";
  WriteFileAtomic(summary.ground_truth, truth.dump(1) + "\n");
  summary.images = options.views;
  summary.seconds = Seconds(start);
  return summary;
}

SimRecordingSummary SimulateCalibOdom(const SimCalibOdomOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("sim calib-odom: " + why);
  const auto start = std::chrono::steady_clock::now();
  const CalibrationTarget target = CalibrationTarget::Read(options.target);
  SimRng rng(options.seed);
  const double w = 8.0, d = 7.0, h = 2.8;
  Room room = GenerateEmptyRoom(w, d, h, FloorFamily::kTiles, 0.3, rng);
  Scene& scene = room.scene;
  scene.name = "00_CalibDrive";
  auto pattern = std::make_shared<BoardPattern>(target, BoardMargin(target));

  // Rig, then the board's distance and height so that the drive keeps it in view.
  const CameraModel camera = MakeCamera(options.width, options.height, options.hfov_deg * kDeg, options.distortion, rng);
  const double cam_h = rng.Uniform(0.4, 0.8), roll = rng.Uniform(-2.0, 2.0) * kDeg;
  double pitch = rng.Uniform(6.0, 16.0) * kDeg;
  const double forward = rng.Uniform(0.05, 0.15);
  const BoardDrive drive = PlanBoardDrive(camera, *pattern, cam_h, forward, &pitch);
  const Rigid3 base_from_camera = BaseFromCamera(cam_h, pitch, roll, forward);

  // The board on the +x wall, facing -x, 6 cm in front of it.
  const TargetRect extent = target.Extent();
  const Eigen::Vector2d board_centre = 0.5 * (extent.min + extent.max);
  Eigen::Matrix3d r_world_target;
  r_world_target.col(0) = Eigen::Vector3d(0, -1, 0);
  r_world_target.col(1) = Eigen::Vector3d(0, 0, 1);
  r_world_target.col(2) = Eigen::Vector3d(-1, 0, 0);
  const Eigen::Vector3d centre_world(w / 2 - 0.06, 0.0, drive.board_centre_height);
  const Rigid3 odom_from_target(r_world_target,
                                centre_world - r_world_target * Eigen::Vector3d(board_centre.x(), board_centre.y(), 0));
  AddBoard(&scene, pattern, odom_from_target);
  scene.Build();

  // Drive (exact arcs), wheel angles and the odometry integrated from them.
  const double step = options.speed / options.frame_rate;
  const Pose2 start_pose{centre_world.x() - 1.15 * drive.distance, rng.Uniform(-0.1, 0.1) * drive.distance, 0.0};
  const std::vector<ArcStep> arcs = BoardDriveArcs(drive, start_pose, Eigen::Vector2d(centre_world.x(), 0.0), step,
                                                   options.frames, options.spins, options.spin_rate / options.frame_rate);
  std::vector<Pose2> path = IntegrateArcs(start_pose, arcs);
  const WheelOdometryParams nominal;
  WheelOdometryParams wheels = nominal;
  wheels.wheel_radius_left *= 1.0 + rng.Normal(0.0, options.wheel_param_error);
  wheels.wheel_radius_right *= 1.0 + rng.Normal(0.0, options.wheel_param_error);
  wheels.wheel_base *= 1.0 + rng.Normal(0.0, options.wheel_param_error);
  // The odometry and sensor noise: from noise_seed when given (another
  // recording of the same rig), else the same stream as the rig.
  SimRng separate_noise_rng(options.noise_seed);
  SimRng& noise_rng = options.noise_seed != 0 ? separate_noise_rng : rng;
  const uint64_t render_seed = options.noise_seed != 0 ? options.noise_seed : options.seed;
  const std::vector<Eigen::Vector2d> wheel_angles =
      EncoderAngles(arcs, wheels, nominal, options.odom_noise_translation, options.odom_noise_rotation,
                    options.encoder_ticks_per_rev, noise_rng);
  const std::vector<Pose2> measured = IntegrateArcs(start_pose, ArcsFromWheels(wheel_angles, nominal));
  // Keep the heading continuous (no 2 pi jumps) in the truth.
  for (size_t i = 1; i < path.size(); ++i) {
    while (path[i].yaw - path[i - 1].yaw > kPi) path[i].yaw -= 2 * kPi;
    while (path[i].yaw - path[i - 1].yaw < -kPi) path[i].yaw += 2 * kPi;
  }

  // Render and write the sequence.
  const SequenceId id{"train", scene.name, "001"};
  std::vector<Rigid3> written;
  std::vector<double> times;
  for (size_t i = 0; i < path.size(); ++i) {
    written.push_back(measured[i].ToRigid3());
    times.push_back(static_cast<double>(i) / options.frame_rate);
  }
  const std::vector<OdometryRecord> records = MakeOdometryRecords(id, written, times);
  const CameraRays rays(camera);
  SequenceWriter writer(options.out, id);
  Progress progress("sim calib-odom", path.size(), options.progress);
  json poses = json::array();
  int board_frames = 0;
  std::vector<WheelAngleRecord> wheel_records;
  for (size_t i = 0; i < path.size(); ++i) {
    const Rigid3 odom_from_camera = path[i].ToRigid3() * base_from_camera;
    RenderOptions render;
    render.seed = HashMix(render_seed, i, 0x0d0ULL);
    render.edge_samples_per_axis = options.edge_samples_per_axis;
    const RenderedView view = RenderView(scene, camera, odom_from_camera, render, &rays);
    writer.AddFrame(view.bgr, records[i], TimestampRecord{records[i].frame_name, times[i], times[i]});
    const bool all_in = WholeTargetInView(target, camera, odom_from_camera.Inverse() * odom_from_target);
    board_frames += all_in ? 1 : 0;
    poses.push_back({records[i].frame_name, times[i], path[i].x, path[i].y, path[i].yaw, all_in});
    wheel_records.push_back({records[i].frame_name, times[i], wheel_angles[i].x(), wheel_angles[i].y()});
    progress.Add(1);
  }
  writer.Finish();
  progress.Finish();
  const fs::path wheels_path = WheelAnglesPath(writer.paths());
  WriteWheelAnglesFile(wheels_path, wheel_records,
                       "org sim calib-odom: wheel angles per image (encoder " +
                           std::to_string(options.encoder_ticks_per_rev) + " ticks/rev)");

  // calibration.yaml: true intrinsics, nominal mount (true height, level, at the base origin).
  CalibrationBundle bundle = MakeRigBundle(camera, BaseFromCamera(cam_h, 0.0, 0.0, 0.0));
  bundle.odometry = nominal;
  YAML::Node prov;
  prov["generator"] = "org sim calib-odom";
  prov["note"] = "true intrinsics; T_base_camera is a nominal level mount at the true height, the odometry section "
                 "the nominal wheels: calibrate them";
  bundle.AddProvenance("sim", prov);
  bundle.Write(options.out / "calibration.yaml");
  target.Write(options.out / "target.yaml");
  auto wheels_json = [](const WheelOdometryParams& p) {
    return json{{"wheel_radius_left", p.wheel_radius_left}, {"wheel_radius_right", p.wheel_radius_right},
                {"wheel_base", p.wheel_base}};
  };
  const json truth = {{"generator", "org sim calib-odom"},
                      {"seed", options.seed},
                      {"noise_seed", options.noise_seed},
                      {"sequence", {{"split", id.split}, {"scene", id.scene}, {"seq", id.seq}}},
                      {"camera", CameraJson(camera)},
                      {"T_base_camera", RigidJson(base_from_camera)},
                      {"camera_height", cam_h},
                      {"pitch_deg", pitch / kDeg},
                      {"roll_deg", roll / kDeg},
                      {"T_odom_target", RigidJson(odom_from_target)},
                      {"target", target.Describe()},
                      {"board_distance_m", drive.distance},
                      {"spins", options.spins},
                      {"spin_rate_rad_s", options.spin_rate},
                      {"edge_samples_per_axis", options.edge_samples_per_axis},
                      {"odometry_noise", {{"translation_relative", options.odom_noise_translation},
                                          {"rotation_rad_per_frame", options.odom_noise_rotation}}},
                      {"odometry_note", "the odometry file integrates the written wheel angles with the nominal wheels"},
                      {"wheels", wheels_json(wheels)},
                      {"wheels_nominal", wheels_json(nominal)},
                      {"wheel_angles_file", fs::relative(wheels_path, options.out).generic_string()},
                      {"encoder_ticks_per_rev", options.encoder_ticks_per_rev},
                      {"frames_with_whole_board", board_frames},
                      {"poses_columns", {"frame", "t", "x", "y", "yaw", "whole_board_in_view"}},
                      {"poses", poses}};
  SimRecordingSummary summary;
  summary.ground_truth = options.out / "ground_truth.json";
  WriteFileAtomic(summary.ground_truth, truth.dump(1) + "\n");
  summary.images = static_cast<int>(path.size());
  summary.frames_with_target = board_frames;
  summary.seconds = Seconds(start);
  return summary;
}

SimRecordingSummary SimulateGroundPairs(const SimGroundPairsOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("sim ground-pairs: " + why);
  const auto start = std::chrono::steady_clock::now();
  SimRng rng(options.seed);
  SceneGeneratorOptions room_options;
  room_options.dim_probability = 0.0;
  Room room = GenerateRoomOf(room_options, 0, SceneKind::kHall, FloorFamily::kTiles, rng);
  Scene& scene = room.scene;
  scene.Build();
  RigOptions rig_options;
  rig_options.width = options.width;
  rig_options.height = options.height;
  rig_options.distortion = options.distortion;
  rig_options.min_fov_deg = rig_options.max_fov_deg = options.hfov_deg;
  const CalibrationBundle bundle = GenerateRig(rig_options, rng);
  const CameraModel& camera = bundle.camera;
  const Pose2 pa{room.drive_area.x_min + 0.5, rng.Uniform(-0.5, 0.5), rng.Uniform(-0.2, 0.2)};
  const double fwd = rng.Uniform(0.3, 0.6), turn = rng.Uniform(0.05, 0.2) * (rng.Bernoulli(0.5) ? 1 : -1);
  const Pose2 pb{pa.x + fwd * std::cos(pa.yaw), pa.y + fwd * std::sin(pa.yaw) + rng.Uniform(-0.05, 0.05), pa.yaw + turn};
  const Rigid3 odom_from_cam_a = pa.ToRigid3() * bundle.base_from_camera;
  const Rigid3 odom_from_cam_b = pb.ToRigid3() * bundle.base_from_camera;
  const CameraRays rays(camera);
  RenderOptions render;
  render.seed = HashMix(options.seed, 1);
  const RenderedView va = RenderView(scene, camera, odom_from_cam_a, render, &rays);
  render.seed = HashMix(options.seed, 2);
  const RenderedView vb = RenderView(scene, camera, odom_from_cam_b, render, &rays);

  // Floor points seen in both images, spread over image a.
  GroundPairs pairs;
  json truth_pairs = json::array();
  std::vector<Eigen::Vector2d> chosen;
  const Rigid3 cam_b_from_odom = odom_from_cam_b.Inverse();
  for (int attempt = 0; attempt < 20000 && static_cast<int>(chosen.size()) < options.points; ++attempt) {
    const int u = rng.UniformInt(5, camera.width - 6), v = rng.UniformInt(camera.height / 3, camera.height - 6);
    if (va.label.at<uint8_t>(v, u) != kLabelFloor) continue;
    bool spread = true;
    for (const Eigen::Vector2d& c : chosen) spread = spread && (c - Eigen::Vector2d(u, v)).norm() > 0.06 * camera.width;
    if (!spread) continue;
    const Eigen::Vector3d ray = odom_from_cam_a.rotation * rays.At(u, v);
    if (ray.z() >= -1e-9) continue;
    const Eigen::Vector3d floor = odom_from_cam_a.translation - odom_from_cam_a.translation.z() / ray.z() * ray;
    const Eigen::Vector3d in_b = cam_b_from_odom * floor;
    if (in_b.z() < 0.1) continue;
    const Eigen::Vector2d pb_px = camera.Project(in_b);
    if (pb_px.x() < 5 || pb_px.y() < 5 || pb_px.x() > camera.width - 6 || pb_px.y() > camera.height - 6) continue;
    const Eigen::Vector3d to = floor - odom_from_cam_b.translation;
    const double dist = to.norm();
    if (scene.bvh.Any(scene.shapes, Ray{odom_from_cam_b.translation, to / dist}, 1e-6, dist - 1e-4)) continue;
    chosen.emplace_back(u, v);
    GroundPointPair pair;
    pair.pixel_a = Eigen::Vector2d(u + rng.Normal(0, options.pixel_noise), v + rng.Normal(0, options.pixel_noise));
    pair.pixel_b = pb_px + Eigen::Vector2d(rng.Normal(0, options.pixel_noise), rng.Normal(0, options.pixel_noise));
    pairs.pairs.push_back(pair);
    truth_pairs.push_back({{"a", {u, v}}, {"b", {pb_px.x(), pb_px.y()}}, {"floor_point", {floor.x(), floor.y(), 0.0}}});
  }
  if (static_cast<int>(chosen.size()) < options.points) {
    throw Error("sim ground-pairs: found only " + std::to_string(chosen.size()) + " floor points seen in both images");
  }
  fs::create_directories(options.out);
  WriteImageAtomic(options.out / "image_a.png", va.bgr);
  WriteImageAtomic(options.out / "image_b.png", vb.bgr);
  pairs.image_a = options.out / "image_a.png";
  pairs.image_b = options.out / "image_b.png";
  pairs.pose_a = pa.ToRigid3();
  pairs.pose_b = pb.ToRigid3();
  pairs.Write(options.out / "ground_pairs.yaml");
  CalibrationBundle written = bundle;
  YAML::Node prov;
  prov["generator"] = "org sim ground-pairs";
  written.AddProvenance("sim", prov);
  written.Write(options.out / "calibration.yaml");
  const json truth = {{"generator", "org sim ground-pairs"},
                      {"seed", options.seed},
                      {"camera", CameraJson(camera)},
                      {"T_base_camera", RigidJson(bundle.base_from_camera)},
                      {"ground", {{"normal", {bundle.ground.normal.x(), bundle.ground.normal.y(), bundle.ground.normal.z()}},
                                  {"distance", bundle.ground.distance}}},
                      {"pose_a", RigidJson(pa.ToRigid3())},
                      {"pose_b", RigidJson(pb.ToRigid3())},
                      {"pixel_noise", options.pixel_noise},
                      {"pairs", truth_pairs}};
  SimRecordingSummary summary;
  summary.ground_truth = options.out / "ground_truth.json";
  WriteFileAtomic(summary.ground_truth, truth.dump(1) + "\n");
  summary.images = 2;
  summary.seconds = Seconds(start);
  return summary;
}

int RunSimCalibIntrinsicsImpl(const SimCalibIntrinsicsOptions& options) {
  const SimRecordingSummary s = SimulateCalibIntrinsics(options);
  Log().info("sim calib-intrinsics: {} views ({}) in {}, ground truth {}", s.images, options.model,
             FormatDuration(s.seconds), s.ground_truth.string());
  return 0;
}

int RunSimCalibOdomImpl(const SimCalibOdomOptions& options) {
  const SimRecordingSummary s = SimulateCalibOdom(options);
  Log().info("sim calib-odom: {} frames ({} see the whole board) in {}, ground truth {}", s.images,
             s.frames_with_target, FormatDuration(s.seconds), s.ground_truth.string());
  return 0;
}

int RunSimGroundPairsImpl(const SimGroundPairsOptions& options) {
  const SimRecordingSummary s = SimulateGroundPairs(options);
  Log().info("sim ground-pairs: {} point pairs, 2 images in {}, ground truth {}", options.points,
             FormatDuration(s.seconds), s.ground_truth.string());
  return 0;
}

}  // namespace org::sim
