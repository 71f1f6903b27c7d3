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
//     The colour is averaged over samples_per_axis^2 rays per pixel, and over
//     edge_samples_per_axis^2 on pixels an edge crosses, so edges are the
//     pixel's box filter of the board, then blurred by a Gaussian of
//     blur_sigma_px (a lens is never perfectly sharp, and corner refinement
//     needs a few pixels of gradient). Two of every three views put the
//     board in an image corner, in turn, so the distortion is observed there.
// (b) `org sim calib-odom`: a differential-drive robot in a room with the
//     board on a wall, in the ORG layout (split train, scene 00_CalibDrive,
//     seq 001). The drive stays in front of the board, the heading within
//     the angle that keeps the whole board in the image: in-place turns left
//     and right, then arcs driven forwards towards the board and backwards
//     away from it while the heading swings both ways. Every step is an exact
//     arc of the wheel model (calib/wheel_odometry.h); the true wheels differ
//     from the nominal ones by wheel_param_error; the wheel angles get slip
//     noise and encoder quantisation and are written to
//     odometry/train/00_CalibDrive/00_CalibDrive_001_wheels.txt; the
//     odometry file integrates those angles with the nominal wheels.
//       DIR/calibration.yaml: the true intrinsics, a NOMINAL mount (the true
//       height, no pitch or roll) and the nominal wheels for the tool to correct,
//       DIR/target.yaml, DIR/ground_truth.json: T_base_camera (true),
//       T_odom_target, camera, noise levels, true and nominal wheels, exact
//       base poses per frame and whether the whole board is in view.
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
  int edge_samples_per_axis = 10;    // ... and on pixels an edge crosses (0: no refinement)
  double noise_sigma = 1.0;          // sensor noise (grey levels)
  double blur_sigma_px = 0.7;        // lens blur (Gaussian, px; 0: none)
  uint64_t seed = 1;
  ProgressOptions progress;
  bool Check(std::string* why) const;
};

struct SimCalibOdomOptions {
  std::filesystem::path target;      // Kalibr target.yaml of the wall board
  std::filesystem::path out;         // dataset root to write
  int frames = 240;                  // all of them, spins included
  int width = 640;
  int height = 480;
  std::string distortion = "none";   // none | radtan | equidistant
  int spins = 2;                     // whole turns in place (left, right, ...): they pin the wheel base
  double spin_rate = 1.5;            // rad/s of the spins
  double hfov_deg = 70.0;
  double speed = 0.15;               // m/s, peak speed of the arcs
  double frame_rate = 10.0;          // Hz
  double odom_noise_translation = 0.01;  // relative, per frame pair
  double odom_noise_rotation = 0.002;    // rad, per frame pair
  double wheel_param_error = 0.005;  // relative std of the true wheel radii and base vs nominal
  int encoder_ticks_per_rev = 4096;  // wheel-angle quantisation (0: none)
  int edge_samples_per_axis = 4;     // anti-aliasing rays per axis on pixels an edge crosses (0: none).
                                     // Corner RMS 0.41 / 0.23 / 0.15 / 0.11 px at 0 / 2 / 3 / 4 (4: ~2.4x
                                     // the time of 0); the aliasing of 0 is the same in every recording of
                                     // a rig and biased the calibrated yaw by 0.18 deg
  uint64_t seed = 1;                 // the room, rig, true wheels and drive
  uint64_t noise_seed = 0;           // odometry and sensor noise (0: from `seed`); another
                                     // noise_seed is another recording of the same rig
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
  int frames_with_target = 0;        // calib-odom: frames that see the whole board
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
