// Exact Euclidean distance transform of a binary image: for every cell, the
// squared distance (in cells²) to the centre of the nearest source cell —
// Felzenszwalb & Huttenlocher, "Distance Transforms of Sampled Functions",
// Theory of Computing 8 (2012), §2.1 (lower envelope of parabolas, one pass per
// axis, linear time). Used for the scan matcher's likelihood field and the
// planner's obstacle inflation.
#pragma once

#include <cstdint>
#include <vector>

namespace avs::offboard::mapping {

// Reusable buffers so repeated transforms do not allocate once sized.
class DistanceTransform {
 public:
  // Value for cells with no source at all (also the value before capping).
  static constexpr float kNoSource = 1e30f;

  // `source` is row-major width × height, non-zero where a source is.
  // `squared_out` receives the squared distances, capped at `cap_sq` (cells²).
  // `nearest_out`, if given, receives the row-major index of a nearest source
  // (-1 where there is none) — the feature transform.
  void Compute(int width, int height, const std::vector<uint8_t>& source, float cap_sq, std::vector<float>* squared_out,
               std::vector<int>* nearest_out = nullptr);

 private:
  // One 1-D pass over f[0..n) into d[0..n); arg[q] (if given) receives the
  // index of the parabola that is lowest at q.
  void Pass1D(const float* f, int n, float* d, int* arg);

  std::vector<float> column_in_, column_out_;
  std::vector<double> z_;
  std::vector<int> v_;
  std::vector<int> row_arg_, column_arg_;
};

}  // namespace avs::offboard::mapping
