#include "sim/sim_sequence.h"

#include <cmath>

#include "core/error.h"
#include "sim/image_effects.h"
#include "sim/rig.h"
#include "sim/trajectory.h"

namespace org::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
}  // namespace

bool SimSequenceSpec::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (width < 16 || height < 16) return fail("image size must be at least 16x16");
  if (distortion != "none" && distortion != "radtan" && distortion != "equidistant")
    return fail("distortion must be none, radtan or equidistant");
  if (!(hfov_deg > 10 && hfov_deg < 150)) return fail("hfov_deg must be in (10, 150)");
  if (!(camera_height > 0.05)) return fail("camera_height must be > 0.05 m");
  if (!(pitch_deg >= 0 && pitch_deg < 80)) return fail("pitch_deg must be in [0, 80)");
  if (frames < 1) return fail("frames must be >= 1");
  if (!(step >= 0)) return fail("step must be >= 0");
  if (!(frame_rate > 0)) return fail("frame_rate must be > 0");
  if (!(reflection_strength >= 0 && reflection_strength < 0.95)) return fail("reflection_strength must be in [0, 0.95)");
  if (!(gloss_roughness >= 0 && gloss_roughness < 0.5)) return fail("gloss_roughness must be in [0, 0.5)");
  if (obstacles.size() > 20) return fail("at most 20 obstacles");
  if (!(obstacle_distance > 0)) return fail("obstacle_distance must be > 0");
  if (!(marker_radius > 0)) return fail("marker_radius must be > 0");
  if (!(odom_noise_translation >= 0 && odom_noise_rotation >= 0)) return fail("odometry noise must be >= 0");
  if (motion_blur < 0 || motion_blur > 99) return fail("motion_blur must be in 0..99");
  if (scene_number < -1 || scene_number > 99) return fail("scene_number must be -1 (from the seed) or 0..99");
  return render.Check(why);
}

std::vector<OdometryRecord> MakeOdometryRecords(const SequenceId& id, const std::vector<Rigid3>& poses,
                                                const std::vector<double>& times) {
  ORG_CHECK_EQ(poses.size(), times.size());
  std::vector<OdometryRecord> records(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    OdometryRecord& r = records[i];
    r.frame_name = FrameName(id.scene, id.seq, static_cast<int>(i) + 1);
    r.time = times[i];
    r.odom_from_base = poses[i];
    if (poses.size() < 2) continue;
    const size_t a = i + 1 < poses.size() ? i : i - 1, b = a + 1;
    const double dt = times[b] - times[a];
    if (dt <= 0) continue;
    r.linear_velocity = poses[a].rotation.conjugate() * (poses[b].translation - poses[a].translation) / dt;
    double dyaw = YawOf(poses[b].rotation) - YawOf(poses[a].rotation);
    while (dyaw > kPi) dyaw -= 2 * kPi;
    while (dyaw <= -kPi) dyaw += 2 * kPi;
    r.angular_velocity = Eigen::Vector3d(0, 0, dyaw / dt);
  }
  return records;
}

SimSequence RenderSimSequence(const SimSequenceSpec& spec) {
  std::string why;
  ORG_CHECK(spec.Check(&why)) << "SimSequenceSpec: " << why;
  SimRng rng(spec.seed);
  SimSequence out;

  // Rig.
  const CameraModel camera = MakeCamera(spec.width, spec.height, spec.hfov_deg * kDeg, spec.distortion, rng);
  out.calibration = MakeRigBundle(camera, BaseFromCamera(spec.camera_height, spec.pitch_deg * kDeg, spec.roll_deg * kDeg));
  YAML::Node prov;
  prov["generator"] = "org::sim::RenderSimSequence";
  prov["seed"] = static_cast<unsigned long long>(spec.seed);
  out.calibration.AddProvenance("sim", prov);

  // Room.
  SceneGeneratorOptions room_options;
  room_options.dim_probability = spec.dim ? 1.0 : 0.0;
  room_options.glossy_probability = 0.0;
  const int number = spec.scene_number >= 0 ? spec.scene_number : 1 + static_cast<int>(spec.seed % 99);
  Room room = GenerateRoomOf(room_options, number, spec.kind, spec.floor, rng);
  out.scene = std::move(room.scene);
  out.scene.reflection_strength = spec.reflection_strength;
  out.scene.gloss_roughness = spec.gloss_roughness;
  out.scene_name = out.scene.name;

  // Straight (or constant-turn) path from the drive area's start.
  Pose2 p{room.drive_area.x_min + 0.3, 0.5 * (room.drive_area.y_min + room.drive_area.y_max), 0.0};
  std::vector<Pose2> path;
  for (int i = 0; i < spec.frames; ++i) {
    path.push_back(p);
    const double mid = p.yaw + 0.5 * spec.yaw_rate;
    p.x += spec.step * std::cos(mid);
    p.y += spec.step * std::sin(mid);
    p.yaw += spec.yaw_rate;
  }
  const std::vector<Pose2> noisy = AddOdometryNoise(path, spec.odom_noise_translation, spec.odom_noise_rotation, rng);
  for (int i = 0; i < spec.frames; ++i) {
    out.odom_from_base.push_back(path[i].ToRigid3());
    out.odometry.push_back(noisy[i].ToRigid3());
    out.times.push_back(i / spec.frame_rate);
  }

  // Obstacles ahead of the first camera, markers on the floor.
  const Rigid3 cam0 = out.OdomFromCamera(0);
  Eigen::Vector3d forward = cam0.rotation * Eigen::Vector3d::UnitZ();
  forward.z() = 0;
  forward.normalize();
  const Eigen::Vector3d left(-forward.y(), forward.x(), 0);
  const int n = static_cast<int>(spec.obstacles.size());
  for (int k = 0; k < n; ++k) {
    const double lateral = spec.obstacle_lateral + (k - 0.5 * (n - 1)) * 0.45;
    const Eigen::Vector3d c = cam0.translation + spec.obstacle_distance * forward + lateral * left;
    out.obstacles.push_back(AddObstacle(spec.obstacles[k], c.x(), c.y(), rng.Uniform(-kPi, kPi), 2 + k, &out.scene, rng));
  }
  for (const Eigen::Vector2d& m : spec.floor_markers) {
    out.scene.decals.push_back(Decal{-1, Eigen::Vector3d(m.x(), m.y(), 0), spec.marker_radius, spec.marker_color});
  }
  out.scene.Build();

  // Frames.
  const CameraRays rays(camera);
  for (int i = 0; i < spec.frames; ++i) {
    RenderOptions render = spec.render;
    render.seed = HashMix(spec.seed, static_cast<uint64_t>(i), 0x5eedULL);
    RenderedView view = RenderView(out.scene, camera, out.OdomFromCamera(i), render, &rays);
    const double theta = rng.Uniform(0, kPi);
    if (spec.motion_blur > 1) view.bgr = MotionBlur(view.bgr, spec.motion_blur, theta);
    out.images.push_back(view.bgr);
    out.labels.push_back(view.label);
    out.object_ids.push_back(view.object_ids);
  }
  return out;
}

void WriteSimSequence(const SimSequence& sequence, const std::filesystem::path& root, const SequenceId& id,
                      bool write_calibration, int label_every) {
  ORG_CHECK(label_every >= 1) << "label_every must be >= 1, got " << label_every;
  ORG_CHECK_EQ(sequence.images.size(), sequence.odometry.size());
  if (write_calibration) sequence.calibration.Write(root / "calibration.yaml");
  SequenceWriter writer(root, id);
  const std::vector<OdometryRecord> records = MakeOdometryRecords(id, sequence.odometry, sequence.times);
  for (size_t i = 0; i < sequence.images.size(); ++i) {
    TimestampRecord ts{records[i].frame_name, sequence.times[i], sequence.times[i]};
    const bool labelled = i % static_cast<size_t>(label_every) == 0;
    writer.AddFrame(sequence.images[i], records[i], ts, labelled ? sequence.labels[i] : cv::Mat());
  }
  writer.Finish();
}

}  // namespace org::sim
