#include "detect/yaw_refinement.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/ground_homography.h"

namespace org::detect {
namespace {

// The value m minimising sum_i w_i |v_i - m| (the lower weighted median).
double WeightedMedian(std::vector<std::pair<double, double>> value_weight) {
  std::sort(value_weight.begin(), value_weight.end());
  double total = 0;
  for (const auto& [v, w] : value_weight) total += w;
  double below = 0;
  for (const auto& [v, w] : value_weight) {
    below += w;
    if (below >= 0.5 * total) return v;
  }
  return value_weight.back().first;
}

}  // namespace

bool YawRefinementOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(max_fb_error > 0)) return fail("yaw refinement: max_fb_error must be > 0 (px)");
  if (!(min_flow > 0)) return fail("yaw refinement: min_flow must be > 0 (px)");
  if (min_points < 1) return fail("yaw refinement: min_points must be >= 1");
  if (!(max_correction > 0)) return fail("yaw refinement: max_correction must be > 0 (rad)");
  if (iterations < 1) return fail("yaw refinement: iterations must be >= 1");
  return true;
}

StepHomographies PredictStepHomographies(const Eigen::Matrix3d& K, const Rigid3& odom_from_base_t,
                                         const Rigid3& odom_from_base_s, const Rigid3& base_from_camera,
                                         const GroundPlane& ground, double yaw) {
  const Rigid3 step_end = yaw == 0 ? odom_from_base_t : TurnStep(odom_from_base_s, odom_from_base_t, yaw);
  const Rigid3 motion = RelativeCameraMotion(step_end, odom_from_base_s, base_from_camera);
  return {GroundHomography(K, motion, ground), K * motion.RotationMatrix() * K.inverse()};
}

Rigid3 TurnStep(const Rigid3& odom_from_base_s, const Rigid3& odom_from_base_t, double yaw) {
  const Rigid3 s_from_t = odom_from_base_s.Inverse() * odom_from_base_t;
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return odom_from_base_s * Rigid3(turn * s_from_t.rotation, s_from_t.translation);
}

YawRefinement RefineStepYaw(const std::vector<TrackedPoint>& tracks, const CameraModel& camera,
                            const Rigid3& odom_from_base_t, const Rigid3& odom_from_base_s,
                            const Rigid3& base_from_camera, const GroundPlane& ground,
                            const YawRefinementOptions& options) {
  constexpr double kStep = 1e-4;  // rad, for dg/dyaw
  const Eigen::Matrix3d K = camera.K();
  const bool distorted = camera.HasDistortion();
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> points;  // (x, a), undistorted
  points.reserve(tracks.size());
  for (const TrackedPoint& t : tracks) {
    if (!t.ok || !(t.fb_error <= options.max_fb_error)) continue;
    Eigen::Vector2d x(t.x.x, t.x.y), a(t.a.x, t.a.y);
    if (distorted) {
      x = camera.UndistortPixel(x);
      a = camera.UndistortPixel(a);
    }
    points.emplace_back(x, a);
  }

  YawRefinement out;
  double yaw = 0;
  std::vector<std::pair<double, double>> votes;
  for (int iteration = 0; iteration < options.iterations; ++iteration) {
    const StepHomographies at =
        PredictStepHomographies(K, odom_from_base_t, odom_from_base_s, base_from_camera, ground, yaw);
    const Eigen::Matrix3d H_step =
        PredictStepHomographies(K, odom_from_base_t, odom_from_base_s, base_from_camera, ground, yaw + kStep).H;
    votes.clear();
    for (const auto& [x, a] : points) {
      const Eigen::Vector2d g = ApplyHomography(at.H, x);
      const Eigen::Vector2d v = g - ApplyHomography(at.H_inf, x);
      const double flow = v.norm();
      if (!(flow >= options.min_flow)) continue;
      const Eigen::Vector2d n(-v.y() / flow, v.x() / flow);
      const double s = n.dot(ApplyHomography(H_step, x) - g) / kStep;  // px per rad across the line
      if (!(std::abs(s) > 1e-6)) continue;
      votes.emplace_back(n.dot(a - g) / s, std::abs(s));
    }
    out.points = static_cast<int>(votes.size());
    if (out.points < options.min_points) return YawRefinement{0, out.points, false};
    yaw += WeightedMedian(votes);
    if (!(std::abs(yaw) <= options.max_correction)) return YawRefinement{0, out.points, false};
  }
  out.correction = yaw;
  out.applied = true;
  return out;
}

}  // namespace org::detect
