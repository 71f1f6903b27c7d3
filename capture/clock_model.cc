#include "capture/clock_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace org {

double FirmwareClock::Unwrap(uint16_t stamp_ms, double host_s) {
  if (!started_) {
    started_ = true;
    last_stamp_ = stamp_ms;
    last_host_ = host_s;
    return 0.0;
  }
  const int64_t step_mod = static_cast<uint16_t>(stamp_ms - last_stamp_);  // [0, 65535]
  const double host_step_ms = (host_s - last_host_) * 1000.0;
  // Wraps that best explain the host step (0 for normal 20 ms steps).
  int64_t wraps = std::llround((host_step_ms - static_cast<double>(step_mod)) / 65536.0);
  if (wraps < 0) wraps = 0;
  int64_t step = step_mod + wraps * 65536;
  if (step_mod > 32768 && wraps == 0 && host_step_ms < 32768.0) {
    // A small step backwards (e.g. a firmware reset or a corrupt stamp).
    step = step_mod - 65536;
  }
  if (step <= 0 || std::abs(step / 1000.0 - host_step_ms / 1000.0) > max_step_mismatch_s_) ++discontinuities_;
  if (step < 0) step = 0;  // never go backwards
  total_ms_ += step;
  last_stamp_ = stamp_ms;
  last_host_ = host_s;
  return static_cast<double>(total_ms_) / 1000.0;
}

bool ClockModelOptions::Check(std::string* why) const {
  if (window < 2) {
    if (why) *why = "window must be >= 2";
    return false;
  }
  if (!(max_rate_error >= 0) || !(min_span_for_rate_s > 0)) {
    if (why) *why = "max_rate_error must be >= 0 and min_span_for_rate_s > 0";
    return false;
  }
  return true;
}

ClockModel::ClockModel(ClockModelOptions options) : options_(options) {}

void ClockModel::AddSample(double firmware_s, double host_s) {
  samples_.emplace_back(firmware_s, host_s);
  ++total_;
  while (static_cast<int>(samples_.size()) > options_.window) samples_.pop_front();
  Refit();
}

void ClockModel::Refit() {
  const double span = samples_.back().first - samples_.front().first;
  rate_ = 1.0;
  const size_t n = samples_.size();
  if (span >= options_.min_span_for_rate_s && n >= 6) {
    // Least squares through the lower envelope: the least delayed sample of
    // each of `bins` stretches, so transport jitter hardly moves the slope.
    const size_t bins = std::clamp<size_t>(n / 25, 3, 40);
    const double f0 = samples_.front().first;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (size_t b = 0; b < bins; ++b) {
      const size_t lo = b * n / bins, hi = (b + 1) * n / bins;
      double best_x = 0, best_y = std::numeric_limits<double>::infinity();
      for (size_t i = lo; i < hi; ++i) {
        const double x = samples_[i].first - f0, y = samples_[i].second - samples_[i].first;
        if (y < best_y) best_x = x, best_y = y;
      }
      sx += best_x, sy += best_y, sxx += best_x * best_x, sxy += best_x * best_y;
    }
    const double m = static_cast<double>(bins);
    const double den = m * sxx - sx * sx;
    if (den > 0) {
      const double slope = (m * sxy - sx * sy) / den;  // host - firmware drifts by (rate - 1) per second
      rate_ = std::clamp(1.0 + slope, 1.0 - options_.max_rate_error, 1.0 + options_.max_rate_error);
    }
  }
  offset_ = std::numeric_limits<double>::infinity();
  for (const auto& [f, h] : samples_) offset_ = std::min(offset_, h - rate_ * f);
}

double ClockModel::ToHost(double firmware_s) const { return offset_ + rate_ * firmware_s; }

double ClockModel::mean_delay() const {
  if (samples_.empty()) return 0.0;
  double sum = 0;
  for (const auto& [f, h] : samples_) sum += h - ToHost(f);
  return sum / static_cast<double>(samples_.size());
}

}  // namespace org
