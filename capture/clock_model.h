#pragma once

// The Kobuki firmware clock against the host's monotonic clock.
//
// Each basic-sensor packet carries a u16 millisecond time stamp that wraps
// every 65.536 s. FirmwareClock unwraps it into a continuous count, using the
// host time between packets to decide how many wraps a long gap (silence,
// unplug) spanned, and counts discontinuities (steps backwards, or firmware
// and host steps that disagree by more than `max_step_mismatch_s`).
//
// ClockModel fits host = offset + rate * firmware online over a sliding
// window. Packets reach the host late by a transport delay that is never
// negative, so both come from the lower envelope, the packets delayed least:
// the rate is the least-squares slope through the least delayed packet of
// each stretch of the window, and the offset min(host - rate * firmware). Until the window spans `min_span_for_rate_s` the rate
// is 1.

#include <cstdint>
#include <deque>
#include <string>

namespace org {

class FirmwareClock {
 public:
  explicit FirmwareClock(double max_step_mismatch_s = 0.1) : max_step_mismatch_s_(max_step_mismatch_s) {}
  // Unwraps one time stamp received at host time `host_s`; returns seconds
  // of firmware time since the first stamp.
  double Unwrap(uint16_t stamp_ms, double host_s);
  uint64_t discontinuities() const { return discontinuities_; }

 private:
  double max_step_mismatch_s_;
  bool started_ = false;
  uint16_t last_stamp_ = 0;
  double last_host_ = 0.0;
  int64_t total_ms_ = 0;
  uint64_t discontinuities_ = 0;
};

struct ClockModelOptions {
  // Samples kept for the fit (50 Hz: 20 s).
  int window = 1000;
  // Window span (s) needed before the rate is estimated.
  double min_span_for_rate_s = 5.0;
  // Rates outside 1 +- this are clamped (a quartz is good to 1e-4).
  double max_rate_error = 1e-3;
  bool Check(std::string* why) const;
};

class ClockModel {
 public:
  explicit ClockModel(ClockModelOptions options = {});
  void AddSample(double firmware_s, double host_s);
  // Host time of a firmware time; requires at least one sample.
  double ToHost(double firmware_s) const;
  bool ready() const { return !samples_.empty(); }
  double rate() const { return rate_; }
  double offset() const { return offset_; }
  // Mean transport delay over the window (host - model), s.
  double mean_delay() const;
  size_t num_samples() const { return total_; }

 private:
  void Refit();
  ClockModelOptions options_;
  std::deque<std::pair<double, double>> samples_;  // firmware, host
  double rate_ = 1.0;
  double offset_ = 0.0;
  size_t total_ = 0;
};

}  // namespace org
