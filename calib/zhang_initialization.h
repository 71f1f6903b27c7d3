#pragma once

// Closed-form initial intrinsics from views of a planar target (Zhang 2000,
// "A flexible new technique for camera calibration"), never NaN.
//
// Each view gives a homography H = K [r1 r2 t] (target z = 0 plane to
// pixels, distortion ignored). With B = K^-T K^-1 (symmetric, 6 unknowns b),
// orthonormality of r1, r2 gives two linear constraints per view:
//   h1^T B h2 = 0,   h1^T B h1 - h2^T B h2 = 0,
// plus a zero-skew row (B12 = 0). b is the smallest right singular vector of
// the stacked system; K follows from B's Cholesky-like closed form. Pixels
// are first normalised (centred, scaled by 1/max(w, h)) for conditioning.
//
// Guards, in order (each fallback adds a warning):
//   1. full Zhang (>= 3 views): accepted when B is definite, the focal
//      lengths are finite, positive and within [0.1, 20] x max(w, h), and the
//      principal point lies within the image;
//   2. principal point fixed at the image centre, fx, fy solved from the
//      same constraints (2 unknowns, >= 1 view), same acceptance test;
//   3. a guess: fx = fy = max(w, h) (about 53 degrees of horizontal view),
//      principal point at the centre.
// Poses come from H: [r1 r2 t] = K^-1 H / |K^-1 h1|, orthonormalised, then
// refined by PnP (calib/target_view_pose.h).

#include <optional>
#include <string>
#include <vector>

#include "calib/corner_observations.h"
#include "core/camera_model.h"
#include "core/rigid3.h"

namespace org::calib {

enum class ZhangMethod { kFull, kCentredPrincipalPoint, kGuess };
std::string ZhangMethodToString(ZhangMethod method);

struct ZhangInitialization {
  CameraModel camera;  // distortion all zeros (model's size)
  ZhangMethod method = ZhangMethod::kGuess;
  // Per view (same order as the input); nullopt where PnP failed.
  std::vector<std::optional<Rigid3>> camera_from_target;
  std::vector<std::string> warnings;
};

// Views need >= 4 corners with target z = 0. `type` only sets the model
// (and the size of the zero distortion vector).
ZhangInitialization InitializeIntrinsicsZhang(const std::vector<TargetView>& views, int width, int height,
                                              CameraModelType type, int num_distortion);

// Homography target (x, y) -> pixel of one view (DLT on normalised points);
// nullopt with fewer than 4 corners or a degenerate configuration.
std::optional<Eigen::Matrix3d> TargetHomography(const TargetView& view);

}  // namespace org::calib
