#include "detect/frame_pairing.h"

#include "core/error.h"

// Default min_travel_m: measured on generated sequences (org train + the
// detector's AGR+AR ITPR at FPR 2% with 0.02 / 0.05 / 0.1 / 0.2 m); see the
// issue's report. Short baselines give parallax below the LK noise; long
// ones lose tracks as the view changes.

namespace org::detect {

bool PairingOptions::Check(std::string* why) const {
  if (!(min_travel_m > 0)) {
    if (why) *why = "pairing.min_travel_m must be > 0 (m)";
    return false;
  }
  if (max_lookback_frames < 1) {
    if (why) *why = "pairing.max_lookback_frames must be >= 1";
    return false;
  }
  return true;
}

std::optional<size_t> PairFrame(const std::vector<Rigid3>& odom_from_base, size_t t,
                                const PairingOptions& options) {
  ORG_CHECK_LT(t, odom_from_base.size());
  const Eigen::Vector3d& p_t = odom_from_base[t].translation;
  const size_t oldest = t > static_cast<size_t>(options.max_lookback_frames)
                            ? t - static_cast<size_t>(options.max_lookback_frames)
                            : 0;
  for (size_t s = t; s-- > oldest;) {
    if ((odom_from_base[s].translation - p_t).norm() >= options.min_travel_m) return s;
  }
  return std::nullopt;
}

std::vector<std::optional<size_t>> PairSequence(const std::vector<Rigid3>& odom_from_base,
                                                const PairingOptions& options) {
  std::vector<std::optional<size_t>> pairs(odom_from_base.size());
  for (size_t t = 0; t < odom_from_base.size(); ++t) pairs[t] = PairFrame(odom_from_base, t, options);
  return pairs;
}

int TravelDirection(const Rigid3& odom_from_base_t, const Rigid3& odom_from_base_s) {
  const Eigen::Vector3d t_in_s = odom_from_base_s.Inverse() * odom_from_base_t.translation;
  return t_in_s.x() >= 0 ? 1 : -1;
}

}  // namespace org::detect
