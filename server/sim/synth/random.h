// Portable random draws on std::mt19937_64: the engine's raw output is specified by the
// standard, and the distributions here are implemented by hand, so the same seed gives the same
// numbers with any standard library.
//
// Contract: Uniform() is in [0, 1) with 53 random bits; Normal() uses Box-Muller (one draw per
// call, two uniforms consumed).
#ifndef HITCHHIKE_SERVER_SIM_SYNTH_RANDOM_H_
#define HITCHHIKE_SERVER_SIM_SYNTH_RANDOM_H_

#include <cmath>
#include <cstdint>
#include <random>

namespace hh::synth {

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
  }

 private:
  std::mt19937_64 engine_;
};

// Mixes a seed with a stream number (splitmix64), for independent per-forecast streams.
inline uint64_t MixSeed(uint64_t seed, uint64_t stream) {
  uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace hh::synth

#endif  // HITCHHIKE_SERVER_SIM_SYNTH_RANDOM_H_
