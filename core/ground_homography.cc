#include "core/ground_homography.h"

#include <cmath>

#include <Eigen/Dense>

namespace org {

Eigen::Matrix3d GroundHomography(const Eigen::Matrix3d& K, const Rigid3& cam_s_from_cam_t,
                                 const GroundPlane& ground) {
  const Eigen::Matrix3d dR = cam_s_from_cam_t.RotationMatrix();
  const Eigen::Vector3d& dt = cam_s_from_cam_t.translation;
  const Eigen::Matrix3d euclidean = dR - dt * ground.normal.transpose() / ground.distance;
  return K * euclidean * K.inverse();
}

Rigid3 RelativeCameraMotion(const Rigid3& odom_from_base_t, const Rigid3& odom_from_base_s,
                            const Rigid3& base_from_camera) {
  const Rigid3 odom_from_cam_t = odom_from_base_t * base_from_camera;
  const Rigid3 odom_from_cam_s = odom_from_base_s * base_from_camera;
  return odom_from_cam_s.Inverse() * odom_from_cam_t;
}

Eigen::Matrix3d GroundHomographyFromOdometry(const Eigen::Matrix3d& K, const Rigid3& odom_from_base_t,
                                             const Rigid3& odom_from_base_s, const Rigid3& base_from_camera,
                                             const GroundPlane& ground) {
  return GroundHomography(K, RelativeCameraMotion(odom_from_base_t, odom_from_base_s, base_from_camera), ground);
}

Eigen::Vector2d ApplyHomography(const Eigen::Matrix3d& H, const Eigen::Vector2d& x) {
  const Eigen::Vector3d y = H * x.homogeneous();
  return y.hnormalized();
}

Eigen::Vector2d EpipoleInSource(const Eigen::Matrix3d& K, const Rigid3& cam_s_from_cam_t) {
  const Eigen::Vector3d e = K * cam_s_from_cam_t.translation;
  const double z = std::abs(e.z()) < 1e-12 ? (e.z() < 0 ? -1e-12 : 1e-12) : e.z();
  return {e.x() / z, e.y() / z};
}

double ParallaxRho(const Eigen::Vector2d& a, const Eigen::Vector2d& g, const Eigen::Vector2d& e) {
  const Eigen::Vector2d dir = g - e;
  const double n2 = dir.squaredNorm();
  if (n2 < 1e-18) return 0.0;
  return (a - g).dot(dir) / n2;
}

}  // namespace org
