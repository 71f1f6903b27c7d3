// org sim dataset | contact-sheet | calib-intrinsics | calib-odom | ground-pairs:
// rendered data with exact ground truth (sim/).

#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "apps/command_groups.h"
#include "core/error.h"
#include "core/logging.h"
#include "sim/calibration_recordings.h"
#include "sim/contact_sheet.h"
#include "sim/dataset_generator.h"

namespace org::apps {
namespace {

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

template <typename T>
std::vector<T> ParseList(const std::string& text, T (*parse)(const std::string&), const std::string& flag) {
  std::vector<T> out;
  for (const std::string& name : SplitList(text)) out.push_back(parse(name));
  if (out.empty()) throw UsageError(flag + ": expected a comma-separated list, got '" + text + "'");
  return out;
}

// Options that --randomize-look sets and that, given as well, override it:
// each copies its field from the parsed options into the randomised ones.
struct KeptOption {
  CLI::Option* option;
  std::function<void(sim::SimDatasetOptions& to, sim::SimDatasetOptions& from)> copy;
};

template <typename T>
void AddLookOption(CLI::App* cmd, const std::shared_ptr<sim::SimDatasetOptions>& o, std::vector<KeptOption>* kept,
                   const std::string& flag, T& (*field)(sim::SimDatasetOptions&), const std::string& help) {
  CLI::Option* option = cmd->add_option(flag, field(*o), help)->capture_default_str();
  kept->push_back({option, [field](sim::SimDatasetOptions& to, sim::SimDatasetOptions& from) {
                     field(to) = field(from);
                   }});
}

// The look knobs (sim/look_randomization.h) and the floor's reflection knobs.
std::vector<KeptOption> AddLookOptions(CLI::App* cmd, const std::shared_ptr<sim::SimDatasetOptions>& o) {
  using O = sim::SimDatasetOptions;
  std::vector<KeptOption> kept;
  auto add = [&](const std::string& flag, double& (*field)(O&), const std::string& help) {
    AddLookOption(cmd, o, &kept, flag, field, help);
  };
  add("--look-reflection-min", [](O& d) -> double& { return d.look.reflection_min; },
      "Per scene: draw the floor reflection strength again (the room unchanged), uniform from here... "
      "(< 0: the room's, --reflection-min/max) (--randomize-look: 0.05)");
  add("--look-reflection-max", [](O& d) -> double& { return d.look.reflection_max; },
      "...to here (--randomize-look: 0.85)");
  add("--look-glossy-probability", [](O& d) -> double& { return d.look.glossy_probability; },
      "Per scene: draw whether the floor is glossy again, with this probability (< 0: the room's) "
      "(--randomize-look: 0.5)");
  add("--look-max-gloss-roughness", [](O& d) -> double& { return d.look.max_gloss_roughness; },
      "Gloss roughness (rad) of a floor drawn glossy by --look-glossy-probability: U(0.3, 1) x this "
      "(--randomize-look: 0.05)");
  add("--floor-color-jitter", [](O& d) -> double& { return d.look.floor_color_jitter; },
      "Per scene: floor colours times exp(U(-j, j)) per channel (--randomize-look: 0.25)");
  add("--floor-scale-jitter", [](O& d) -> double& { return d.look.floor_scale_jitter; },
      "Per scene: floor texture size (tiles, planks, veins) times exp(U(-j, j)) (--randomize-look: 0.35)");
  add("--light-scale-min", [](O& d) -> double& { return d.look.light_scale_min; },
      "Per sequence: lights' intensity times a log-uniform factor from here... (--randomize-look: 0.5)");
  add("--light-scale-max", [](O& d) -> double& { return d.look.light_scale_max; }, "...to here (--randomize-look: 1.6)");
  add("--ambient-scale-min", [](O& d) -> double& { return d.look.ambient_scale_min; },
      "Per sequence: ambient light times a log-uniform factor from here... (--randomize-look: 0.5)");
  add("--ambient-scale-max", [](O& d) -> double& { return d.look.ambient_scale_max; },
      "...to here (--randomize-look: 1.8)");
  add("--light-tint", [](O& d) -> double& { return d.look.light_tint; },
      "Per sequence: lights' colour temperature, red x (1 + t), blue x (1 - t), t ~ U(-x, x) "
      "(--randomize-look: 0.15)");
  add("--exposure-min", [](O& d) -> double& { return d.look.exposure_min; },
      "Per sequence: exposure, log-uniform from here... (--randomize-look: 0.6)");
  add("--exposure-max", [](O& d) -> double& { return d.look.exposure_max; }, "...to here (--randomize-look: 1.5)");
  add("--exposure-jitter", [](O& d) -> double& { return d.look.exposure_jitter; },
      "Per frame: exposure times exp(N(0, x)), auto exposure (--randomize-look: 0.03)");
  add("--white-balance", [](O& d) -> double& { return d.look.white_balance; },
      "Per sequence: red and blue gains exp(U(-x, x)) (--randomize-look: 0.12)");
  add("--vignetting-min", [](O& d) -> double& { return d.look.vignetting_min; },
      "Per sequence: corner darkening (0..1), uniform from here... (--randomize-look: 0)");
  add("--vignetting-max", [](O& d) -> double& { return d.look.vignetting_max; },
      "...to here (--randomize-look: 0.45)");
  add("--defocus-min", [](O& d) -> double& { return d.look.defocus_min; },
      "Per sequence: defocus disc radius (px), uniform from here... (--randomize-look: 0)");
  add("--defocus-max", [](O& d) -> double& { return d.look.defocus_max; },
      "...to here (--randomize-look: 1.2 px per 640 px of width)");
  add("--read-noise-min", [](O& d) -> double& { return d.look.read_noise_min; },
      "Per sequence: read noise (grey levels, std), uniform from here... (< 0: --noise) (--randomize-look: 0.5)");
  add("--read-noise-max", [](O& d) -> double& { return d.look.read_noise_max; }, "...to here (--randomize-look: 3)");
  add("--shot-noise-min", [](O& d) -> double& { return d.look.shot_noise_min; },
      "Per sequence: shot noise, variance per unit linear signal (1/full-well photons), log-uniform from here... "
      "(--randomize-look: 0.00025)");
  add("--shot-noise-max", [](O& d) -> double& { return d.look.shot_noise_max; },
      "...to here (--randomize-look: 0.0025)");
  AddLookOption<int>(cmd, o, &kept, "--jpeg-quality-min", [](O& d) -> int& { return d.look.jpeg_quality_min; },
                     "Per frame: JPEG round trip at a quality (1..100) uniform from here... (0: none) "
                     "(--randomize-look: 55)");
  AddLookOption<int>(cmd, o, &kept, "--jpeg-quality-max", [](O& d) -> int& { return d.look.jpeg_quality_max; },
                     "...to here (--randomize-look: 95)");
  add("--jpeg-probability", [](O& d) -> double& { return d.look.jpeg_probability; },
      "Share of the sequences JPEG-compressed when a quality is set (--randomize-look: 0.7)");
  return kept;
}

void AddDatasetCommand(CLI::App& sim) {
  auto o = std::make_shared<sim::SimDatasetOptions>();
  auto out = std::make_shared<std::string>();
  auto kinds = std::make_shared<std::string>("hall,corridor,office");
  auto families = std::make_shared<std::string>("tiles,marble,wood,plain");
  auto types = std::make_shared<std::string>("phone,wallet,box,bottle,cable,stool");
  auto sheet = std::make_shared<std::string>();
  CLI::App* cmd = sim.add_subcommand(
      "dataset",
      "Render an ORG-layout dataset (formats.md s.2-3) of indoor halls, corridors and offices with\n"
      "glossy floors whose mirror reflections of walls, doors, posters, pillars and people look like\n"
      "objects, and 1-4 small obstacles (2-30 cm) per sequence. Writes calibration.yaml (exactly the\n"
      "rendered camera and mount), an image and a label PNG per frame (0 unlabelled, 1 floor with its\n"
      "reflections, 2.. obstacle instances; same rays as the image), an object-id PNG per labelled\n"
      "frame (--no-object-ids: none), odometry (exact base poses, or with\n"
      "--odom-noise-*) and timestamp files (10 Hz), and ROOT/sim_<split>.json listing scenes and\n"
      "obstacles. Same options and seed: the same bytes. A root keeps one rig: a second split written\n"
      "into the same root reuses its calibration.yaml. For a held-out test split, give it other\n"
      "--floor-families / --obstacle-types / --scene-kinds and a --first-scene number apart.");
  cmd->add_option("--out", *out, "Dataset root to write (created if missing)")->required();
  cmd->add_option("--split", o->split, "Split: train or test")->capture_default_str();
  cmd->add_option("--scenes", o->scenes, "Number of scenes")->capture_default_str();
  cmd->add_option("--sequences", o->sequences, "Sequences per scene")->capture_default_str();
  cmd->add_option("--frames", o->frames, "Frames per sequence")->capture_default_str();
  cmd->add_option("--seed", o->seed, "Random seed (everything is drawn from it)")->capture_default_str();
  cmd->add_option("--first-scene", o->first_scene_number, "Number of the first scene (names NN_Kind_Family)")
      ->capture_default_str();
  cmd->add_option("--width", o->rig.width, "Image width (px); ORG's own images are 1920")->capture_default_str();
  cmd->add_option("--height", o->rig.height, "Image height (px); ORG's own images are 1080")->capture_default_str();
  cmd->add_option("--distortion", o->rig.distortion,
                  "Lens: none (pinhole-radtan, zero distortion), radtan or equidistant (random mild distortion)")
      ->capture_default_str();
  // The rig is drawn once per root, uniformly in these ranges (sim/rig.h).
  cmd->add_option("--camera-height-min", o->rig.min_height, "Lowest camera height above the floor (m) a root's rig is drawn from...")
      ->capture_default_str();
  cmd->add_option("--camera-height-max", o->rig.max_height, "...highest (ORG's robot: 0.16)")->capture_default_str();
  cmd->add_option("--camera-pitch-min", o->rig.min_pitch_deg, "Least downward camera pitch (deg)...")->capture_default_str();
  cmd->add_option("--camera-pitch-max", o->rig.max_pitch_deg, "...most (ORG's robot: about 3)")->capture_default_str();
  cmd->add_option("--fov-min", o->rig.min_fov_deg, "Narrowest horizontal field of view (deg)...")->capture_default_str();
  cmd->add_option("--fov-max", o->rig.max_fov_deg, "...widest (ORG's camera: 68)")->capture_default_str();
  cmd->add_option("--label-first", o->label_first,
                  "First labelled frame (1-based); later frames have a partner frame for the geometry")
      ->capture_default_str();
  cmd->add_option("--label-every", o->label_every, "Write a label for every k-th frame (1 = every frame)")
      ->capture_default_str();
  cmd->add_option("--reflection-min", o->scene.reflection_min, "Lowest floor reflection strength of a scene")
      ->capture_default_str();
  cmd->add_option("--reflection-max", o->scene.reflection_max, "Highest floor reflection strength of a scene")
      ->capture_default_str();
  cmd->add_option("--dim-probability", o->scene.dim_probability, "Share of dimly lit scenes")->capture_default_str();
  cmd->add_option("--glossy-probability", o->scene.glossy_probability,
                  "Share of scenes whose floor mirror is blurred (glossy)")
      ->capture_default_str();
  cmd->add_option("--max-gloss-roughness", o->scene.max_gloss_roughness,
                  "Largest gloss roughness (rad, std of the reflected ray's jitter; a glossy scene draws 0.3-1 x this)")
      ->capture_default_str();
  cmd->add_option("--scene-kinds", *kinds, "Scene kinds to draw from: hall,corridor,office")->capture_default_str();
  cmd->add_option("--floor-families", *families, "Floor families to draw from: tiles,marble,wood,plain")
      ->capture_default_str();
  cmd->add_option("--obstacle-types", *types, "Obstacle types to draw from: phone,wallet,box,bottle,cable,stool")
      ->capture_default_str();
  cmd->add_option("--min-obstacles", o->obstacles.min_count, "Fewest obstacles per sequence")->capture_default_str();
  cmd->add_option("--max-obstacles", o->obstacles.max_count, "Most obstacles per sequence")->capture_default_str();
  cmd->add_option("--odom-noise-translation", o->odom_noise_translation,
                  "Relative noise of each frame-to-frame translation in the written odometry (e.g. 0.05)")
      ->capture_default_str();
  cmd->add_option("--odom-noise-rotation", o->odom_noise_rotation,
                  "Noise (rad) of each frame-to-frame rotation in the written odometry (e.g. 0.011)")
      ->capture_default_str();
  cmd->add_option("--motion-blur", o->motion_blur, "Blur images with a k x k line kernel in a random direction (0 = off)")
      ->capture_default_str();
  cmd->add_option("--min-step", o->trajectory.min_step, "Slowest forward motion (m per frame)")->capture_default_str();
  cmd->add_option("--max-step", o->trajectory.max_step, "Fastest forward motion (m per frame)")->capture_default_str();
  cmd->add_option("--stop-probability", o->trajectory.stop_probability,
                  "Chance that a new path segment is a stop (stopped frames have no partner frame)")
      ->capture_default_str();
  cmd->add_option("--turn-probability", o->trajectory.turn_probability,
                  "Chance that a new path segment is a turn in place (no partner frame either)")
      ->capture_default_str();
  cmd->add_flag("--avoid-driving", o->trajectory.avoid_driving,
                "Turn away from walls along an arc at --min-step instead of in place, so that every frame moves\n"
                "(with --stop-probability 0 --turn-probability 0 nearly every frame then has a partner frame)");
  cmd->add_option("--noise", o->render.noise_sigma, "Sensor noise (grey levels, std)")->capture_default_str();
  cmd->add_flag("--object-ids,!--no-object-ids", o->write_object_ids,
               "Write a 16-bit object-id PNG beside every label (ROOT/objects/<split>/<scene>/\n"
               "<scene>_<seq>_<frame>_objectIds.png: 0 nothing, 1 floor, 2.. one id per wall, piece of\n"
               "furniture, part of a person or obstacle, the same in every frame of a sequence)")
      ->capture_default_str();
  auto randomize = std::make_shared<bool>(false);
  cmd->add_flag("--randomize-look", *randomize,
                "Randomise the look for data that transfers to other renderers and cameras: floor colour,\n"
                "texture size, reflection strength (0.05-0.85) and gloss (half the scenes, up to 0.05 rad);\n"
                "light level and colour, exposure (per sequence and per frame); white balance, vignetting,\n"
                "defocus, read and shot noise, JPEG (the ranges each knob's help gives). Knobs given too\n"
                "override it. Rooms, paths and obstacles stay those of the same seed without it.");
  auto kept = std::make_shared<std::vector<KeptOption>>(AddLookOptions(cmd, o));
  cmd->add_option("--contact-sheet", *sheet, "Also write a contact sheet PNG of the split to this path");
  cmd->callback([o, out, kinds, families, types, sheet, randomize, kept] {
    o->out = *out;
    if (*randomize) {
      sim::SimDatasetOptions randomized = *o;
      randomized.RandomizeLook();
      for (const KeptOption& k : *kept) {
        if (k.option->count() > 0) k.copy(randomized, *o);
      }
      *o = randomized;
    }
    o->scene.kinds = ParseList(*kinds, sim::SceneKindFromString, "--scene-kinds");
    o->scene.floor_families = ParseList(*families, sim::FloorFamilyFromString, "--floor-families");
    o->obstacles.types = ParseList(*types, sim::ObstacleTypeFromString, "--obstacle-types");
    o->progress.quiet = GetVerbosity() == Verbosity::kQuiet;
    sim::RunSimDatasetImpl(*o);
    if (!sheet->empty()) {
      sim::ContactSheetOptions c;
      c.split = o->split;
      sim::RunContactSheetImpl(o->out, *sheet, c);
    }
  });
}

void AddContactSheetCommand(CLI::App& sim) {
  auto o = std::make_shared<sim::ContactSheetOptions>();
  auto root = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  CLI::App* cmd = sim.add_subcommand(
      "contact-sheet",
      "Write a PNG grid of thumbnails of a dataset root: for evenly spaced labelled frames of each\n"
      "sequence, the image and the image with its label drawn over it (floor green, obstacles red with\n"
      "a yellow outline), named scene/seq #frame.");
  cmd->add_option("root", *root, "Dataset root")->required();
  cmd->add_option("-o,--out", *out, "PNG to write")->required();
  cmd->add_option("--split", o->split, "Only this split (train or test); default: all");
  cmd->add_option("--frames-per-sequence", o->frames_per_sequence, "Frames shown per sequence")->capture_default_str();
  cmd->add_option("--thumb-width", o->thumb_width, "Width of one thumbnail (px)")->capture_default_str();
  cmd->add_option("--columns", o->columns, "Image+overlay pairs per row")->capture_default_str();
  cmd->add_option("--max-sequences", o->max_sequences, "Show at most this many sequences")->capture_default_str();
  cmd->callback([o, root, out] { sim::RunContactSheetImpl(*root, *out, *o); });
}

void AddCalibRecordingCommands(CLI::App& sim) {
  {
    auto o = std::make_shared<sim::SimCalibIntrinsicsOptions>();
    auto target = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    CLI::App* cmd = sim.add_subcommand(
        "calib-intrinsics",
        "Render views of a calibration board (Kalibr target.yaml: AprilGrid with tag36h11 tags and\n"
        "Kalibr's 2-bit border, or checkerboard) at varied poses by a camera of known intrinsics and\n"
        "random mild distortion. Writes OUT/images/view_NNNN.png, OUT/target.yaml and\n"
        "OUT/ground_truth.json (camera, every view's T_camera_target and the true pixel of every\n"
        "target point; the whole board is inside every view). Edges are anti-aliased.");
    cmd->add_option("--target", *target, "Kalibr target.yaml")->required();
    cmd->add_option("--out", *out, "Folder to write")->required();
    cmd->add_option("--views", o->views, "Number of views")->capture_default_str();
    cmd->add_option("--model", o->model, "Camera model: pinhole-radtan or pinhole-equidistant")->capture_default_str();
    cmd->add_option("--width", o->width, "Image width (px)")->capture_default_str();
    cmd->add_option("--height", o->height, "Image height (px)")->capture_default_str();
    cmd->add_option("--hfov", o->hfov_deg, "Horizontal field of view (deg)")->capture_default_str();
    cmd->add_option("--samples", o->samples_per_axis, "Anti-aliasing: rays per pixel along each axis")
        ->capture_default_str();
    cmd->add_option("--edge-samples", o->edge_samples_per_axis,
                    "Anti-aliasing on pixels an edge crosses: rays per pixel along each axis (0: as --samples)")
        ->capture_default_str();
    cmd->add_option("--blur", o->blur_sigma_px, "Lens blur: Gaussian sigma (px, 0: none)")->capture_default_str();
    cmd->add_option("--noise", o->noise_sigma, "Sensor noise (grey levels, std)")->capture_default_str();
    cmd->add_option("--seed", o->seed, "Random seed")->capture_default_str();
    cmd->callback([o, target, out] {
      o->target = *target;
      o->out = *out;
      o->progress.quiet = GetVerbosity() == Verbosity::kQuiet;
      sim::RunSimCalibIntrinsicsImpl(*o);
    });
  }
  {
    auto o = std::make_shared<sim::SimCalibOdomOptions>();
    auto target = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    CLI::App* cmd = sim.add_subcommand(
        "calib-odom",
        "Render a robot drive for odometry-camera calibration: in-place turns facing an AprilGrid (or\n"
        "checkerboard) mounted on a wall, whole spins in place (left, right; they pin the wheel base),\n"
        "then arcs driven towards and away from the board with the heading swinging both ways (the\n"
        "whole board stays in view), as an ORG-layout root (split train, scene 00_CalibDrive,\n"
        "seq 001). Wheel angles (with slip and encoder quantisation) go to\n"
        "odometry/train/00_CalibDrive/00_CalibDrive_001_wheels.txt; the odometry file integrates\n"
        "them with the nominal wheels.\n"
        "OUT/calibration.yaml holds the true intrinsics and a nominal level mount at the true camera\n"
        "height (to be calibrated by 'org calib odom-camera'); OUT/ground_truth.json the true\n"
        "T_base_camera, T_odom_target, exact poses and which frames see the whole board.");
    cmd->add_option("--target", *target, "Kalibr target.yaml of the wall board")->required();
    cmd->add_option("--out", *out, "Dataset root to write")->required();
    cmd->add_option("--frames", o->frames, "Frames to render, the spins' included")->capture_default_str();
    cmd->add_option("--spins", o->spins, "Whole turns in place, alternating left and right (0: none)")
        ->capture_default_str();
    cmd->add_option("--spin-rate", o->spin_rate, "Turn rate of the spins (rad/s; the drive runs at 10 frames/s)")
        ->capture_default_str();
    cmd->add_option("--width", o->width, "Image width (px)")->capture_default_str();
    cmd->add_option("--height", o->height, "Image height (px)")->capture_default_str();
    cmd->add_option("--hfov", o->hfov_deg, "Horizontal field of view (deg)")->capture_default_str();
    cmd->add_option("--distortion", o->distortion, "Lens: none, radtan or equidistant")->capture_default_str();
    cmd->add_option("--speed", o->speed, "Peak speed of the arcs (m/s)")->capture_default_str();
    cmd->add_option("--odom-noise-translation", o->odom_noise_translation,
                    "Relative noise of each frame-to-frame translation")
        ->capture_default_str();
    cmd->add_option("--odom-noise-rotation", o->odom_noise_rotation, "Noise of each frame-to-frame rotation (rad)")
        ->capture_default_str();
    cmd->add_option("--wheel-param-error", o->wheel_param_error,
                    "Relative std of the true wheel radii and wheel base against the nominal ones")
        ->capture_default_str();
    cmd->add_option("--edge-samples", o->edge_samples_per_axis,
                    "Anti-aliasing: rays per pixel along each axis on pixels an edge crosses (0: one ray per pixel)")
        ->capture_default_str();
    cmd->add_option("--encoder-ticks", o->encoder_ticks_per_rev,
                    "Encoder ticks per wheel revolution the written wheel angles are quantised to (0: none)")
        ->capture_default_str();
    cmd->add_option("--seed", o->seed, "Random seed: the room, the rig, its true wheels and the drive")
        ->capture_default_str();
    cmd->add_option("--noise-seed", o->noise_seed,
                    "Seed of the odometry and sensor noise (0: from --seed); another value is another recording "
                    "of the same rig")
        ->capture_default_str();
    cmd->callback([o, target, out] {
      o->target = *target;
      o->out = *out;
      o->progress.quiet = GetVerbosity() == Verbosity::kQuiet;
      sim::RunSimCalibOdomImpl(*o);
    });
  }
  {
    auto o = std::make_shared<sim::SimGroundPairsOptions>();
    auto out = std::make_shared<std::string>();
    CLI::App* cmd = sim.add_subcommand(
        "ground-pairs",
        "Render two floor images at two robot poses in a tiled hall and write OUT/ground_pairs.yaml\n"
        "(formats.md s.6) with floor points seen in both images (true correspondences plus pixel\n"
        "noise) and both poses, OUT/calibration.yaml (the true camera and mount) and\n"
        "OUT/ground_truth.json (the true ground plane, noise-free pairs, the floor points).");
    cmd->add_option("--out", *out, "Folder to write")->required();
    cmd->add_option("--points", o->points, "Number of point pairs")->capture_default_str();
    cmd->add_option("--pixel-noise", o->pixel_noise, "Noise on every pixel coordinate (px, std)")->capture_default_str();
    cmd->add_option("--width", o->width, "Image width (px)")->capture_default_str();
    cmd->add_option("--height", o->height, "Image height (px)")->capture_default_str();
    cmd->add_option("--hfov", o->hfov_deg, "Horizontal field of view (deg)")->capture_default_str();
    cmd->add_option("--distortion", o->distortion, "Lens: none, radtan or equidistant")->capture_default_str();
    cmd->add_option("--seed", o->seed, "Random seed")->capture_default_str();
    cmd->callback([o, out] {
      o->out = *out;
      sim::RunSimGroundPairsImpl(*o);
    });
  }
}

}  // namespace

void AddSimCommands(CLI::App& root) {
  CLI::App* sim = root.add_subcommand("sim", "Render data with exact ground truth: datasets and calibration recordings");
  sim->require_subcommand(1);
  AddDatasetCommand(*sim);
  AddContactSheetCommand(*sim);
  AddCalibRecordingCommands(*sim);
}

}  // namespace org::apps
