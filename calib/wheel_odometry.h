#pragma once

// Differential-drive wheel odometry: wheel rotation angles -> planar motion,
// and the optional per-frame wheel-angle file of a recording.
//
// Model (Censi, Franchi, Marchionni, Oriolo 2013): over one step the wheels
// turn by dl, dr (rad) at constant rate; with wheel radii rl, rr and wheel
// base b the base moves along an arc,
//
//   ds = (rl dl + rr dr) / 2,    dth = (rr dr - rl dl) / b,
//   dx = ds sinc(dth / 2) cos(dth / 2),   dy = ds sinc(dth / 2) sin(dth / 2)
//
// in the frame of the base at the start of the step. The rotation is linear
// in J = (J21, J22) = (-rl / b, rr / b): dth = J21 dl + J22 dr, and for fixed
// J the translation is linear in b (rl = -J21 b, rr = J22 b), which is what
// the closed-form calibration uses.
//
// Wheel-angle file (an extension of formats.md s.2, optional; written by the
// simulator and by recorders that log encoders):
//   ROOT/odometry/<split>/<scene>/<scene>_<seq>_wheels.txt
//   one line per image: frame name, time (s), left and right wheel angle (rad,
//   cumulative, unwrapped); '#' starts a comment line.

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "capture/dataset/sequence.h"
#include "core/calibration_bundle.h"
#include "core/rigid3.h"

namespace org::calib {

struct WheelAngleRecord {
  std::string frame_name;
  double time = 0.0;        // s
  double left_rad = 0.0;    // cumulative left wheel angle
  double right_rad = 0.0;   // cumulative right wheel angle
};

// Path of a sequence's wheel-angle file (may not exist).
std::filesystem::path WheelAnglesPath(const SequencePaths& paths);
// Reads the file; errors name the file and line (column count, numbers).
std::vector<WheelAngleRecord> ReadWheelAnglesFile(const std::filesystem::path& path);
void WriteWheelAnglesFile(const std::filesystem::path& path, const std::vector<WheelAngleRecord>& records);

// One step of the arc model: (dx, dy, dth) of the base in its start frame.
template <typename T>
void DiffDriveStep(const T& rl, const T& rr, const T& b, double dl, double dr, T* dx, T* dy, T* dth) {
  using std::abs;
  using std::cos;
  using std::sin;
  const T ds = (rl * dl + rr * dr) / 2.0;
  *dth = (rr * dr - rl * dl) / b;
  const T half = *dth / 2.0;
  const T sinc = abs(half) < 1e-9 ? T(1.0) - half * half / 6.0 : sin(half) / half;
  *dx = ds * sinc * cos(half);
  *dy = ds * sinc * sin(half);
}

// Composes steps: the planar motion (x, y, th) of base_i_from_base_j after the
// increments (dl_k, dr_k), k over the steps from frame i to frame j.
template <typename T>
void IntegrateDiffDrive(const T& rl, const T& rr, const T& b, const std::vector<Eigen::Vector2d>& steps, T* x,
                        T* y, T* th) {
  using std::cos;
  using std::sin;
  *x = T(0.0);
  *y = T(0.0);
  *th = T(0.0);
  for (const Eigen::Vector2d& s : steps) {
    T dx, dy, dth;
    DiffDriveStep(rl, rr, b, s.x(), s.y(), &dx, &dy, &dth);
    *x += cos(*th) * dx - sin(*th) * dy;
    *y += sin(*th) * dx + cos(*th) * dy;
    *th += dth;
  }
}

// The planar motion as a Rigid3 (base_i_from_base_j).
Rigid3 IntegrateDiffDrive(const WheelOdometryParams& params, const std::vector<Eigen::Vector2d>& steps);

}  // namespace org::calib
