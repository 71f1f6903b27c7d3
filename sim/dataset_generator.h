#pragma once

// `org sim dataset`: a whole ORG-layout dataset (formats.md s.2-3) rendered
// from a seed.
//
//   ROOT/calibration.yaml                     one rig for the root
//   ROOT/image|gtCoarse_Segmentation|odometry|timestamp/<split>/<scene>/...
//   ROOT/objects/<split>/<scene>/...          16-bit object ids of every labelled
//                                             frame (capture/dataset/object_ids.h)
//   ROOT/sim_<split>.json                     what was generated (scenes,
//                                             floor families, reflection
//                                             strengths, obstacles per sequence;
//                                             with a randomised look what
//                                             was drawn per scene, sequence
//                                             and frame)
//
// Seeds: the rig comes from (seed), scene s of a split from (seed, split, s),
// sequence q from (seed, split, s, q): the same options give the same bytes,
// and a train and a test split made with the same seed share the rig but
// not the scenes. If ROOT/calibration.yaml already exists (another split was
// generated there before), its rig is reused so the root keeps one rig; an
// image size that disagrees with it is an error. The look (LookOptions) is
// drawn from generators of its own, from (seed, split, scene) and (seed,
// split, scene, sequence): turning it on changes no room, path or obstacle.
//
// Held-out test splits: choose scene kinds, floor families and obstacle
// types per split (e.g. train: tiles,wood + box,bottle,phone; test: marble,
// plain + cable,stool,wallet), and number the test scenes apart
// (first_scene_number). Defaults: every kind, family and type.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/progress.h"
#include "sim/look_randomization.h"
#include "sim/renderer.h"
#include "sim/rig.h"
#include "sim/scene_generator.h"
#include "sim/trajectory.h"

namespace org::sim {

struct SimDatasetOptions {
  std::filesystem::path out;           // dataset root (created if missing)
  std::string split = "train";         // "train" or "test"
  int scenes = 2;                      // scenes in this split
  int sequences = 2;                   // sequences per scene
  int frames = 30;                     // frames per sequence
  uint64_t seed = 1;
  int first_scene_number = 1;          // scene names count from here ("01_Hall_Tiles")
  int label_every = 1;                 // label frames f, f+k, ... (1 = every frame)
  int label_first = 1;                 // f: the first labelled frame (a later one has a partner frame)
  double frame_rate = 10.0;            // Hz: frame and odometry times
  double odom_noise_translation = 0.0;  // relative noise of each frame-pair translation (0.05 = 5 %)
  double odom_noise_rotation = 0.0;     // rad of noise on each frame-pair rotation (e.g. 0.011)
  int motion_blur = 0;                  // k of a k x k line blur, random direction per frame (0 = off)
  bool write_object_ids = true;         // an object-id PNG beside every label written
  RigOptions rig;                       // image size (default 640x360), distortion, mount ranges
  SceneGeneratorOptions scene;          // kinds, floor families, reflection range 0.1-0.7
  ObstacleOptions obstacles;            // types, 1-4 per sequence
  TrajectoryOptions trajectory;         // speed 2-10 cm/frame, turns, stops (frames set from above)
  RenderOptions render;                 // one ray per pixel, sensor noise 1 grey level
  LookOptions look;                     // randomised look (floor, lights, camera); neutral by default
  ProgressOptions progress;

  bool Check(std::string* why) const;
  // The `--randomize-look` set: look = RandomizedLook(rig.width).
  void RandomizeLook() { look = RandomizedLook(rig.width); }
};

struct SimDatasetSummary {
  int scenes = 0;
  int sequences = 0;
  int frames = 0;
  int labels = 0;
  int obstacles = 0;
  double seconds = 0.0;
  uintmax_t bytes = 0;  // size of the files written
  std::vector<std::string> scene_names;
};

// Generates the split; throws org::UsageError on bad options.
SimDatasetSummary GenerateDataset(const SimDatasetOptions& options);

// The command's body: GenerateDataset plus the summary line on the log.
int RunSimDatasetImpl(const SimDatasetOptions& options);

}  // namespace org::sim
