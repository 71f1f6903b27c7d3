// org sim dataset | contact-sheet | calib-intrinsics | calib-odom | ground-pairs:
// rendered data with exact ground truth (sim/).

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
  cmd->add_option("--noise", o->render.noise_sigma, "Sensor noise (grey levels, std)")->capture_default_str();
  cmd->add_flag("--object-ids,!--no-object-ids", o->write_object_ids,
               "Write a 16-bit object-id PNG beside every label (ROOT/objects/<split>/<scene>/\n"
               "<scene>_<seq>_<frame>_objectIds.png: 0 nothing, 1 floor, 2.. one id per wall, piece of\n"
               "furniture, part of a person or obstacle, the same in every frame of a sequence)")
      ->capture_default_str();
  cmd->add_option("--contact-sheet", *sheet, "Also write a contact sheet PNG of the split to this path");
  cmd->callback([o, out, kinds, families, types, sheet] {
    o->out = *out;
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
