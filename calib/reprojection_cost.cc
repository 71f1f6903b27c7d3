#include "calib/reprojection_cost.h"

#include "core/error.h"

namespace org::calib {

std::vector<double> PackIntrinsics(const CameraModel& camera, int num_distortion) {
  std::vector<double> block(IntrinsicsBlockSize(num_distortion), 0.0);
  block[0] = camera.fx;
  block[1] = camera.fy;
  block[2] = camera.cx;
  block[3] = camera.cy;
  for (int i = 0; i < num_distortion && i < static_cast<int>(camera.distortion.size()); ++i) {
    block[4 + i] = camera.distortion[i];
  }
  return block;
}

CameraModel UnpackIntrinsics(const double* block, int num_distortion, CameraModelType type, int width,
                             int height) {
  CameraModel camera;
  camera.type = type;
  camera.width = width;
  camera.height = height;
  camera.fx = block[0];
  camera.fy = block[1];
  camera.cx = block[2];
  camera.cy = block[3];
  camera.distortion.assign(block + 4, block + 4 + num_distortion);
  return camera;
}

ceres::CostFunction* MakeCornerCost(CameraModelType type, int num_distortion, const Eigen::Vector3d& p_in_target,
                                    const Eigen::Vector2d& pixel) {
  switch (num_distortion) {
    case 0:
      return new ceres::AutoDiffCostFunction<CornerReprojectionError<0>, 2, 4, 6>(
          new CornerReprojectionError<0>(type, p_in_target, pixel));
    case 4:
      return new ceres::AutoDiffCostFunction<CornerReprojectionError<4>, 2, 8, 6>(
          new CornerReprojectionError<4>(type, p_in_target, pixel));
    case 5:
      return new ceres::AutoDiffCostFunction<CornerReprojectionError<5>, 2, 9, 6>(
          new CornerReprojectionError<5>(type, p_in_target, pixel));
    default:
      ORG_CHECK(false) << "unsupported number of distortion coefficients " << num_distortion;
  }
  return nullptr;
}

namespace {

template <int kNumDistortion>
struct FixedPointProjection {
  CameraModelType type;
  Eigen::Vector3d p_in_cam;
  template <typename T>
  bool operator()(const T* intrinsics, T* pixel) const {
    const T p[3] = {T(p_in_cam.x()), T(p_in_cam.y()), T(p_in_cam.z())};
    ProjectWithIntrinsics(type, intrinsics, kNumDistortion, p, pixel);
    return true;
  }
};

template <int kNumDistortion>
Eigen::MatrixXd JacobianFor(const CameraModel& camera, const Eigen::Vector3d& p_in_cam, Eigen::Vector2d* pixel) {
  constexpr int kSize = 4 + kNumDistortion;
  ceres::AutoDiffCostFunction<FixedPointProjection<kNumDistortion>, 2, kSize> cost(
      new FixedPointProjection<kNumDistortion>{camera.type, p_in_cam});
  const std::vector<double> block = PackIntrinsics(camera, kNumDistortion);
  const double* params[1] = {block.data()};
  Eigen::Matrix<double, 2, kSize, Eigen::RowMajor> jac;
  double* jacs[1] = {jac.data()};
  double out[2];
  cost.Evaluate(params, out, jacs);
  if (pixel) *pixel = Eigen::Vector2d(out[0], out[1]);
  return jac;
}

}  // namespace

Eigen::MatrixXd ProjectionJacobianWrtIntrinsics(const CameraModel& camera, int num_distortion,
                                                const Eigen::Vector3d& p_in_cam, Eigen::Vector2d* pixel) {
  switch (num_distortion) {
    case 0: return JacobianFor<0>(camera, p_in_cam, pixel);
    case 4: return JacobianFor<4>(camera, p_in_cam, pixel);
    case 5: return JacobianFor<5>(camera, p_in_cam, pixel);
    default: ORG_CHECK(false) << "unsupported number of distortion coefficients " << num_distortion;
  }
  return {};
}

}  // namespace org::calib
