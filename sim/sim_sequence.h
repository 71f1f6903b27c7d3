#pragma once

// In-process rendering of one small sequence with exact ground truth: what
// the tests of the detector, the calibration and the tools call when they
// need "a tiny sequence with one obstacle and a strong reflection" without
// going through the disk.
//
//   org::sim::SimSequenceSpec spec;          // 320x180, 8 frames, corridor,
//   spec.obstacles = {ObstacleType::kBox};   // tiles, reflection 0.6, one box
//   org::sim::SimSequence seq = org::sim::RenderSimSequence(spec);
//   seq.images[i]   8-bit BGR, seq.labels[i] 8-bit (0/1/2..),
//   seq.object_ids[i] 16-bit per-object ids (sim/scene.h),
//   seq.odom_from_base[i] exact base poses, seq.odometry[i] as written
//   (noisy if asked), seq.calibration the bundle (camera, T_base_camera,
//   ground plane), seq.scene the scene (for projecting known points).
//   org::sim::WriteSimSequence(seq, root, {"test", seq.scene_name, "001"});
//
// Motion: the base starts at the drive area's start, facing +x, and moves
// `step` metres per frame while turning `yaw_rate` rad per frame. The
// obstacles are placed `obstacle_distance` ahead of the first camera
// position, spread laterally around `obstacle_lateral`. Floor markers
// (for geometry tests) are discs of `marker_radius` and colour
// `marker_color` painted on the floor at the given world (x, y).

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "capture/dataset/sequence.h"
#include "core/calibration_bundle.h"
#include "sim/renderer.h"
#include "sim/scene.h"
#include "sim/scene_generator.h"

namespace org::sim {

struct SimSequenceSpec {
  int width = 320;                     // image size (px)
  int height = 180;
  std::string distortion = "none";     // none | radtan | equidistant
  double hfov_deg = 68.0;              // horizontal field of view
  double camera_height = 0.6;          // m
  double pitch_deg = 20.0;             // downward
  double roll_deg = 0.0;
  int frames = 8;
  double step = 0.05;                  // m per frame, forward
  double yaw_rate = 0.0;               // rad per frame
  double frame_rate = 10.0;            // Hz
  SceneKind kind = SceneKind::kCorridor;
  FloorFamily floor = FloorFamily::kTiles;
  double reflection_strength = 0.6;    // floor mirror strength (0..0.9)
  double gloss_roughness = 0.0;        // 0 = sharp mirror
  bool dim = false;                    // dim lighting
  std::vector<ObstacleType> obstacles = {ObstacleType::kBox};
  double obstacle_distance = 2.0;      // m ahead of the first camera
  double obstacle_lateral = 0.0;       // m, to the left (+) of the path
  std::vector<Eigen::Vector2d> floor_markers;  // world (x, y) of marker discs
  double marker_radius = 0.015;        // m
  Eigen::Vector3f marker_color{1.0f, 0.0f, 1.0f};
  double odom_noise_translation = 0.0;  // relative (0.05 = 5 %)
  double odom_noise_rotation = 0.0;     // rad per frame pair
  int motion_blur = 0;                  // k of the k x k line kernel (0 = off)
  RenderOptions render;                 // noise, samples per pixel
  uint64_t seed = 1;
  // Number in the scene's name "NN_Kind_Family" (0..99); -1: 1 + seed % 99,
  // so sequences rendered with different seeds into one root get different
  // scene folders.
  int scene_number = -1;

  bool Check(std::string* why) const;
};

struct SimSequence {
  std::string scene_name;
  CalibrationBundle calibration;
  std::vector<Rigid3> odom_from_base;  // exact poses, one per frame
  std::vector<Rigid3> odometry;        // the poses written (noisy when asked)
  std::vector<double> times;           // s
  std::vector<cv::Mat> images;         // 8-bit BGR
  std::vector<cv::Mat> labels;         // 8-bit: 0 background, 1 floor, >= 2 obstacle
  std::vector<cv::Mat> object_ids;     // 16-bit: 0 nothing, 1 floor, >= 2 per object (not written)
  std::vector<ObstacleInfo> obstacles;
  Scene scene;                         // with BVH built

  Rigid3 OdomFromCamera(size_t i) const { return odom_from_base[i] * calibration.base_from_camera; }
};

// Renders the spec's sequence in memory.
SimSequence RenderSimSequence(const SimSequenceSpec& spec);

// Writes it in the ORG layout under `root` (formats.md s.2), with
// calibration.yaml at the root when `write_calibration`. Labels of frames
// 1, 1 + k, 1 + 2k, ... are written (k = label_every; 1 = all).
void WriteSimSequence(const SimSequence& sequence, const std::filesystem::path& root, const SequenceId& id,
                      bool write_calibration = true, int label_every = 1);

// Odometry rows for poses and times (velocities by finite differences, in
// the base frame), named after the sequence's frames.
std::vector<OdometryRecord> MakeOdometryRecords(const SequenceId& id, const std::vector<Rigid3>& poses,
                                                const std::vector<double>& times);

}  // namespace org::sim
