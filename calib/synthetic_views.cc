#include "calib/synthetic_views.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace org::calib {

CameraModel SyntheticCamera(CameraModelType type) {
  CameraModel c;
  c.type = type;
  c.width = 1280;
  c.height = 720;
  c.fx = 902.0;
  c.fy = 898.5;
  c.cx = 645.2;
  c.cy = 357.9;
  c.distortion = type == CameraModelType::kPinholeRadtan ? std::vector<double>{-0.21, 0.05, 0.0009, -0.0006}
                                                         : std::vector<double>{0.04, -0.015, 0.004, -0.001};
  return c;
}

CalibrationTarget SyntheticAprilgrid() {
  AprilgridParams p;
  p.tag_cols = 6;
  p.tag_rows = 5;
  p.tag_size = 0.05;
  p.tag_spacing = 0.3;
  return CalibrationTarget::Aprilgrid(p);
}

std::vector<TargetView> SyntheticTargetViews(const CalibrationTarget& target, const CameraModel& camera,
                                             const SyntheticViewOptions& options, double noise_px,
                                             unsigned noise_seed) {
  std::mt19937 rng(noise_seed);
  std::vector<TargetView> views;
  for (const Rigid3& pose : SyntheticViewPoses(target, camera, options)) {
    views.push_back(ProjectTargetView(target, camera, pose, noise_px, &rng));
    views.back().name = "view" + std::to_string(views.size());
  }
  return views;
}

Rigid3 LookAtTarget(const Eigen::Vector3d& position_in_target, const Eigen::Vector3d& look_at_in_target,
                    double roll_rad) {
  const Eigen::Vector3d z = (look_at_in_target - position_in_target).normalized();
  const Eigen::Vector3d down(0, -1, 0);
  Eigen::Vector3d x = down.cross(z);
  if (x.norm() < 1e-9) x = Eigen::Vector3d(1, 0, 0);
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d target_from_camera_r;
  target_from_camera_r.col(0) = x;
  target_from_camera_r.col(1) = y;
  target_from_camera_r.col(2) = z;
  const Eigen::Matrix3d roll = Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Rigid3 target_from_camera(target_from_camera_r * roll, position_in_target);
  return target_from_camera.Inverse();
}

std::vector<Rigid3> SyntheticViewPoses(const CalibrationTarget& target, const CameraModel& camera,
                                       const SyntheticViewOptions& options) {
  ORG_CHECK(options.num_views > 0) << "num_views " << options.num_views;
  const TargetRect ext = target.Extent();
  const Eigen::Vector2d size = ext.max - ext.min;
  const Eigen::Vector3d centre(0.5 * (ext.min.x() + ext.max.x()), 0.5 * (ext.min.y() + ext.max.y()), 0);
  // Distance at which the board's width spans ~75 % of the narrower image side's view.
  const double fov_m_per_m = std::min(camera.width / camera.fx, camera.height / camera.fy);
  const double fill = std::max(size.x(), size.y()) / (0.75 * fov_m_per_m);
  const double d_min = options.min_distance_m > 0 ? options.min_distance_m : 0.85 * fill;
  const double d_max = options.max_distance_m > 0 ? options.max_distance_m : 1.25 * fill;
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0), u11(-1.0, 1.0);
  std::vector<Rigid3> poses;
  const double deg = M_PI / 180.0;
  for (int i = 0; i < options.num_views; ++i) {
    const double tilt = options.max_tilt_deg * deg * std::sqrt(u01(rng));
    const double azimuth = 2 * M_PI * u01(rng);
    const double d = d_min + (d_max - d_min) * u01(rng);
    const Eigen::Vector3d dir(std::sin(tilt) * std::cos(azimuth), std::sin(tilt) * std::sin(azimuth),
                              std::cos(tilt));
    const Eigen::Vector3d look = centre + Eigen::Vector3d(options.look_at_jitter * size.x() * u11(rng),
                                                          options.look_at_jitter * size.y() * u11(rng), 0);
    poses.push_back(LookAtTarget(centre + d * dir, look, options.max_roll_deg * deg * u11(rng)));
  }
  return poses;
}

TargetView ProjectTargetView(const CalibrationTarget& target, const CameraModel& camera,
                             const Rigid3& camera_from_target, double noise_px, std::mt19937* rng,
                             double margin_px) {
  TargetView view;
  view.image_width = camera.width;
  view.image_height = camera.height;
  std::normal_distribution<double> noise(0.0, noise_px > 0 ? noise_px : 1.0);
  for (int i = 0; i < target.NumPoints(); ++i) {
    const Eigen::Vector3d p_in_cam = camera_from_target * target.points[i];
    if (p_in_cam.z() <= 1e-6) continue;
    // Points far outside the field of view can fold back inside through the
    // distortion polynomial: keep rays within 80 degrees of the axis only.
    if (std::hypot(p_in_cam.x(), p_in_cam.y()) > 5.7 * p_in_cam.z()) continue;
    Eigen::Vector2d px = camera.Project(p_in_cam);
    if (px.x() < margin_px || px.y() < margin_px || px.x() > camera.width - 1 - margin_px ||
        px.y() > camera.height - 1 - margin_px) {
      continue;
    }
    if (noise_px > 0) px += Eigen::Vector2d(noise(*rng), noise(*rng));
    view.corners.push_back({i, target.points[i], px});
  }
  return view;
}

}  // namespace org::calib
