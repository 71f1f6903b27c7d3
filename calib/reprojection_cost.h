#pragma once

// Ceres reprojection residuals of target corners, and templated versions of
// core/camera_model.h's projection for automatic differentiation.
//
// Parameters of one camera, in one block ("intrinsics"):
//   [fx, fy, cx, cy, d_0 .. d_{n-1}]
// with d the model's distortion (radtan: k1 k2 p1 p2 [k3]; equidistant:
// k1 k2 k3 k4), n = IntrinsicsBlockSize(...) - 4.
// Pose of one view: camera_from_target as [angle-axis (3), translation (3)]:
//   p_in_cam = R(aa) p_in_target + t.
// Residual (2): Project(p_in_cam) - observed pixel, in pixels.
//
// ProjectNormalized<T> reproduces CameraModel::Distort exactly, including the
// equidistant model's r -> 0 limit (identity below r = 1e-12), so that the
// solver minimises the error of the model that the rest of the suite uses.

#include <cmath>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Core>

#include "core/camera_model.h"

namespace org::calib {

// Number of doubles in the intrinsics block for a model with `num_distortion`
// coefficients (4 + num_distortion).
inline int IntrinsicsBlockSize(int num_distortion) { return 4 + num_distortion; }

// Packs / unpacks a CameraModel into the intrinsics block. Pack pads the
// distortion with zeros up to num_distortion.
std::vector<double> PackIntrinsics(const CameraModel& camera, int num_distortion);
CameraModel UnpackIntrinsics(const double* block, int num_distortion, CameraModelType type, int width,
                             int height);

// Distortion of normalised coordinates (x, y) -> (xd, yd), as CameraModel::Distort.
template <typename T>
void DistortNormalized(CameraModelType type, const T* d, int num_distortion, const T& x, const T& y, T* xd,
                       T* yd) {
  auto coef = [&](int i) { return i < num_distortion ? d[i] : T(0.0); };
  if (num_distortion == 0) {
    *xd = x;
    *yd = y;
    return;
  }
  if (type == CameraModelType::kPinholeRadtan) {
    const T k1 = coef(0), k2 = coef(1), p1 = coef(2), p2 = coef(3), k3 = coef(4);
    const T r2 = x * x + y * y;
    const T radial = T(1.0) + r2 * (k1 + r2 * (k2 + r2 * k3));
    *xd = x * radial + T(2.0) * p1 * x * y + p2 * (r2 + T(2.0) * x * x);
    *yd = y * radial + p1 * (r2 + T(2.0) * y * y) + T(2.0) * p2 * x * y;
    return;
  }
  const T k1 = coef(0), k2 = coef(1), k3 = coef(2), k4 = coef(3);
  const T r2 = x * x + y * y;
  using std::atan;
  using std::sqrt;
  if (r2 < T(1e-24)) {  // r < 1e-12: identity, as CameraModel
    *xd = x;
    *yd = y;
    return;
  }
  const T r = sqrt(r2);
  const T th = atan(r);
  const T th2 = th * th;
  const T poly = T(1.0) + th2 * (k1 + th2 * (k2 + th2 * (k3 + th2 * k4)));
  const T scale = th * poly / r;
  *xd = scale * x;
  *yd = scale * y;
}

// Intrinsics block + point in the camera frame -> pixel.
template <typename T>
void ProjectWithIntrinsics(CameraModelType type, const T* intrinsics, int num_distortion, const T* p_in_cam,
                           T* pixel) {
  const T x = p_in_cam[0] / p_in_cam[2];
  const T y = p_in_cam[1] / p_in_cam[2];
  T xd, yd;
  DistortNormalized(type, intrinsics + 4, num_distortion, x, y, &xd, &yd);
  pixel[0] = intrinsics[0] * xd + intrinsics[2];
  pixel[1] = intrinsics[1] * yd + intrinsics[3];
}

// Residual of one corner for autodiff, for a fixed number of distortion
// coefficients (MakeCornerCost instantiates 0, 4 and 5).
template <int kNumDistortion>
struct CornerReprojectionError {
  CornerReprojectionError(CameraModelType type, const Eigen::Vector3d& p_in_target, const Eigen::Vector2d& pixel)
      : type(type), p_in_target(p_in_target), observed(pixel) {}

  template <typename T>
  bool operator()(const T* intrinsics, const T* pose, T* residual) const {
    const T p[3] = {T(p_in_target.x()), T(p_in_target.y()), T(p_in_target.z())};
    T p_in_cam[3];
    ceres::AngleAxisRotatePoint(pose, p, p_in_cam);
    p_in_cam[0] += pose[3];
    p_in_cam[1] += pose[4];
    p_in_cam[2] += pose[5];
    T pixel[2];
    ProjectWithIntrinsics(type, intrinsics, kNumDistortion, p_in_cam, pixel);
    residual[0] = pixel[0] - T(observed.x());
    residual[1] = pixel[1] - T(observed.y());
    return true;
  }

  CameraModelType type;
  Eigen::Vector3d p_in_target;
  Eigen::Vector2d observed;
};

// A new cost function (owned by the caller / ceres::Problem) for a model with
// num_distortion in {0, 4, 5}.
ceres::CostFunction* MakeCornerCost(CameraModelType type, int num_distortion, const Eigen::Vector3d& p_in_target,
                                    const Eigen::Vector2d& pixel);

// 2 x (4 + num_distortion) Jacobian of the projection of a fixed camera-frame
// point with respect to the intrinsics block (autodiff), for uncertainty
// propagation. Also returns the pixel.
Eigen::MatrixXd ProjectionJacobianWrtIntrinsics(const CameraModel& camera, int num_distortion,
                                                const Eigen::Vector3d& p_in_cam, Eigen::Vector2d* pixel);

}  // namespace org::calib
