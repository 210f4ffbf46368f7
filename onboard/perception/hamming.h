// Exhaustive nearest-neighbour search among 256-bit binary descriptors (ORB)
// under the Hamming distance: the detector's inner loop (object_detector.h,
// step 2). Internal to the perception library.
//
// MutualKnn2 finds, in one pass over all pairs, the two nearest of `b` for
// every row of `a` and the two nearest of `a` for every row of `b` — both
// directions of Lowe's ratio test. Ties go to the lower index, so every
// implementation returns the same result: a portable one (with the POPCNT
// instruction on x86-64 CPUs that have it) and, where the CPU has AVX-512
// BW and BITALG, one that compares a query with 32 descriptors per
// instruction in 16-bit lanes (`b` is kept transposed into blocks of 16-bit
// words for it, BinaryDescriptors; a distance is at most 256) and keeps both
// directions' two nearest with min/max, without branches. cv::BFMatcher::
// knnMatch does one direction about 5× slower than the portable version here.
//
// Thread-safety: BinaryDescriptors is immutable after construction; the
// functions are pure.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "opencv2/core.hpp"

namespace avs::onboard::perception::internal {

inline constexpr int kDescriptorBytes = 32;

// The two nearest neighbours of one descriptor: index of the nearest, its
// distance d1 and the second smallest distance d2 (d2 == d1 on a tie).
struct Nearest2 {
  int index = -1;
  int d1 = std::numeric_limits<int>::max();
  int d2 = std::numeric_limits<int>::max();
  friend bool operator==(const Nearest2&, const Nearest2&) = default;
};

// Hamming distance of two 256-bit descriptors.
int Hamming256(const uint8_t* a, const uint8_t* b);

// A set of descriptors (rows of a CV_8U matrix, 32 bytes each), kept both as
// rows and transposed in blocks of kBlock descriptors: block k holds word w
// (0..15: bytes 2w, 2w + 1 of a row) of descriptors kBlock·k .. kBlock·k + 31
// at block(k)[w · kBlock + lane]; the last block is padded with zeros.
class BinaryDescriptors {
 public:
  static constexpr int kWords = 16;
  static constexpr int kBlock = 32;

  BinaryDescriptors() = default;
  // `rows` must be CV_8U with 32 columns (or empty).
  explicit BinaryDescriptors(const cv::Mat& rows);

  int size() const { return rows_.rows; }
  const cv::Mat& rows() const { return rows_; }
  const uint8_t* row(int i) const { return rows_.ptr<uint8_t>(i); }
  int blocks() const { return static_cast<int>(blocks_.size() / (kWords * kBlock)); }
  const uint16_t* block(int k) const { return blocks_.data() + static_cast<size_t>(k) * kWords * kBlock; }

 private:
  cv::Mat rows_;
  std::vector<uint16_t> blocks_;
};

enum class KnnImplementation : uint8_t { kFastest, kPortable };

// For rows [a_begin, a_end) of `a` (CV_8U, 32 columns): for_a[i − a_begin] =
// the two nearest rows of `b`; and for every row j of `b`: for_b[j] = the two
// nearest of those rows of `a` (index as a row of `a`). for_a needs
// a_end − a_begin entries, for_b b.size().
void MutualKnn2(const cv::Mat& a, int a_begin, int a_end, const BinaryDescriptors& b, Nearest2* for_a, Nearest2* for_b,
                KnnImplementation implementation = KnnImplementation::kFastest);

// True if this CPU runs the AVX-512 version.
bool HasVectorKnn();

}  // namespace avs::onboard::perception::internal
