#pragma once

// SplitMix64's finaliser (Steele, Lea and Flood, "Fast splittable
// pseudorandom number generators", 2014): a bijection of 64-bit integers
// whose outputs for consecutive inputs look independent. It turns (seed,
// index) pairs into the seeds of independent random streams, so that
// parallel work (trees, frames, pixels) is reproducible whatever the number
// of threads.

#include <cstdint>

namespace org {

inline uint64_t MixSeed(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

}  // namespace org
