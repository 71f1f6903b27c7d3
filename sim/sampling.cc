#include "sim/sampling.h"

#include <cmath>

#include "core/seed_mix.h"

namespace org::sim {

double SimRng::Uniform(double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(engine_);
}

double SimRng::Normal(double mean, double sigma) {
  if (sigma <= 0.0) return mean;
  return std::normal_distribution<double>(mean, sigma)(engine_);
}

int SimRng::UniformInt(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(engine_); }

bool SimRng::Bernoulli(double p) { return Uniform() < p; }

uint64_t HashMix(uint64_t a, uint64_t b, uint64_t c, uint64_t d) {
  uint64_t h = MixSeed(a);
  h = MixSeed(h ^ b);
  h = MixSeed(h ^ c);
  return MixSeed(h ^ d);
}

double HashUniform(uint64_t a, uint64_t b, uint64_t c, uint64_t d) {
  return static_cast<double>(HashMix(a, b, c, d) >> 11) * (1.0 / 9007199254740992.0);
}

uint64_t HashNext(uint64_t h) { return MixSeed(h); }

double HashNormal(uint64_t a, uint64_t b, uint64_t c, uint64_t d) { return NormalFromBits(HashMix(a, b, c, d)); }

double NormalFromBits(uint64_t h) {
  // Four uniforms from one 64-bit hash (16 bits each): mean 2, variance 1/3.
  double sum = 0.0;
  for (int i = 0; i < 4; ++i) sum += static_cast<double>((h >> (16 * i)) & 0xffff) / 65536.0;
  return (sum - 2.0) * std::sqrt(3.0);
}

namespace {
// One splitmix64 round of the coordinates packed with odd multipliers: the
// lattice needs well-spread values, and a quarter of HashMix's rounds makes
// the textures (four lattice values per noise octave) much cheaper.
inline double Lattice(int64_t ix, int64_t iy, uint64_t seed) {
  const uint64_t packed = seed ^ (static_cast<uint64_t>(ix) * 0x9e3779b97f4a7c15ULL) ^
                          (static_cast<uint64_t>(iy) * 0xc2b2ae3d27d4eb4fULL);
  return static_cast<double>(MixSeed(packed) >> 40) * (1.0 / 16777216.0);
}
inline double Smooth(double t) { return t * t * (3.0 - 2.0 * t); }
}  // namespace

double ValueNoise(double x, double y, uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int64_t ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
  const double tx = Smooth(x - fx), ty = Smooth(y - fy);
  const double v00 = Lattice(ix, iy, seed), v10 = Lattice(ix + 1, iy, seed);
  const double v01 = Lattice(ix, iy + 1, seed), v11 = Lattice(ix + 1, iy + 1, seed);
  const double a = v00 + (v10 - v00) * tx;
  const double b = v01 + (v11 - v01) * tx;
  return a + (b - a) * ty;
}

double Fbm(double x, double y, uint64_t seed, int octaves) {
  double sum = 0.0, amplitude = 0.5, norm = 0.0;
  for (int o = 0; o < octaves; ++o) {
    sum += amplitude * ValueNoise(x, y, seed + static_cast<uint64_t>(o) * 1013);
    norm += amplitude;
    amplitude *= 0.5;
    x *= 2.03;
    y *= 2.01;
  }
  return sum / norm;
}

}  // namespace org::sim
