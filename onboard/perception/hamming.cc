#include "onboard/perception/hamming.h"

#include <algorithm>
#include <cstring>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#include <immintrin.h>
#define AVS_PERCEPTION_X86_KNN 1
#endif

namespace avs::onboard::perception::internal {
namespace {

inline void Offer(Nearest2& n, int d, int index) {
  if (d < n.d2) {
    if (d < n.d1) {
      n.d2 = n.d1;
      n.d1 = d;
      n.index = index;
    } else {
      n.d2 = d;
    }
  }
}

// The portable version; on x86-64 GCC also builds a POPCNT copy and picks
// one at load time (function multi-versioning).
#ifdef AVS_PERCEPTION_X86_KNN
__attribute__((target_clones("popcnt", "default")))
#endif
void MutualKnn2Portable(const cv::Mat& a, int a_begin, int a_end, const BinaryDescriptors& b, Nearest2* for_a,
                        Nearest2* for_b) {
  const int n = b.size();
  for (int j = 0; j < n; ++j) for_b[j] = Nearest2{};
  for (int i = a_begin; i < a_end; ++i) {
    uint64_t q[4];
    std::memcpy(q, a.ptr<uint8_t>(i), sizeof(q));
    Nearest2 best;
    for (int j = 0; j < n; ++j) {
      uint64_t t[4];
      std::memcpy(t, b.row(j), sizeof(t));
      const int d = __builtin_popcountll(q[0] ^ t[0]) + __builtin_popcountll(q[1] ^ t[1]) +
                    __builtin_popcountll(q[2] ^ t[2]) + __builtin_popcountll(q[3] ^ t[3]);
      Offer(best, d, j);
      Offer(for_b[j], d, i);
    }
    for_a[i - a_begin] = best;
  }
}

#ifdef AVS_PERCEPTION_X86_KNN
// Thirty-two descriptors of `b` per step, one per 16-bit lane: the query's 16
// words broadcast, XOR with the 16 word blocks, VPOPCNTW, sum (a distance is
// at most 256, so 16 bits hold it). Each lane keeps the two nearest of its own
// subsequence of `b` (first index wins a tie, as in the portable version; the
// lane's nearest is stored as its block number) and the lanes are merged at
// the end. The reverse direction keeps its two nearest per descriptor of `b`
// in padded arrays, updated 32 at a time in query order. No branches in the
// inner loop: whether a block improves anything is data, and a mispredicted
// skip costs more than the masked updates it would save. Needs fewer than
// 65535 queries and descriptors of `b` (MutualKnn2 checks).
constexpr uint16_t kFar16 = 0xFFFF;  // no neighbour yet, and padding; real distances are <= 256

// The smallest of the 32 lanes.
__attribute__((target("avx512f,avx512bw,avx512bitalg"))) inline uint16_t MinLane(__m512i v) {
  // Fold the 128-bit quarters onto each other, then PHMINPOSUW. (The masked forms with a
  // full mask: GCC 12 warns falsely about the unmasked ones' undefined source.)
  v = _mm512_min_epu16(v, _mm512_mask_shuffle_i64x2(v, 0xFF, v, v, _MM_SHUFFLE(1, 0, 3, 2)));
  v = _mm512_min_epu16(v, _mm512_mask_shuffle_i64x2(v, 0xFF, v, v, _MM_SHUFFLE(2, 3, 0, 1)));
  const __m128i low = _mm512_mask_extracti32x4_epi32(_mm_setzero_si128(), 0xF, v, 0);
  return static_cast<uint16_t>(_mm_cvtsi128_si32(_mm_minpos_epu16(low)));
}

__attribute__((target("avx512f,avx512bw,avx512bitalg"))) void MutualKnn2Avx512(const cv::Mat& a, int a_begin,
                                                                               int a_end, const BinaryDescriptors& b,
                                                                               Nearest2* for_a, Nearest2* for_b) {
  constexpr int kLanes = BinaryDescriptors::kBlock;
  const int n = b.size();
  const int padded = b.blocks() * kLanes;
  std::vector<uint16_t> b_d1(static_cast<size_t>(padded), kFar16);
  std::vector<uint16_t> b_d2(static_cast<size_t>(padded), kFar16);
  std::vector<uint16_t> b_index(static_cast<size_t>(padded), 0);
  const __m512i far = _mm512_set1_epi16(static_cast<int16_t>(kFar16));
  // Lanes of the last block beyond n.
  const int tail = n % kLanes;
  const __mmask32 beyond = tail == 0 ? 0 : static_cast<__mmask32>(~((uint32_t{1} << tail) - 1));
  const int last_block = padded - kLanes;
  const __m512i lane_number = _mm512_set_epi16(31, 30, 29, 28, 27, 26, 25, 24, 23, 22, 21, 20, 19, 18, 17, 16, 15, 14,
                                               13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  for (int i = a_begin; i < a_end; ++i) {
    uint16_t q[BinaryDescriptors::kWords];
    std::memcpy(q, a.ptr<uint8_t>(i), sizeof(q));
    __m512i qv[BinaryDescriptors::kWords];  // in registers: the loops over words are unrolled
#pragma GCC unroll 16
    for (int w = 0; w < BinaryDescriptors::kWords; ++w) qv[w] = _mm512_set1_epi16(static_cast<int16_t>(q[w]));
    const __m512i query_index = _mm512_set1_epi16(static_cast<int16_t>(i - a_begin));
    __m512i d1 = far;
    __m512i d2 = far;
    __m512i block = _mm512_setzero_si512();
    __m512i block_number = _mm512_setzero_si512();
    const __m512i one = _mm512_set1_epi16(1);
    for (int j = 0; j < padded; j += kLanes) {
      const uint16_t* words = b.block(j / kLanes);
      __m512i d = _mm512_popcnt_epi16(_mm512_xor_si512(qv[0], _mm512_loadu_si512(words)));
#pragma GCC unroll 16
      for (int w = 1; w < BinaryDescriptors::kWords; ++w) {
        d = _mm512_add_epi16(d, _mm512_popcnt_epi16(_mm512_xor_si512(qv[w], _mm512_loadu_si512(words + w * kLanes))));
      }
      if (j == last_block) d = _mm512_mask_mov_epi16(d, beyond, far);
      // This query's two nearest, per lane: with d1 <= d2, the new pair is
      // (min(d1, d), min(d2, max(d1, d))), and the index moves when d < d1.
      const __mmask32 first = _mm512_cmplt_epu16_mask(d, d1);
      d2 = _mm512_min_epu16(d2, _mm512_max_epu16(d1, d));
      d1 = _mm512_min_epu16(d1, d);
      block = _mm512_mask_mov_epi16(block, first, block_number);
      block_number = _mm512_add_epi16(block_number, one);
      // The two nearest queries of these 32 descriptors, the same way.
      __m512i e1 = _mm512_loadu_si512(b_d1.data() + j);
      __m512i e2 = _mm512_loadu_si512(b_d2.data() + j);
      __m512i ei = _mm512_loadu_si512(b_index.data() + j);
      ei = _mm512_mask_mov_epi16(ei, _mm512_cmplt_epu16_mask(d, e1), query_index);
      e2 = _mm512_min_epu16(e2, _mm512_max_epu16(e1, d));
      e1 = _mm512_min_epu16(e1, d);
      _mm512_storeu_si512(b_d1.data() + j, e1);
      _mm512_storeu_si512(b_d2.data() + j, e2);
      _mm512_storeu_si512(b_index.data() + j, ei);
    }
    // Merge the lanes: nearest by (distance, index); second = the second
    // smallest of all the lanes' two nearest, i.e. the smallest once the
    // nearest lane's d1 is replaced by its d2.
    Nearest2 best;
    const uint16_t nearest = MinLane(d1);
    if (nearest != kFar16) {
      const __m512i index = _mm512_add_epi16(_mm512_slli_epi16(block, 5), lane_number);
      const __mmask32 at = _mm512_cmpeq_epu16_mask(d1, _mm512_set1_epi16(static_cast<int16_t>(nearest)));
      const uint16_t best_index = MinLane(_mm512_mask_mov_epi16(far, at, index));
      const __mmask32 best_lane = static_cast<__mmask32>(uint32_t{1} << (best_index % kLanes));
      const uint16_t second = MinLane(_mm512_mask_mov_epi16(d1, best_lane, d2));
      best.index = best_index;
      best.d1 = nearest;
      if (second != kFar16) best.d2 = second;
    }
    for_a[i - a_begin] = best;
  }
  for (int j = 0; j < n; ++j) {
    const size_t js = static_cast<size_t>(j);
    Nearest2 e;
    if (b_d1[js] != kFar16) {
      e.index = a_begin + b_index[js];
      e.d1 = b_d1[js];
      if (b_d2[js] != kFar16) e.d2 = b_d2[js];
    }
    for_b[j] = e;
  }
}
#endif

}  // namespace

int Hamming256(const uint8_t* a, const uint8_t* b) {
  uint64_t x[4];
  uint64_t y[4];
  std::memcpy(x, a, sizeof(x));
  std::memcpy(y, b, sizeof(y));
  return __builtin_popcountll(x[0] ^ y[0]) + __builtin_popcountll(x[1] ^ y[1]) + __builtin_popcountll(x[2] ^ y[2]) +
         __builtin_popcountll(x[3] ^ y[3]);
}

BinaryDescriptors::BinaryDescriptors(const cv::Mat& rows) : rows_(rows) {
  const int blocks = (rows.rows + kBlock - 1) / kBlock;
  blocks_.assign(static_cast<size_t>(blocks) * kWords * kBlock, 0);
  for (int i = 0; i < rows.rows; ++i) {
    uint16_t words[kWords];
    std::memcpy(words, rows.ptr<uint8_t>(i), sizeof(words));
    uint16_t* b = blocks_.data() + static_cast<size_t>(i / kBlock) * kWords * kBlock + i % kBlock;
    for (int w = 0; w < kWords; ++w) b[w * kBlock] = words[w];
  }
}

bool HasVectorKnn() {
#ifdef AVS_PERCEPTION_X86_KNN
  static const bool has = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512bitalg");
  return has;
#else
  return false;
#endif
}

void MutualKnn2(const cv::Mat& a, int a_begin, int a_end, const BinaryDescriptors& b, Nearest2* for_a, Nearest2* for_b,
                KnnImplementation implementation) {
#ifdef AVS_PERCEPTION_X86_KNN
  // The vector version's 16-bit lanes hold a query's offset and an index of `b`.
  const bool fits = a_end - a_begin < 0xFFFF && b.blocks() * BinaryDescriptors::kBlock < 0xFFFF;
  if (implementation == KnnImplementation::kFastest && HasVectorKnn() && fits) {
    MutualKnn2Avx512(a, a_begin, a_end, b, for_a, for_b);
    return;
  }
#endif
  (void)implementation;
  MutualKnn2Portable(a, a_begin, a_end, b, for_a, for_b);
}

}  // namespace avs::onboard::perception::internal
