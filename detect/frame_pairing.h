#pragma once

// Stage 4: which earlier frame each frame is compared with (reference_notes
// item 3). For frame t the partner is the most recent earlier frame s whose
// base position is at least `min_travel_m` away from t's (straight-line
// distance in the odometry frame). Without one the frame has no geometry and
// is scored by the appearance forest alone (and skipped in training).
// The travel direction gamma is +1 when t lies ahead of s along s's heading
// (base x axis), -1 when behind.

#include <optional>
#include <string>
#include <vector>

#include "core/rigid3.h"

namespace org::detect {

struct PairingOptions {
  double min_travel_m = 0.05;   // chosen by measurement on generated data (see frame_pairing.cc)
  int max_lookback_frames = 60;  // frames further back are not considered
  bool Check(std::string* why) const;
};

// Index of the partner of frame `t` among poses[0..t), or nullopt.
std::optional<size_t> PairFrame(const std::vector<Rigid3>& odom_from_base, size_t t,
                                const PairingOptions& options);
// PairFrame for every frame.
std::vector<std::optional<size_t>> PairSequence(const std::vector<Rigid3>& odom_from_base,
                                                const PairingOptions& options);
// +1 if the base moved forward from s to t (t's position has positive x in
// s's base frame), -1 otherwise.
int TravelDirection(const Rigid3& odom_from_base_t, const Rigid3& odom_from_base_s);

}  // namespace org::detect
