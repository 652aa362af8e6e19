// A small deterministic random number generator (SplitMix64) with uniform and normal draws.
// Thread safety: a value type; one instance per thread. Identical seeds give identical streams on
// every platform, unlike the distributions of <random>, whose algorithms are unspecified.
#ifndef HEADTRACK_CORE_SIM_RANDOM_H_
#define HEADTRACK_CORE_SIM_RANDOM_H_

#include <cmath>
#include <cstdint>

namespace headtrack::sim {

// Mixes several words into one seed, so sub-streams (per sequence, per frame) are independent.
inline uint64_t MixSeed(uint64_t a, uint64_t b) {
  uint64_t z = a ^ (b + 0x9E3779B97F4A7C15ull + (a << 6) + (a >> 2));
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}

  uint64_t NextU64() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1).
  double Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n), n > 0.
  int Index(int n) { return static_cast<int>(Uniform() * n); }
  // +1 or -1 with equal probability.
  double Sign() { return Uniform() < 0.5 ? -1.0 : 1.0; }
  bool Chance(double p) { return Uniform() < p; }
  // Standard normal (Box-Muller; the second value is discarded to keep the stream simple).
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  uint64_t state_;
};

}  // namespace headtrack::sim

#endif  // HEADTRACK_CORE_SIM_RANDOM_H_
