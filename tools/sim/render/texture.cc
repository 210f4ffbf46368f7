#include "tools/sim/render/texture.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace avs::sim::render {

uint64_t SeedFromName(std::string_view name) {
  uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a 64 offset basis
  for (char c : name) {
    h ^= static_cast<uint8_t>(c);
    h *= 1099511628211ull;
  }
  return h;
}

uint64_t Rng::Next() {
  uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double Rng::Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

int Rng::Int(int lo, int hi) {
  assert(lo <= hi);
  const uint64_t span = static_cast<uint64_t>(static_cast<int64_t>(hi) - lo) + 1;
  return static_cast<int>(lo + static_cast<int64_t>(Next() % span));
}

int Rng::Pick(const std::vector<double>& weights) {
  double total = 0;
  for (double w : weights) total += w;
  double x = Uniform() * total;
  for (size_t i = 0; i < weights.size(); ++i) {
    if (x < weights[i]) return static_cast<int>(i);
    x -= weights[i];
  }
  return static_cast<int>(weights.size()) - 1;
}

cv::Scalar Bgr(int r, int g, int b) { return cv::Scalar(b, g, r); }

cv::Scalar HsvToBgr(double h, double s, double v) {
  h = std::fmod(std::fmod(h, 360.0) + 360.0, 360.0);
  const double c = v * s;
  const double hp = h / 60.0;
  const double x = c * (1.0 - std::fabs(std::fmod(hp, 2.0) - 1.0));
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(hp)) {
    case 0: r = c, g = x; break;
    case 1: r = x, g = c; break;
    case 2: g = c, b = x; break;
    case 3: g = x, b = c; break;
    case 4: r = x, b = c; break;
    default: r = c, b = x; break;
  }
  const double m = v - c;
  auto q = [m](double ch) { return std::clamp(std::lround(255.0 * (ch + m)), 0l, 255l); };
  return cv::Scalar(static_cast<double>(q(b)), static_cast<double>(q(g)), static_cast<double>(q(r)));
}

cv::Mat HalveBgr(const cv::Mat& bgr) {
  assert(bgr.type() == CV_8UC3);
  const int w = std::max(1, bgr.cols / 2), h = std::max(1, bgr.rows / 2);
  cv::Mat out(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y) {
    const int y0 = std::min(2 * y, bgr.rows - 1), y1 = std::min(2 * y + 1, bgr.rows - 1);
    const uint8_t* r0 = bgr.ptr<uint8_t>(y0);
    const uint8_t* r1 = bgr.ptr<uint8_t>(y1);
    uint8_t* o = out.ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      const int x0 = std::min(2 * x, bgr.cols - 1), x1 = std::min(2 * x + 1, bgr.cols - 1);
      for (int c = 0; c < 3; ++c) {
        const int sum = r0[3 * x0 + c] + r0[3 * x1 + c] + r1[3 * x0 + c] + r1[3 * x1 + c];
        o[3 * x + c] = static_cast<uint8_t>((sum + 2) >> 2);
      }
    }
  }
  return out;
}

Texture::Texture(const cv::Mat& bgr) {
  assert(bgr.type() == CV_8UC3 && !bgr.empty());
  cv::Mat level = bgr;
  while (true) {
    Level L;
    L.width = level.cols;
    L.height = level.rows;
    L.texels.resize(static_cast<size_t>(L.width) * static_cast<size_t>(L.height));
    for (int y = 0; y < L.height; ++y) {
      const uint8_t* row = level.ptr<uint8_t>(y);
      uint32_t* out = &L.texels[static_cast<size_t>(y) * static_cast<size_t>(L.width)];
      for (int x = 0; x < L.width; ++x) {
        out[x] = static_cast<uint32_t>(row[3 * x]) | (static_cast<uint32_t>(row[3 * x + 1]) << 8) |
                 (static_cast<uint32_t>(row[3 * x + 2]) << 16);
      }
    }
    levels_.push_back(std::move(L));
    if (level.cols == 1 || level.rows == 1) break;
    level = HalveBgr(level);
  }
}

bool Texture::power_of_two() const {
  auto pow2 = [](int v) { return v > 0 && (v & (v - 1)) == 0; };
  return pow2(width()) && pow2(height());
}

cv::Mat Texture::LevelBgr(int i) const {
  const Level& L = level(i);
  cv::Mat out(L.height, L.width, CV_8UC3);
  for (int y = 0; y < L.height; ++y) {
    uint8_t* o = out.ptr<uint8_t>(y);
    for (int x = 0; x < L.width; ++x) {
      const uint32_t t = L.texels[static_cast<size_t>(y) * static_cast<size_t>(L.width) + static_cast<size_t>(x)];
      o[3 * x] = static_cast<uint8_t>(t);
      o[3 * x + 1] = static_cast<uint8_t>(t >> 8);
      o[3 * x + 2] = static_cast<uint8_t>(t >> 16);
    }
  }
  return out;
}

}  // namespace avs::sim::render
