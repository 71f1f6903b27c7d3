#include "calib/motion_pairs.h"

#include <cmath>
#include <sstream>

#include <Eigen/Geometry>

namespace org::calib {

namespace {
constexpr double kDegToRad = M_PI / 180.0;
}  // namespace

bool MotionPairOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(min_rotation_deg > 0)) return fail("min_rotation_deg must be > 0");
  if (!(min_translation_m > 0)) return fail("min_translation_m must be > 0");
  if (max_frame_gap < 1) return fail("max_frame_gap must be >= 1");
  if (!(max_rotation_mismatch_deg > 0)) return fail("max_rotation_mismatch_deg must be > 0");
  if (stride < 1) return fail("stride must be >= 1");
  return true;
}

double PlanarAngle(const Eigen::Quaterniond& q) {
  const Eigen::AngleAxisd aa(q);
  const double s = aa.axis().z() >= 0 ? 1.0 : -1.0;
  double a = s * aa.angle();
  if (a > M_PI) a -= 2 * M_PI;
  if (a < -M_PI) a += 2 * M_PI;
  return a;
}

std::string MotionPairSelection::Summary(size_t num_frames) const {
  std::ostringstream s;
  s << pairs.size() << " motion pairs from " << num_frames << " frames";
  if (!dropped.empty()) {
    s << "; dropped:";
    bool first = true;
    for (const auto& [why, count] : dropped) {
      s << (first ? " " : ", ") << count << " " << why;
      first = false;
    }
  }
  return s.str();
}

MotionPairSelection SelectMotionPairs(const std::vector<RigFrame>& frames, const MotionPairOptions& options) {
  MotionPairSelection out;
  const double min_rot = options.min_rotation_deg * kDegToRad;
  const double max_mismatch = options.max_rotation_mismatch_deg * kDegToRad;
  int started = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (!frames[i].cam_from_target) {
      ++out.dropped["frames without a target pose"];
      continue;
    }
    if (started++ % options.stride != 0) continue;
    std::optional<size_t> end;
    for (size_t j = i + 1; j < frames.size() && j <= i + static_cast<size_t>(options.max_frame_gap); ++j) {
      if (!frames[j].cam_from_target) continue;
      const Rigid3 a = frames[i].odom_from_base.Inverse() * frames[j].odom_from_base;
      if (std::abs(PlanarAngle(a.rotation)) >= min_rot || a.translation.norm() >= options.min_translation_m) {
        end = j;
        break;
      }
    }
    if (!end) {
      ++out.dropped["pair starts with too little motion within max_frame_gap"];
      continue;
    }
    const size_t j = *end;
    MotionPair p;
    p.i = i;
    p.j = j;
    p.base_i_from_base_j = frames[i].odom_from_base.Inverse() * frames[j].odom_from_base;
    p.cam_i_from_cam_j = *frames[i].cam_from_target * frames[j].cam_from_target->Inverse();
    p.odom_rotation_rad = PlanarAngle(p.base_i_from_base_j.rotation);
    p.odom_translation_m = p.base_i_from_base_j.translation.norm();
    p.camera_rotation_rad = Eigen::AngleAxisd(p.cam_i_from_cam_j.rotation).angle();
    if (std::abs(std::abs(p.odom_rotation_rad) - p.camera_rotation_rad) > max_mismatch) {
      ++out.dropped["pairs whose odometry and camera rotation angles disagree"];
      continue;
    }
    bool wheels = true;
    for (size_t k = i; k <= j; ++k) wheels = wheels && frames[k].wheel_angles.has_value();
    if (wheels) {
      for (size_t k = i; k < j; ++k) p.wheel_steps.push_back(*frames[k + 1].wheel_angles - *frames[k].wheel_angles);
    }
    out.pairs.push_back(std::move(p));
  }
  return out;
}

}  // namespace org::calib
