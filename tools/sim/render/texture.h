// Textures for the simulator's renderer and the deterministic randomness that
// generates them.
//
// Texture: a BGR image with its mip chain (each level a 2×2 box average of the
// one above, exact integer rounding), stored as packed 0x00RRGGBB texels for
// one-load fetches. Levels halve (rounding down) until a side reaches 1.
// Textures meant to repeat (walls, floors) must have power-of-two sides.
//
// Randomness: textures and appearance must come out bit-identical on every
// platform (the detector's model images are committed files), so they never use
// <random> distributions (whose algorithms the standard leaves unspecified).
// SeedFromName hashes a string with 64-bit FNV-1a; Rng is SplitMix64 with
// explicitly defined integer and floating-point mappings.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "opencv2/core.hpp"

namespace avs::sim::render {

// 64-bit FNV-1a of the bytes of `name`.
uint64_t SeedFromName(std::string_view name);

// SplitMix64 (Steele, Lea, Flood 2014). Deterministic on every platform.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t Next();
  // Uniform in [0, 1) with 53 bits.
  double Uniform();
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [lo, hi] (inclusive; lo ≤ hi).
  int Int(int lo, int hi);
  bool Chance(double p) { return Uniform() < p; }
  // Index drawn with probability proportional to weights[i] (non-negative, not all 0).
  int Pick(const std::vector<double>& weights);

 private:
  uint64_t state_;
};

// A BGR colour, 0..255 per channel.
cv::Scalar Bgr(int r, int g, int b);
// HSV (h in [0, 360), s and v in [0, 1]) to a BGR scalar.
cv::Scalar HsvToBgr(double h_deg, double s, double v);

class Texture {
 public:
  struct Level {
    int width = 0;
    int height = 0;
    std::vector<uint32_t> texels;  // row-major, 0x00RRGGBB
  };

  Texture() = default;
  // From an 8-bit BGR image (CV_8UC3), with its mip chain.
  explicit Texture(const cv::Mat& bgr);

  int width() const { return levels_.empty() ? 0 : levels_[0].width; }
  int height() const { return levels_.empty() ? 0 : levels_[0].height; }
  int num_levels() const { return static_cast<int>(levels_.size()); }
  const Level& level(int i) const { return levels_[static_cast<size_t>(i)]; }
  bool power_of_two() const;
  // Level `i` as a BGR image (level 0 is the image the texture was made from).
  cv::Mat LevelBgr(int i) const;

 private:
  std::vector<Level> levels_;
};

// One 2×2 box-average reduction of a BGR image (sides halve, rounding down;
// the odd last row/column is dropped), rounding to nearest. Deterministic
// integer arithmetic, the same reduction as Texture's mip chain.
cv::Mat HalveBgr(const cv::Mat& bgr);

}  // namespace avs::sim::render
