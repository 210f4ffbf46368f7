#include "onboard/perception/hamming.h"

#include <algorithm>
#include <array>
#include <cstring>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#include <immintrin.h>
#define AVS_PERCEPTION_X86_KNN 1
#endif

namespace avs::onboard::perception::internal {
namespace {

// Padding and "no neighbour yet" distances of the vector version; real
// distances are at most 256.
constexpr int64_t kFar = int64_t{1} << 30;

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
// Eight descriptors of `b` per step: the query's four words broadcast, XOR
// with four word columns, VPOPCNTQ, sum. Each of the 8 lanes keeps the two
// nearest of its own subsequence of `b` (first index wins a tie, as in the
// portable version); the lanes are merged at the end. The reverse direction
// keeps its two nearest per descriptor of `b` in padded arrays, updated 8 at
// a time in query order.
__attribute__((target("avx512f,avx512vpopcntdq"))) void MutualKnn2Avx512(const cv::Mat& a, int a_begin, int a_end,
                                                                         const BinaryDescriptors& b, Nearest2* for_a,
                                                                         Nearest2* for_b) {
  const int n = b.size();
  const int padded = b.padded_size();
  std::vector<int64_t> b_d1(static_cast<size_t>(padded), kFar);
  std::vector<int64_t> b_d2(static_cast<size_t>(padded), kFar);
  std::vector<int64_t> b_index(static_cast<size_t>(padded), -1);
  const __m512i far = _mm512_set1_epi64(kFar);
  const __m512i lane = _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0);
  const uint64_t* c0 = b.column(0);
  const uint64_t* c1 = b.column(1);
  const uint64_t* c2 = b.column(2);
  const uint64_t* c3 = b.column(3);
  for (int i = a_begin; i < a_end; ++i) {
    uint64_t q[4];
    std::memcpy(q, a.ptr<uint8_t>(i), sizeof(q));
    const __m512i q0 = _mm512_set1_epi64(static_cast<int64_t>(q[0]));
    const __m512i q1 = _mm512_set1_epi64(static_cast<int64_t>(q[1]));
    const __m512i q2 = _mm512_set1_epi64(static_cast<int64_t>(q[2]));
    const __m512i q3 = _mm512_set1_epi64(static_cast<int64_t>(q[3]));
    const __m512i query_index = _mm512_set1_epi64(i);
    __m512i d1 = far;
    __m512i d2 = far;
    __m512i index = _mm512_set1_epi64(-1);
    for (int j = 0; j < padded; j += 8) {
      __m512i d =
          _mm512_add_epi64(_mm512_add_epi64(_mm512_popcnt_epi64(_mm512_xor_si512(q0, _mm512_loadu_si512(c0 + j))),
                                            _mm512_popcnt_epi64(_mm512_xor_si512(q1, _mm512_loadu_si512(c1 + j)))),
                           _mm512_add_epi64(_mm512_popcnt_epi64(_mm512_xor_si512(q2, _mm512_loadu_si512(c2 + j))),
                                            _mm512_popcnt_epi64(_mm512_xor_si512(q3, _mm512_loadu_si512(c3 + j)))));
      if (j + 8 > n) {
        const __mmask8 beyond = static_cast<__mmask8>(0xFF << (n - j));
        d = _mm512_mask_mov_epi64(d, beyond, far);
      }
      // This query's two nearest, per lane.
      const __mmask8 first = _mm512_cmplt_epi64_mask(d, d1);
      const __mmask8 second = _mm512_cmplt_epi64_mask(d, d2);
      d2 = _mm512_mask_mov_epi64(d2, second, d);
      d2 = _mm512_mask_mov_epi64(d2, first, d1);
      d1 = _mm512_mask_mov_epi64(d1, first, d);
      index = _mm512_mask_mov_epi64(index, first, _mm512_add_epi64(_mm512_set1_epi64(j), lane));
      // The two nearest queries of these 8 descriptors.
      __m512i e1 = _mm512_loadu_si512(b_d1.data() + j);
      __m512i e2 = _mm512_loadu_si512(b_d2.data() + j);
      __m512i ei = _mm512_loadu_si512(b_index.data() + j);
      const __mmask8 r1 = _mm512_cmplt_epi64_mask(d, e1);
      const __mmask8 r2 = _mm512_cmplt_epi64_mask(d, e2);
      e2 = _mm512_mask_mov_epi64(e2, r2, d);
      e2 = _mm512_mask_mov_epi64(e2, r1, e1);
      e1 = _mm512_mask_mov_epi64(e1, r1, d);
      ei = _mm512_mask_mov_epi64(ei, r1, query_index);
      _mm512_storeu_si512(b_d1.data() + j, e1);
      _mm512_storeu_si512(b_d2.data() + j, e2);
      _mm512_storeu_si512(b_index.data() + j, ei);
    }
    // Merge the lanes: nearest by (distance, index); second = the second
    // smallest of all the lanes' two nearest.
    alignas(64) std::array<int64_t, 8> l1;
    alignas(64) std::array<int64_t, 8> l2;
    alignas(64) std::array<int64_t, 8> li;
    _mm512_store_si512(l1.data(), d1);
    _mm512_store_si512(l2.data(), d2);
    _mm512_store_si512(li.data(), index);
    int best_lane = 0;
    for (int k = 1; k < 8; ++k) {
      if (l1[k] < l1[best_lane] || (l1[k] == l1[best_lane] && li[k] >= 0 && li[k] < li[best_lane])) best_lane = k;
    }
    int64_t second = l2[best_lane];
    for (int k = 0; k < 8; ++k) {
      if (k != best_lane) second = std::min(second, l1[k]);
    }
    Nearest2 best;
    if (l1[best_lane] < kFar) {
      best.index = static_cast<int>(li[best_lane]);
      best.d1 = static_cast<int>(l1[best_lane]);
      if (second < kFar) best.d2 = static_cast<int>(second);
    }
    for_a[i - a_begin] = best;
  }
  for (int j = 0; j < n; ++j) {
    Nearest2 e;
    if (b_d1[j] < kFar) {
      e.index = static_cast<int>(b_index[j]);
      e.d1 = static_cast<int>(b_d1[j]);
      if (b_d2[j] < kFar) e.d2 = static_cast<int>(b_d2[j]);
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
  const int padded = (rows.rows + 7) / 8 * 8;
  for (auto& column : columns_) column.assign(static_cast<size_t>(padded), 0);
  for (int i = 0; i < rows.rows; ++i) {
    uint64_t words[4];
    std::memcpy(words, rows.ptr<uint8_t>(i), sizeof(words));
    for (size_t w = 0; w < 4; ++w) columns_[w][static_cast<size_t>(i)] = words[w];
  }
}

bool HasVectorKnn() {
#ifdef AVS_PERCEPTION_X86_KNN
  static const bool has = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vpopcntdq");
  return has;
#else
  return false;
#endif
}

void MutualKnn2(const cv::Mat& a, int a_begin, int a_end, const BinaryDescriptors& b, Nearest2* for_a, Nearest2* for_b,
                KnnImplementation implementation) {
#ifdef AVS_PERCEPTION_X86_KNN
  if (implementation == KnnImplementation::kFastest && HasVectorKnn()) {
    MutualKnn2Avx512(a, a_begin, a_end, b, for_a, for_b);
    return;
  }
#endif
  (void)implementation;
  MutualKnn2Portable(a, a_begin, a_end, b, for_a, for_b);
}

}  // namespace avs::onboard::perception::internal
