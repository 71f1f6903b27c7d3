// Wall-clock timing of pipeline stages, in milliseconds of the monotonic
// (steady) clock: the one helper the detector, its stages and the runners
// use for their per-stage timings.

#pragma once

#include <chrono>

namespace org {

using SteadyClock = std::chrono::steady_clock;

// Milliseconds from `start` to now.
inline double MillisecondsSince(SteadyClock::time_point start) {
  return std::chrono::duration<double, std::milli>(SteadyClock::now() - start).count();
}

}  // namespace org
