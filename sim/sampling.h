#pragma once

// Random numbers of the renderer. Two kinds, both deterministic:
//
// - SimRng: a seeded std::mt19937_64 with the few draws scene generation
//   needs (uniform, normal, integer ranges, picks). Scenes, trajectories and
//   noise are drawn from it in a fixed order, so a seed fixes every byte.
// - HashNoise / HashUniform: stateless hashes of integer coordinates, used
//   inside the per-pixel render loop (sensor noise, glossy jitter) and by the
//   procedural textures. A pixel's value depends only on its coordinates and
//   the frame's seed, never on which thread rendered it or in what order.
//
// Value noise: lattice values hashed per integer point (one splitmix64
// round), blended with a smoothstep; Fbm sums octaves at doubled frequency
// and halved amplitude.

#include <cstdint>
#include <random>
#include <vector>

namespace org::sim {

class SimRng {
 public:
  explicit SimRng(uint64_t seed) : engine_(seed) {}
  double Uniform(double lo = 0.0, double hi = 1.0);
  double Normal(double mean = 0.0, double sigma = 1.0);
  // Integer in [lo, hi] (inclusive).
  int UniformInt(int lo, int hi);
  bool Bernoulli(double p);
  // A fresh 64-bit value (seeds of sub-generators and of per-frame hashes).
  uint64_t Next() { return engine_(); }
  template <typename T>
  const T& Pick(const std::vector<T>& values) {
    return values[static_cast<size_t>(UniformInt(0, static_cast<int>(values.size()) - 1))];
  }

 private:
  std::mt19937_64 engine_;
};

// 64-bit mix (splitmix64 finaliser) of several integers.
uint64_t HashMix(uint64_t a, uint64_t b = 0, uint64_t c = 0, uint64_t d = 0);
// Uniform in [0, 1) from a hash of the integers.
double HashUniform(uint64_t a, uint64_t b = 0, uint64_t c = 0, uint64_t d = 0);
// Approximately standard normal (sum of uniforms) from a hash.
double HashNormal(uint64_t a, uint64_t b = 0, uint64_t c = 0, uint64_t d = 0);
// The same from 64 given bits (four 16-bit uniforms): HashNormal(a, b, c, d)
// = NormalFromBits(HashMix(a, b, c, d)).
double NormalFromBits(uint64_t bits);
// The next value of a splitmix64 sequence: more well-mixed bits from one
// HashMix (one round instead of HashMix's four).
uint64_t HashNext(uint64_t h);

// 2D value noise in [0, 1] at (x, y), lattice spacing 1.
double ValueNoise(double x, double y, uint64_t seed);
// Fractal sum of `octaves` value noises, in [0, 1].
double Fbm(double x, double y, uint64_t seed, int octaves);

}  // namespace org::sim
