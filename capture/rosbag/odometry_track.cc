#include "capture/rosbag/odometry_track.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "core/error.h"
#include "core/rigid3.h"

namespace org {

double OdometryTrack::MedianPeriod() const {
  if (samples.size() < 2) return 0.0;
  std::vector<double> dt;
  dt.reserve(samples.size() - 1);
  for (size_t i = 1; i < samples.size(); ++i) dt.push_back(samples[i].time - samples[i - 1].time);
  std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
  return dt[dt.size() / 2];
}

void OdometryTrackBuilder::Add(double stamp, const rosbag_io::Pose& pose, std::optional<PlanarTwist> twist) {
  entries_.push_back({stamp, pose, twist});
}

OdometryTrack OdometryTrackBuilder::Build() {
  std::stable_sort(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) { return a.stamp < b.stamp; });
  OdometryTrack track;
  track.messages = entries_.size();
  double last_raw_yaw = 0.0;
  for (const Entry& e : entries_) {
    if (!track.samples.empty() && !(e.stamp > track.samples.back().time)) {
      ++track.duplicates;
      continue;
    }
    Eigen::Quaterniond q(e.pose.qw, e.pose.qx, e.pose.qy, e.pose.qz);
    ORG_CHECK(q.norm() > 0.5) << "odometry at " << e.stamp << " s has a degenerate quaternion (|q| = " << q.norm() << ")";
    q.normalize();
    const double raw_yaw = YawOf(q);
    const Eigen::Quaterniond yaw_only(Eigen::AngleAxisd(raw_yaw, Eigen::Vector3d::UnitZ()));
    track.max_tilt_rad = std::max(track.max_tilt_rad, AngleBetween(q, yaw_only));
    track.max_abs_z_m = std::max(track.max_abs_z_m, std::abs(e.pose.z));

    PlanarState s;
    s.time = e.stamp;
    s.x = e.pose.x;
    s.y = e.pose.y;
    if (track.samples.empty()) {
      s.yaw = raw_yaw;
    } else {
      const PlanarState& p = track.samples.back();
      s.yaw = p.yaw + WrapAngle(raw_yaw - last_raw_yaw);
      const double dx = s.x - p.x, dy = s.y - p.y, dt = s.time - p.time;
      s.distance = p.distance + std::hypot(dx, dy);
      s.v = (dx * std::cos(p.yaw) + dy * std::sin(p.yaw)) / dt;
      s.w = (s.yaw - p.yaw) / dt;
    }
    if (e.twist) {
      s.v = e.twist->v;
      s.w = e.twist->w;
    }
    last_raw_yaw = raw_yaw;
    track.samples.push_back(s);
  }
  entries_.clear();
  return track;
}

std::vector<OdometryGap> FindOdometryGaps(const OdometryTrack& track, double max_gap_s) {
  std::vector<OdometryGap> gaps;
  for (size_t i = 1; i < track.samples.size(); ++i) {
    if (track.samples[i].time - track.samples[i - 1].time > max_gap_s) {
      gaps.push_back({track.samples[i - 1].time, track.samples[i].time});
    }
  }
  return gaps;
}

PoseInterpolator MakeTrackInterpolator(const OdometryTrack& track, double max_gap_s) {
  PoseInterpolatorOptions options;
  options.max_gap_s = max_gap_s;
  options.keep_s = std::max(2.0 * max_gap_s, track.last_time() - track.first_time() + 1.0);
  PoseInterpolator interpolator(options);
  for (const PlanarState& s : track.samples) interpolator.Add(s);
  return interpolator;
}

}  // namespace org
