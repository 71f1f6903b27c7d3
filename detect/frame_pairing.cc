#include "detect/frame_pairing.h"

#include "core/error.h"

// Default min_travel_m = 0.05 m, measured (scripts/eval-heldout, stage
// "sweep"): a model trained at 0.05 m, evaluated on the 40 held-out frames
// that have a partner at every setting (AGR+AR at FPR 2%, ITPR / TPR / MIFP):
//   0.02 m: 34.6 / 47.9 / 1.15    0.05 m: 33.6 / 50.1 / 1.07
//   0.10 m: 35.5 / 55.5 / 1.32    0.20 m: 31.8 / 52.1 / 0.97
// The spread (~2 of 110 instances) is within noise, so the shortest
// baseline that is not worse keeps the most frames paired: of the 80
// labelled test frames 53 / 51 / 48 / 40 have a partner at 0.02 / 0.05 /
// 0.1 / 0.2 m, and a frame without one falls back to AR (ITPR 8.9 alone).
// 0.02 m ties with 0.05 m here (2 more frames paired, ITPR +0.9, TPR -2.3,
// MIFP +0.08); 0.05 m stays the default, inside the 20..100 mm band the
// paper's ablation found best. A small test set: rerun the sweep when the
// stages change.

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
