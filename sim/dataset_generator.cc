#include "sim/dataset_generator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>

#include <nlohmann/json.hpp>

#include "capture/dataset/object_ids.h"
#include "capture/dataset/sequence.h"
#include "core/atomic_file.h"
#include "core/calibration_bundle.h"
#include "core/error.h"
#include "core/logging.h"
#include "sim/camera_effects.h"
#include "sim/image_effects.h"
#include "sim/sim_sequence.h"

namespace org::sim {

namespace fs = std::filesystem;

namespace {
constexpr double kPi = 3.14159265358979323846;
// Mixed into the look generators' seeds (apart from the scene and path ones).
constexpr uint64_t kLookKey = 0x100cULL;

uint64_t SplitKey(const std::string& split) {
  uint64_t h = 1469598103934665603ULL;  // FNV-1a
  for (char c : split) h = (h ^ static_cast<uint8_t>(c)) * 1099511628211ULL;
  return h;
}

std::string SeqName(int q) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%03d", q);
  return buf;
}

uintmax_t FolderBytes(const fs::path& dir) {
  uintmax_t total = 0;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return 0;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec)) {
    if (e.is_regular_file(ec)) total += e.file_size(ec);
  }
  return total;
}

// The root's rig: the existing calibration.yaml, or a new random one.
CalibrationBundle RootRig(const SimDatasetOptions& options) {
  const fs::path path = options.out / "calibration.yaml";
  if (fs::exists(path)) {
    CalibrationBundle bundle = CalibrationBundle::Read(path);
    if (bundle.camera.width != options.rig.width || bundle.camera.height != options.rig.height) {
      throw UsageError(path.string() + ": the root's rig renders " + std::to_string(bundle.camera.width) + "x" +
                       std::to_string(bundle.camera.height) + " but " + std::to_string(options.rig.width) + "x" +
                       std::to_string(options.rig.height) + " was asked (one root, one rig: use another --out)");
    }
    return bundle;
  }
  SimRng rng(HashMix(options.seed, 0x716ULL));
  CalibrationBundle bundle = GenerateRig(options.rig, rng);
  YAML::Node prov;
  prov["generator"] = "org sim dataset";
  prov["seed"] = static_cast<unsigned long long>(options.seed);
  prov["distortion"] = options.rig.distortion;
  bundle.AddProvenance("sim", prov);
  bundle.Write(path);
  return bundle;
}

nlohmann::json ObstacleJson(const ObstacleInfo& o) {
  return {{"label", o.label}, {"type", o.type}, {"centre", {o.centre.x(), o.centre.y(), o.centre.z()}}, {"size", o.size}};
}

}  // namespace

bool SimDatasetOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (out.empty()) return fail("--out (dataset root) is required");
  if (split != "train" && split != "test") return fail("split must be train or test, got '" + split + "'");
  if (scenes < 1 || scenes > 99) return fail("scenes must be in 1..99");
  if (sequences < 1 || sequences > 999) return fail("sequences must be in 1..999");
  if (frames < 1 || frames > 9999999) return fail("frames must be >= 1");
  if (first_scene_number < 0 || first_scene_number + scenes - 1 > 99) return fail("scene numbers must stay within 0..99");
  if (label_every < 1) return fail("label_every must be >= 1");
  if (label_first < 1 || label_first > frames) return fail("label_first must be 1..frames");
  if (!(frame_rate > 0)) return fail("frame_rate must be > 0");
  if (!(odom_noise_translation >= 0 && odom_noise_translation < 1)) return fail("odom_noise_translation must be in [0, 1)");
  if (!(odom_noise_rotation >= 0 && odom_noise_rotation < 1)) return fail("odom_noise_rotation must be in [0, 1) rad");
  if (motion_blur < 0 || motion_blur > 99) return fail("motion_blur must be in 0..99");
  std::string sub;
  if (!rig.Check(&sub)) return fail("rig: " + sub);
  if (!scene.Check(&sub)) return fail("scene: " + sub);
  if (!obstacles.Check(&sub)) return fail("obstacles: " + sub);
  TrajectoryOptions t = trajectory;
  t.frames = frames;
  if (!t.Check(&sub)) return fail("trajectory: " + sub);
  if (!render.Check(&sub)) return fail("render: " + sub);
  if (!look.Check(&sub)) return fail("look: " + sub);
  return true;
}

SimDatasetSummary GenerateDataset(const SimDatasetOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("sim dataset: " + why);
  const auto start = std::chrono::steady_clock::now();
  fs::create_directories(options.out);
  const CalibrationBundle rig = RootRig(options);
  const CameraRays rays(rig.camera);
  const double hfov = HorizontalFov(rig.camera);

  SimDatasetSummary summary;
  nlohmann::json manifest = {{"generator", "org sim dataset"}, {"seed", options.seed}, {"split", options.split},
                             {"scenes", nlohmann::json::array()}};
  if (options.look.Any()) manifest["look"] = ToJson(options.look);
  Progress progress("sim dataset " + options.split, static_cast<size_t>(options.scenes) * options.sequences * options.frames,
                    options.progress);
  const uint64_t split_key = SplitKey(options.split);
  for (int s = 0; s < options.scenes; ++s) {
    const int number = options.first_scene_number + s;
    SimRng scene_rng(HashMix(options.seed, split_key, static_cast<uint64_t>(number)));
    Room room = GenerateRoom(options.scene, number, scene_rng);
    const bool look = options.look.Any();
    nlohmann::json floor_look;
    if (look) {
      SimRng look_rng(HashMix(options.seed, split_key, static_cast<uint64_t>(number), kLookKey));
      floor_look = RandomizeFloor(options.look, look_rng, &room.scene);
    }
    summary.scene_names.push_back(room.scene.name);
    nlohmann::json scene_json = {{"name", room.scene.name},
                                 {"kind", SceneKindToString(room.kind)},
                                 {"floor_family", FloorFamilyToString(room.scene.floor_family)},
                                 {"reflection_strength", room.scene.reflection_strength},
                                 {"gloss_roughness", room.scene.gloss_roughness},
                                 {"sequences", nlohmann::json::array()}};
    if (look) scene_json["floor_look"] = floor_look;
    for (int q = 1; q <= options.sequences; ++q) {
      SimRng rng(HashMix(options.seed, split_key, static_cast<uint64_t>(number), static_cast<uint64_t>(q)));
      SequenceId id;
      id.split = options.split;
      id.scene = room.scene.name;
      id.seq = SeqName(q);
      // Path.
      TrajectoryOptions topt = options.trajectory;
      topt.frames = options.frames;
      topt.margin = room.path_margin;
      const DriveArea& area = room.drive_area;
      Pose2 start{rng.Uniform(area.x_min + 0.3, area.x_max - 0.3), rng.Uniform(area.y_min + 0.2, area.y_max - 0.2),
                  rng.Uniform(-kPi, kPi)};
      if (room.has_preferred_yaw) {
        const bool forward = rng.Bernoulli(0.5);
        start.yaw = room.preferred_yaw + (forward ? 0.0 : kPi) + rng.Uniform(-0.1, 0.1);
        start.x = forward ? rng.Uniform(area.x_min + 0.3, 0.5 * (area.x_min + area.x_max))
                          : rng.Uniform(0.5 * (area.x_min + area.x_max), area.x_max - 0.3);
        start.y = rng.Uniform(-0.3, 0.3) * (area.y_max - area.y_min) * 0.5;
      }
      const std::vector<Pose2> path = GenerateTrajectory(topt, area, start, rng);
      const std::vector<Pose2> noisy =
          AddOdometryNoise(path, options.odom_noise_translation, options.odom_noise_rotation, rng);
      std::vector<Rigid3> exact, written, cams;
      std::vector<double> times;
      for (size_t i = 0; i < path.size(); ++i) {
        exact.push_back(path[i].ToRigid3());
        written.push_back(noisy[i].ToRigid3());
        cams.push_back(exact.back() * rig.base_from_camera);
        times.push_back(static_cast<double>(i) / options.frame_rate);
      }
      // Obstacles of this sequence.
      Scene scene = room.scene;
      const std::vector<ObstacleInfo> obstacles = AddObstacles(options.obstacles, cams, hfov, area, &scene, rng);
      SimRng look_rng(HashMix(options.seed, split_key, static_cast<uint64_t>(number) * 10000 + q, kLookKey));
      const SequenceLook seq_look = look ? DrawSequenceLook(options.look, look_rng) : SequenceLook();
      if (look) ApplyLook(seq_look, &scene);
      scene.Build();
      summary.obstacles += static_cast<int>(obstacles.size());
      // Render and write.
      SequenceWriter writer(options.out, id);
      const std::vector<OdometryRecord> records = MakeOdometryRecords(id, written, times);
      nlohmann::json jpeg_qualities = nlohmann::json::array();
      for (size_t i = 0; i < path.size(); ++i) {
        RenderOptions render = options.render;
        render.seed = HashMix(options.seed, split_key, static_cast<uint64_t>(number) * 10000 + q, i);
        const FrameLook frame_look = look ? DrawFrameLook(options.look, seq_look, look_rng) : FrameLook();
        if (look) {
          ApplyLook(seq_look, frame_look, &render);
          if (scene.gloss_roughness > 0 && render.glossy_filter_radius > 0) {
            render.glossy_filter_radius =
                std::max(render.glossy_filter_radius, GlossyFilterRadiusFor(scene.gloss_roughness));
          }
        }
        RenderedView view = RenderView(scene, rig.camera, cams[i], render, &rays);
        const double theta = rng.Uniform(0, kPi);
        if (options.motion_blur > 1) view.bgr = MotionBlur(view.bgr, options.motion_blur, theta);
        if (frame_look.jpeg_quality > 0) view.bgr = JpegRoundTrip(view.bgr, frame_look.jpeg_quality);
        if (seq_look.jpeg) jpeg_qualities.push_back(frame_look.jpeg_quality);
        const size_t first = static_cast<size_t>(options.label_first - 1);
        const bool labelled = i >= first && (i - first) % static_cast<size_t>(options.label_every) == 0;
        writer.AddFrame(view.bgr, records[i], TimestampRecord{records[i].frame_name, times[i], times[i]},
                        labelled ? view.label : cv::Mat());
        if (labelled && options.write_object_ids) {
          WriteObjectIds(writer.paths(), static_cast<int>(i) + 1, view.object_ids);
        }
        summary.frames += 1;
        summary.labels += labelled ? 1 : 0;
        progress.Add(1, id.ToString());
      }
      writer.Finish();
      summary.sequences += 1;
      nlohmann::json seq_json = {{"seq", id.seq}, {"frames", options.frames}, {"obstacles", nlohmann::json::array()}};
      for (const ObstacleInfo& o : obstacles) seq_json["obstacles"].push_back(ObstacleJson(o));
      if (look) {
        seq_json["look"] = ToJson(seq_look);
        if (seq_look.jpeg) seq_json["look"]["jpeg_quality"] = jpeg_qualities;
      }
      scene_json["sequences"].push_back(seq_json);
    }
    manifest["scenes"].push_back(scene_json);
    summary.scenes += 1;
  }
  progress.Finish();
  WriteFileAtomic(options.out / ("sim_" + options.split + ".json"), manifest.dump(2) + "\n");
  for (const char* folder : {"image", "gtCoarse_Segmentation", "objects", "odometry", "timestamp"}) {
    summary.bytes += FolderBytes(options.out / folder / options.split);
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

int RunSimDatasetImpl(const SimDatasetOptions& options) {
  const SimDatasetSummary s = GenerateDataset(options);
  Log().info("sim dataset: {} split under {}: {} scenes, {} sequences, {} frames ({} labelled), {} obstacles; {} "
             "({:.2f} frames/s), {:.1f} MB written",
             options.split, options.out.string(), s.scenes, s.sequences, s.frames, s.labels, s.obstacles,
             FormatDuration(s.seconds), s.seconds > 0 ? s.frames / s.seconds : 0.0,
             static_cast<double>(s.bytes) / 1e6);
  return 0;
}

}  // namespace org::sim
