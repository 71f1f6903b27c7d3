#pragma once

// Differential-drive wheel odometry: wheel rotation angles -> planar motion.
// (The per-frame wheel-angle file of a recording: capture/dataset/wheel_angles.h.)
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

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "capture/dataset/wheel_angles.h"
#include "core/calibration_bundle.h"
#include "core/rigid3.h"

namespace org::calib {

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
