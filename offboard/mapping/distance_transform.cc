#include "offboard/mapping/distance_transform.h"

#include <algorithm>

namespace avs::offboard::mapping {

// Felzenszwalb & Huttenlocher 2012, Algorithm DT(f): the lower envelope of the
// parabolas (q - v)² + f(v), then read it off at every q.
void DistanceTransform::Pass1D(const float* f, int n, float* d, int* arg) {
  // Double precision inside: q² + f(q) exceeds float's exact integer range on
  // grids wider than ~4000 cells.
  v_.resize(static_cast<size_t>(n));
  z_.resize(static_cast<size_t>(n) + 1);
  constexpr double kInf = 1e300;
  auto key = [&](int q) { return static_cast<double>(f[q]) + static_cast<double>(q) * q; };
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] >= kNoSource) continue;  // no parabola for a cell without a source
    const double fq = key(q);
    double s = 0.0;
    while (k >= 0) {
      const int vk = v_[static_cast<size_t>(k)];
      s = (fq - key(vk)) / (2.0 * (q - vk));
      if (s > z_[static_cast<size_t>(k)]) break;
      --k;
    }
    ++k;
    v_[static_cast<size_t>(k)] = q;
    z_[static_cast<size_t>(k)] = k == 0 ? -kInf : s;
    z_[static_cast<size_t>(k) + 1] = kInf;
  }
  if (k < 0) {
    std::fill(d, d + n, kNoSource);
    if (arg != nullptr) std::fill(arg, arg + n, -1);
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z_[static_cast<size_t>(j) + 1] < q) ++j;
    const int vj = v_[static_cast<size_t>(j)];
    const double dq = q - vj;
    d[q] = static_cast<float>(dq * dq + f[vj]);
    if (arg != nullptr) arg[q] = vj;
  }
}

void DistanceTransform::Compute(int w, int h, const std::vector<uint8_t>& source, float cap_sq, std::vector<float>* out,
                                std::vector<int>* nearest) {
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
  out->assign(n, kNoSource);
  if (nearest != nullptr) nearest->assign(n, -1);
  if (w <= 0 || h <= 0) return;
  const size_t longest = static_cast<size_t>(std::max(w, h));
  column_in_.resize(longest);
  column_out_.resize(longest);
  column_arg_.resize(longest);
  if (nearest != nullptr) row_arg_.resize(n);
  // Rows first: squared distance along x to the nearest source in the same row.
  for (int y = 0; y < h; ++y) {
    const size_t base = static_cast<size_t>(y) * static_cast<size_t>(w);
    for (int x = 0; x < w; ++x) {
      column_in_[static_cast<size_t>(x)] = source[base + static_cast<size_t>(x)] ? 0.0f : kNoSource;
    }
    Pass1D(column_in_.data(), w, out->data() + base, nearest != nullptr ? row_arg_.data() + base : nullptr);
  }
  // Then columns over the row results.
  for (int x = 0; x < w; ++x) {
    for (int y = 0; y < h; ++y) column_in_[static_cast<size_t>(y)] = (*out)[static_cast<size_t>(y) * w + x];
    Pass1D(column_in_.data(), h, column_out_.data(), column_arg_.data());
    for (int y = 0; y < h; ++y) {
      const size_t i = static_cast<size_t>(y) * w + x;
      (*out)[i] = std::min(column_out_[static_cast<size_t>(y)], cap_sq);
      if (nearest == nullptr) continue;
      const int row = column_arg_[static_cast<size_t>(y)];
      const int column = row < 0 ? -1 : row_arg_[static_cast<size_t>(row) * w + x];
      (*nearest)[i] = column < 0 ? -1 : row * w + column;
    }
  }
}

}  // namespace avs::offboard::mapping
