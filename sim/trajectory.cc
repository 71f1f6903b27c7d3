#include "sim/trajectory.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace org::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
double WrapAngle(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}
}  // namespace

bool TrajectoryOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (frames < 1) return fail("frames must be >= 1");
  if (!(min_step >= 0 && max_step >= min_step)) return fail("need 0 <= min_step <= max_step");
  if (!(max_curvature >= 0)) return fail("max_curvature must be >= 0");
  if (!(stop_probability >= 0 && turn_probability >= 0 && stop_probability + turn_probability <= 1))
    return fail("stop_probability + turn_probability must be in [0, 1]");
  if (!(min_turn_rate > 0 && max_turn_rate >= min_turn_rate)) return fail("need 0 < min_turn_rate <= max_turn_rate");
  if (!(margin >= 0 && lookahead >= 0)) return fail("margin and lookahead must be >= 0");
  return true;
}

std::vector<Pose2> GenerateTrajectory(const TrajectoryOptions& options, const DriveArea& area,
                                           const Pose2& start, SimRng& rng) {
  std::string why;
  ORG_CHECK(options.Check(&why)) << why;
  std::vector<Pose2> poses;
  poses.reserve(options.frames);
  Pose2 p = start;
  poses.push_back(p);
  enum class Mode { kForward, kStop, kTurn, kAvoid };
  Mode mode = Mode::kForward;
  int left = 0;
  double step = 0.05, curvature = 0.0, turn_rate = 0.0;
  while (static_cast<int>(poses.size()) < options.frames) {
    // Would the base run into the border soon?
    const double ax = p.x + options.lookahead * std::cos(p.yaw);
    const double ay = p.y + options.lookahead * std::sin(p.yaw);
    const bool blocked = !area.Contains(ax, ay, options.margin) && mode != Mode::kAvoid && mode != Mode::kTurn;
    if (blocked) {
      mode = Mode::kAvoid;
      // Head for the far lookahead point pulled back into the area (along a
      // corridor: straighten up); at a dead end, for the area's centre.
      const double m = options.margin;
      const double qx = std::clamp(p.x + 2 * options.lookahead * std::cos(p.yaw), area.x_min + m, area.x_max - m);
      const double qy = std::clamp(p.y + 2 * options.lookahead * std::sin(p.yaw), area.y_min + m, area.y_max - m);
      const double cx = 0.5 * (area.x_min + area.x_max), cy = 0.5 * (area.y_min + area.y_max);
      const bool dead_end = std::hypot(qx - p.x, qy - p.y) < options.lookahead;
      const double target = (dead_end ? std::atan2(cy - p.y, cx - p.x) : std::atan2(qy - p.y, qx - p.x)) +
                            rng.Uniform(-0.2, 0.2);
      const double delta = WrapAngle(target - p.yaw);
      turn_rate = std::copysign(rng.Uniform(options.min_turn_rate, options.max_turn_rate), delta);
      left = std::max(1, static_cast<int>(std::ceil(std::abs(delta) / std::abs(turn_rate))));
    } else if (left <= 0) {
      const double u = rng.Uniform();
      if (u < options.stop_probability) {
        mode = Mode::kStop;
        left = rng.UniformInt(3, 8);
      } else if (u < options.stop_probability + options.turn_probability) {
        mode = Mode::kTurn;
        turn_rate = rng.Uniform(options.min_turn_rate, options.max_turn_rate) * (rng.Bernoulli(0.5) ? 1 : -1);
        left = rng.UniformInt(4, 14);
      } else {
        mode = Mode::kForward;
        step = rng.Uniform(options.min_step, options.max_step);
        curvature = rng.Uniform(-options.max_curvature, options.max_curvature) * (rng.Bernoulli(0.4) ? 0.0 : 1.0);
        left = rng.UniformInt(10, 40);
      }
    }
    switch (mode) {
      case Mode::kForward: {
        // Arc of length `step` with curvature k: heading changes by k * step.
        const double dyaw = curvature * step;
        const double mid = p.yaw + 0.5 * dyaw;
        p.x += step * std::cos(mid);
        p.y += step * std::sin(mid);
        p.yaw = WrapAngle(p.yaw + dyaw);
        break;
      }
      case Mode::kStop: break;
      case Mode::kAvoid:
        if (options.avoid_driving) {
          const double mid = p.yaw + 0.5 * turn_rate;
          p.x += options.min_step * std::cos(mid);
          p.y += options.min_step * std::sin(mid);
        }
        p.yaw = WrapAngle(p.yaw + turn_rate);
        break;
      case Mode::kTurn: p.yaw = WrapAngle(p.yaw + turn_rate); break;
    }
    --left;
    if (mode == Mode::kAvoid && left <= 0) mode = Mode::kForward, left = 0;
    poses.push_back(p);
  }
  return poses;
}

std::vector<Pose2> AddOdometryNoise(const std::vector<Pose2>& poses, double sigma_translation,
                                         double sigma_rotation, SimRng& rng) {
  if (poses.empty() || (sigma_translation <= 0 && sigma_rotation <= 0)) return poses;
  std::vector<Pose2> noisy;
  noisy.reserve(poses.size());
  noisy.push_back(poses.front());
  for (size_t i = 1; i < poses.size(); ++i) {
    const Pose2& a = poses[i - 1];
    const Pose2& b = poses[i];
    // Motion in a's frame.
    const double c = std::cos(a.yaw), s = std::sin(a.yaw);
    const double wx = b.x - a.x, wy = b.y - a.y;
    double dx = c * wx + s * wy, dy = -s * wx + c * wy;
    double dyaw = WrapAngle(b.yaw - a.yaw);
    dx *= 1.0 + rng.Normal(0.0, sigma_translation);
    dy *= 1.0 + rng.Normal(0.0, sigma_translation);
    dyaw += rng.Normal(0.0, sigma_rotation);
    const Pose2& q = noisy.back();
    const double qc = std::cos(q.yaw), qs = std::sin(q.yaw);
    noisy.push_back(Pose2{q.x + qc * dx - qs * dy, q.y + qs * dx + qc * dy, WrapAngle(q.yaw + dyaw)});
  }
  return noisy;
}

}  // namespace org::sim
