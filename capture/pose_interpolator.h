#pragma once

// The base's pose at an image's capture time, from buffered odometry.
//
// For an image at time t with odometry samples a (t_a <= t) and b (t_b >= t),
// alpha = (t - t_a) / (t_b - t_a); position is linear,
// p = p_a + alpha (p_b - p_a), and heading follows the shortest arc,
// yaw = yaw_a + alpha * wrap(yaw_b - yaw_a); the wheel angles and the
// distance travelled are linear too. The pose is given only if both
// neighbours exist and lie within `max_gap_s` of t: an image taken while the
// base was silent is flagged, never given a stale pose.
//
// Accuracy: between two packets (h = t_b - t_a, 20 ms normally) the error of
// the linear model is bounded by the motion's change of velocity: at most
// a h^2 / 8 for an acceleration a, but up to w h / 4 in heading when the
// angular rate steps by w inside the span. A lost packet doubles h, so the
// query reports the span (`span_s`) and callers count frames interpolated
// across lost packets (the recorder's manifest does).

#include <deque>
#include <optional>
#include <string>

#include "capture/diff_drive_odometry.h"

namespace org {

struct PoseInterpolatorOptions {
  // Largest distance in time (s) from the image to the odometry sample on
  // either side (the base sends every 20 ms; 3 lost packets are tolerated).
  double max_gap_s = 0.08;
  // Samples older than this (s) behind the newest are dropped.
  double keep_s = 10.0;
  bool Check(std::string* why) const;
};

enum class PoseStatus {
  kOk,
  kWaiting,        // no sample after t yet: ask again later
  kTooOld,         // t is before the buffer's oldest sample
  kGap,            // a neighbour exists but is farther than max_gap_s
};
const char* ToString(PoseStatus status);

struct PoseQuery {
  PoseStatus status = PoseStatus::kWaiting;
  PlanarState pose;         // valid when kOk; pose.time = t
  double odometry_time = 0; // the nearer neighbour's time (timestamp file)
  double span_s = 0;        // t_b - t_a (s): > one packet period after a lost packet
};

class PoseInterpolator {
 public:
  explicit PoseInterpolator(PoseInterpolatorOptions options = {});
  // Samples must come in increasing time; others are ignored (returns false).
  bool Add(const PlanarState& sample);
  PoseQuery Query(double t) const;
  std::optional<double> newest_time() const;
  size_t size() const { return samples_.size(); }

 private:
  PoseInterpolatorOptions options_;
  std::deque<PlanarState> samples_;
};

}  // namespace org
