#pragma once

// The base's odometry read from a bag, as the planar samples the recorder's
// PoseInterpolator (capture/pose_interpolator.h) interpolates.
//
// Each pose (nav_msgs/Odometry, or the odom -> base transform of /tf)
// becomes a PlanarState at its header stamp: x, y, and yaw = atan2 of the
// rotated x axis, unwrapped along the track (yaw_i = yaw_{i-1} +
// wrap(raw_i - raw_{i-1})). The base moves on the floor: z, roll and pitch
// are dropped, and their largest values kept so that the manifest shows
// what was dropped. distance is the path length sum |p_i - p_{i-1}|.
// Velocities: the message's twist (linear.x, angular.z, in the base frame)
// when there is one, else the last step's, v = ((p_i - p_{i-1}) . heading_{i-1}) / dt
// and w = (yaw_i - yaw_{i-1}) / dt. Samples are sorted by stamp; a stamp equal
// to the previous one is dropped (counted).
//
// Gaps: an interval between consecutive samples longer than max_gap_s; the
// images inside it without a sample within max_gap_s on both sides are
// flagged by the interpolator.

#include <optional>
#include <string>
#include <vector>

#include "capture/diff_drive_odometry.h"
#include "capture/pose_interpolator.h"
#include "capture/rosbag/io/bag_file.h"

namespace org {

struct OdometryTrack {
  std::vector<PlanarState> samples;  // increasing time
  uint64_t messages = 0;             // poses given
  uint64_t duplicates = 0;           // dropped: stamp equal to the previous one
  double max_abs_z_m = 0.0;          // largest |z| dropped
  double max_tilt_rad = 0.0;         // largest roll/pitch (angle to the yaw-only rotation) dropped
  // Median spacing of the samples (s); 0 for < 2 samples.
  double MedianPeriod() const;
  double first_time() const { return samples.empty() ? 0.0 : samples.front().time; }
  double last_time() const { return samples.empty() ? 0.0 : samples.back().time; }
};

// Twist (base frame) given with a pose, when the message carries one.
struct PlanarTwist {
  double v = 0.0;  // m/s forward
  double w = 0.0;  // rad/s about z
};

// Collects poses in any order; Build() sorts and converts them.
class OdometryTrackBuilder {
 public:
  void Add(double stamp, const rosbag_io::Pose& pose, std::optional<PlanarTwist> twist = std::nullopt);
  OdometryTrack Build();

 private:
  struct Entry {
    double stamp;
    rosbag_io::Pose pose;
    std::optional<PlanarTwist> twist;
  };
  std::vector<Entry> entries_;
};

struct OdometryGap {
  double start = 0.0;  // the sample before the gap (s)
  double end = 0.0;    // the sample after it (s)
};
// Intervals between consecutive samples longer than max_gap_s.
std::vector<OdometryGap> FindOdometryGaps(const OdometryTrack& track, double max_gap_s);

// The recorder's interpolator loaded with the whole track (keep_s spans it).
PoseInterpolator MakeTrackInterpolator(const OdometryTrack& track, double max_gap_s);

}  // namespace org
