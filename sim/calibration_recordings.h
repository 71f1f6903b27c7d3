#pragma once

// Calibration recordings with known answers (issue 3 item 5), each folder
// with a ground_truth.json:
//
// (a) `org sim calib-intrinsics`: N views of a board (target.yaml: AprilGrid
//     or checkerboard, drawn as capture/dataset/calibration_target.h lays it
//     out) at varied poses, by a camera of known intrinsics and distortion.
//       DIR/images/view_NNNN.png, DIR/target.yaml,
//       DIR/ground_truth.json: camera {model, width, height, fx, fy, cx, cy,
//       distortion}, views [{image, T_camera_target {rotation (9, row-major),
//       translation}, corners [[point index, u, v], ...]}] (all target points,
//       every one inside the image).
//     The colour is averaged over samples_per_axis^2 rays per pixel, so edges
//     are anti-aliased as a real lens would blur them.
// (b) `org sim calib-odom`: a robot drive (in-place turns facing the board,
//     then figure eights) in a room with the board on a wall, in the ORG
//     layout (split train, scene 00_CalibDrive, seq 001), with wheel-odometry
//     noise on the written odometry.
//       DIR/calibration.yaml: the true intrinsics, a NOMINAL mount (the true
//       height, no pitch or roll) for the tool to correct,
//       DIR/target.yaml, DIR/ground_truth.json: T_base_camera (true),
//       T_odom_target, camera, noise levels, exact base poses per frame.
// (c) `org sim ground-pairs`: two floor images at two robot poses and
//       DIR/ground_pairs.yaml (formats.md s.6) of floor points seen in both
//       (true correspondences plus N(0, pixel_noise) on each coordinate),
//       DIR/calibration.yaml (true camera and mount), DIR/ground_truth.json:
//       the true ground plane {normal, distance}, noise-free pixel pairs and
//       their floor points (odometry frame).

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/progress.h"

namespace org::sim {

struct SimCalibIntrinsicsOptions {
  std::filesystem::path target;      // Kalibr target.yaml
  std::filesystem::path out;         // folder to write
  int views = 20;
  std::string model = "pinhole-radtan";  // or pinhole-equidistant
  int width = 640;
  int height = 480;
  double hfov_deg = 70.0;
  int samples_per_axis = 3;          // anti-aliasing rays per pixel axis
  double noise_sigma = 1.0;          // sensor noise (grey levels)
  uint64_t seed = 1;
  ProgressOptions progress;
  bool Check(std::string* why) const;
};

struct SimCalibOdomOptions {
  std::filesystem::path target;      // Kalibr target.yaml of the wall board
  std::filesystem::path out;         // dataset root to write
  int frames = 160;
  int width = 640;
  int height = 480;
  std::string distortion = "none";   // none | radtan | equidistant
  double hfov_deg = 70.0;
  double speed = 0.15;               // m/s along the figure eights
  double frame_rate = 10.0;          // Hz
  double odom_noise_translation = 0.01;  // relative, per frame pair
  double odom_noise_rotation = 0.002;    // rad, per frame pair
  uint64_t seed = 1;
  ProgressOptions progress;
  bool Check(std::string* why) const;
};

struct SimGroundPairsOptions {
  std::filesystem::path out;         // folder to write
  int points = 12;                   // floor point pairs
  double pixel_noise = 0.5;          // px, std on every coordinate
  int width = 640;
  int height = 360;
  std::string distortion = "none";
  double hfov_deg = 68.0;
  uint64_t seed = 1;
  bool Check(std::string* why) const;
};

struct SimRecordingSummary {
  int images = 0;
  double seconds = 0;
  std::filesystem::path ground_truth;
};

SimRecordingSummary SimulateCalibIntrinsics(const SimCalibIntrinsicsOptions& options);
SimRecordingSummary SimulateCalibOdom(const SimCalibOdomOptions& options);
SimRecordingSummary SimulateGroundPairs(const SimGroundPairsOptions& options);

// The command bodies: the above plus a summary line on the log.
int RunSimCalibIntrinsicsImpl(const SimCalibIntrinsicsOptions& options);
int RunSimCalibOdomImpl(const SimCalibOdomOptions& options);
int RunSimGroundPairsImpl(const SimGroundPairsOptions& options);

}  // namespace org::sim
