#include "onboard/perception/hamming.h"

#include <random>
#include <vector>

#include "gtest/gtest.h"

namespace avs::onboard::perception::internal {
namespace {

cv::Mat RandomDescriptors(int n, uint64_t seed) {
  cv::Mat m(n, kDescriptorBytes, CV_8U);
  if (n > 0) cv::RNG(seed).fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

// The definition, pair by pair.
void Reference(const cv::Mat& a, int a_begin, int a_end, const cv::Mat& b, std::vector<Nearest2>* for_a,
               std::vector<Nearest2>* for_b) {
  auto offer = [](Nearest2& n, int d, int index) {
    if (d < n.d1) {
      n.d2 = n.d1;
      n.d1 = d;
      n.index = index;
    } else if (d < n.d2) {
      n.d2 = d;
    }
  };
  for_a->assign(static_cast<size_t>(a_end - a_begin), Nearest2{});
  for_b->assign(static_cast<size_t>(b.rows), Nearest2{});
  for (int i = a_begin; i < a_end; ++i) {
    for (int j = 0; j < b.rows; ++j) {
      const int d = static_cast<int>(cv::norm(a.row(i), b.row(j), cv::NORM_HAMMING));
      offer((*for_a)[static_cast<size_t>(i - a_begin)], d, j);
      offer((*for_b)[static_cast<size_t>(j)], d, i);
    }
  }
}

TEST(HammingTest, DistanceCountsDifferingBits) {
  cv::Mat a = cv::Mat::zeros(1, kDescriptorBytes, CV_8U);
  cv::Mat b = a.clone();
  EXPECT_EQ(Hamming256(a.ptr<uint8_t>(), b.ptr<uint8_t>()), 0);
  b.at<uint8_t>(0, 0) = 0xFF;
  b.at<uint8_t>(0, 31) = 0x81;
  EXPECT_EQ(Hamming256(a.ptr<uint8_t>(), b.ptr<uint8_t>()), 10);
  const cv::Mat r = RandomDescriptors(2, 3);
  EXPECT_EQ(Hamming256(r.ptr<uint8_t>(0), r.ptr<uint8_t>(1)),
            static_cast<int>(cv::norm(r.row(0), r.row(1), cv::NORM_HAMMING)));
}

TEST(HammingTest, EveryImplementationMatchesTheDefinition) {
  // Sizes around the vector width of 8, including an empty set.
  for (const auto& [na, nb] : std::vector<std::pair<int, int>>{{1, 1}, {5, 7}, {16, 8}, {33, 61}, {200, 333}, {4, 0}}) {
    const cv::Mat a = RandomDescriptors(na, 10 + na);
    cv::Mat b = RandomDescriptors(nb, 20 + nb);
    const int begin = na > 4 ? 2 : 0;
    if (nb >= 8) {
      // Exact duplicates and a near copy: ties must go to the lower index.
      a.row(begin).copyTo(b.row(3));
      a.row(begin).copyTo(b.row(nb - 1));
      a.row((begin + 1) % na).copyTo(b.row(5));
      b.at<uint8_t>(5, 0) ^= 1;
    }
    const BinaryDescriptors bd(b);
    std::vector<Nearest2> want_a;
    std::vector<Nearest2> want_b;
    Reference(a, begin, na, b, &want_a, &want_b);
    for (KnnImplementation impl : {KnnImplementation::kFastest, KnnImplementation::kPortable}) {
      std::vector<Nearest2> got_a(static_cast<size_t>(na - begin));
      std::vector<Nearest2> got_b(static_cast<size_t>(nb));
      MutualKnn2(a, begin, na, bd, got_a.data(), got_b.data(), impl);
      EXPECT_EQ(got_a, want_a) << na << "x" << nb << " impl " << static_cast<int>(impl);
      EXPECT_EQ(got_b, want_b) << na << "x" << nb << " impl " << static_cast<int>(impl);
    }
    if (nb >= 8) {
      EXPECT_EQ(want_a[0].index, 3);
      EXPECT_EQ(want_a[0].d1, 0);
      EXPECT_EQ(want_a[0].d2, 0);
    }
  }
  RecordProperty("vector_knn", HasVectorKnn() ? "avx512" : "portable only");
}

// Descriptors with only a few bits set: small distances, many ties, so the
// lower-index rule and the vector version's skipped blocks are exercised.
cv::Mat SparseDescriptors(int n, uint64_t seed) {
  cv::Mat m = cv::Mat::zeros(n, kDescriptorBytes, CV_8U);
  cv::RNG rng(seed);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      const int bit = rng.uniform(0, 8 * kDescriptorBytes);
      m.at<uint8_t>(i, bit / 8) |= static_cast<uint8_t>(1U << (bit % 8));
    }
  }
  return m;
}

TEST(HammingTest, EveryImplementationMatchesTheDefinitionAroundTheVectorWidth) {
  // Sizes around the 32 lanes of the vector version, one image-sized set, and
  // both dense and tie-heavy descriptors.
  const std::vector<std::pair<int, int>> sizes{{31, 31}, {32, 32}, {33, 64}, {70, 65}, {3, 95}, {1000, 1200}};
  for (const auto& [na, nb] : sizes) {
    for (bool sparse : {false, true}) {
      const cv::Mat a = sparse ? SparseDescriptors(na, 100 + na) : RandomDescriptors(na, 100 + na);
      const cv::Mat b = sparse ? SparseDescriptors(nb, 200 + nb) : RandomDescriptors(nb, 200 + nb);
      const BinaryDescriptors bd(b);
      const int begin = na / 3;
      std::vector<Nearest2> want_a;
      std::vector<Nearest2> want_b;
      Reference(a, begin, na, b, &want_a, &want_b);
      std::vector<Nearest2> got_a(static_cast<size_t>(na - begin));
      std::vector<Nearest2> got_b(static_cast<size_t>(nb));
      MutualKnn2(a, begin, na, bd, got_a.data(), got_b.data(), KnnImplementation::kFastest);
      EXPECT_EQ(got_a, want_a) << na << "x" << nb << (sparse ? " sparse" : " dense");
      EXPECT_EQ(got_b, want_b) << na << "x" << nb << (sparse ? " sparse" : " dense");
    }
  }
}

TEST(HammingTest, TransposedBlocksHoldTheRowsWords) {
  const cv::Mat rows = RandomDescriptors(45, 7);
  const BinaryDescriptors bd(rows);
  ASSERT_EQ(bd.blocks(), 2);
  for (int i = 0; i < bd.blocks() * BinaryDescriptors::kBlock; ++i) {
    for (int w = 0; w < BinaryDescriptors::kWords; ++w) {
      const int want = i < rows.rows ? rows.at<uint8_t>(i, 2 * w) | rows.at<uint8_t>(i, 2 * w + 1) << 8 : 0;
      const int got = bd.block(i / BinaryDescriptors::kBlock)[w * BinaryDescriptors::kBlock + i % BinaryDescriptors::kBlock];
      ASSERT_EQ(got, want) << "word " << w << " row " << i;
    }
  }
}

}  // namespace
}  // namespace avs::onboard::perception::internal
