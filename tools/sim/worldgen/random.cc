#include "tools/sim/worldgen/random.h"

#include <cmath>

namespace avs::sim::worldgen {
namespace {

// SplitMix64 finaliser (Steele, Lea, Flood 2014): mixes seeds so nearby seeds
// and streams give unrelated engine states.
uint64_t Mix(uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

Rng::Rng(uint64_t seed) : engine_(Mix(seed)) {}

Rng Rng::Stream(uint64_t seed, uint64_t stream, uint64_t index) {
  return Rng(Mix(Mix(seed) ^ Mix(stream * 0x100000001b3ULL + 1)) ^ Mix(index + 0x632be59bd9b4e019ULL));
}

double Rng::Uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

double Rng::Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform01(); }

double Rng::Quantized(double lo, double hi, double step) {
  const int n = static_cast<int>(std::lround((hi - lo) / step));
  // Rounded to 1e-9 so that e.g. 1.8 + 3 * 0.1 comes out as the double nearest 2.1.
  return std::round((lo + step * UniformInt(0, n)) * 1e9) / 1e9;
}

int Rng::UniformInt(int lo, int hi) {
  if (hi <= lo) return lo;
  const uint64_t range = static_cast<uint64_t>(static_cast<int64_t>(hi) - lo) + 1;
  // Rejection sampling: discard the top partial block of 2^64 so every value is equally likely.
  const uint64_t limit = UINT64_MAX - UINT64_MAX % range;
  uint64_t x = 0;
  do {
    x = engine_();
  } while (x >= limit);
  return static_cast<int>(lo + static_cast<int64_t>(x % range));
}

}  // namespace avs::sim::worldgen
