#include "capture/pose_interpolator.h"

#include <algorithm>
#include <cmath>

namespace org {

bool PoseInterpolatorOptions::Check(std::string* why) const {
  if (!(max_gap_s > 0) || !(keep_s > max_gap_s)) {
    if (why) *why = "need max_gap_s > 0 and keep_s > max_gap_s";
    return false;
  }
  return true;
}

const char* ToString(PoseStatus status) {
  switch (status) {
    case PoseStatus::kOk: return "ok";
    case PoseStatus::kWaiting: return "waiting";
    case PoseStatus::kTooOld: return "too-old";
    case PoseStatus::kGap: return "odometry-gap";
  }
  return "?";
}

PoseInterpolator::PoseInterpolator(PoseInterpolatorOptions options) : options_(options) {}

bool PoseInterpolator::Add(const PlanarState& sample) {
  if (!samples_.empty() && !(sample.time > samples_.back().time)) return false;
  samples_.push_back(sample);
  while (!samples_.empty() && samples_.front().time < sample.time - options_.keep_s) samples_.pop_front();
  return true;
}

std::optional<double> PoseInterpolator::newest_time() const {
  if (samples_.empty()) return std::nullopt;
  return samples_.back().time;
}

PoseQuery PoseInterpolator::Query(double t) const {
  PoseQuery q;
  if (samples_.empty() || samples_.back().time < t) {
    q.status = PoseStatus::kWaiting;
    return q;
  }
  if (t < samples_.front().time) {
    q.status = PoseStatus::kTooOld;
    return q;
  }
  // First sample with time >= t.
  auto it = std::lower_bound(samples_.begin(), samples_.end(), t,
                             [](const PlanarState& s, double value) { return s.time < value; });
  const PlanarState& b = *it;
  const PlanarState& a = (it == samples_.begin()) ? b : *(it - 1);
  if (t - a.time > options_.max_gap_s || b.time - t > options_.max_gap_s) {
    q.status = PoseStatus::kGap;
    return q;
  }
  const double span = b.time - a.time;
  const double alpha = span > 0 ? (t - a.time) / span : 0.0;
  q.pose = a;
  q.pose.time = t;
  q.pose.x = a.x + alpha * (b.x - a.x);
  q.pose.y = a.y + alpha * (b.y - a.y);
  q.pose.yaw = a.yaw + alpha * WrapAngle(b.yaw - a.yaw);
  q.pose.distance = a.distance + alpha * (b.distance - a.distance);
  q.pose.wheel_left_rad = a.wheel_left_rad + alpha * (b.wheel_left_rad - a.wheel_left_rad);
  q.pose.wheel_right_rad = a.wheel_right_rad + alpha * (b.wheel_right_rad - a.wheel_right_rad);
  q.pose.v = b.v;
  q.pose.w = b.w;
  q.odometry_time = (t - a.time <= b.time - t) ? a.time : b.time;
  q.span_s = span;
  q.status = PoseStatus::kOk;
  return q;
}

}  // namespace org
