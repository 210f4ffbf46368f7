// The world generator's source of randomness. Every draw is defined here on top
// of std::mt19937_64 (whose output sequence the C++ standard fixes), not by the
// standard library's distributions (whose algorithms differ between libstdc++ and
// libc++), so one seed gives the same world whichever standard library built it.
//
// Independent streams (Rng::Stream) keep parts of a world decoupled: the
// furniture of room 7 depends only on the seed and the room, not on how many
// numbers the floor plan or the door states consumed.
//
// Not thread-safe; give each thread its own Rng.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

namespace avs::sim::worldgen {

class Rng {
 public:
  explicit Rng(uint64_t seed);
  // A stream for one purpose (`stream`, e.g. kStreamFurniture) and index (e.g. the room).
  static Rng Stream(uint64_t seed, uint64_t stream, uint64_t index = 0);

  uint64_t Next() { return engine_(); }
  // Uniform in [0, 1), 53 random bits.
  double Uniform01();
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi);
  // Uniform over the multiples of `step` in [lo, hi] (lo and hi multiples of step).
  double Quantized(double lo, double hi, double step);
  // Uniform integer in [lo, hi] (inclusive), without modulo bias.
  int UniformInt(int lo, int hi);
  bool Bernoulli(double p) { return Uniform01() < p; }

  // Fisher–Yates.
  template <typename T>
  void Shuffle(std::vector<T>& v) {
    for (size_t i = v.size(); i > 1; --i) {
      const size_t j = static_cast<size_t>(UniformInt(0, static_cast<int>(i) - 1));
      std::swap(v[i - 1], v[j]);
    }
  }

 private:
  std::mt19937_64 engine_;
};

// Rounds to whole millimetres (the resolution of generated worlds), giving the
// double nearest the decimal that a world file then holds.
inline double RoundMm(double v) { return std::round(v * 1000.0) / 1000.0; }

// Stream ids.
inline constexpr uint64_t kStreamPlan = 1;
inline constexpr uint64_t kStreamFurniture = 2;
inline constexpr uint64_t kStreamDoors = 3;
inline constexpr uint64_t kStreamAppearance = 4;
inline constexpr uint64_t kStreamCategories = 5;
inline constexpr uint64_t kStreamStart = 6;

}  // namespace avs::sim::worldgen
