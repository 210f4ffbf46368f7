#include "onboard/control/loop_timing.h"

#include <gtest/gtest.h>

namespace avs::onboard::control {
namespace {

TEST(LatencyHistogramTest, PercentilesAreBinUpperEdgesAndMaxIsExact) {
  LatencyHistogram h;
  // 98 cycles 5 µs late, one 250 µs, one 3.2 ms.
  for (int i = 0; i < 98; ++i) h.Record(5'000);
  h.Record(250'000);
  h.Record(3'200'000);
  const auto s = h.Summarize();
  EXPECT_EQ(s.samples, 100u);
  EXPECT_DOUBLE_EQ(s.p50_us, 10.0);
  EXPECT_DOUBLE_EQ(s.p99_us, 260.0);
  EXPECT_DOUBLE_EQ(s.max_us, 3200.0);
}

TEST(LatencyHistogramTest, OverflowAndNegativeSamples) {
  LatencyHistogram h;
  h.Record(-5);           // early wake-ups count as on time
  h.Record(90'000'000);   // 90 ms: beyond the bins, reported via max
  const auto s = h.Summarize();
  EXPECT_EQ(s.samples, 2u);
  EXPECT_DOUBLE_EQ(s.p50_us, 10.0);
  EXPECT_DOUBLE_EQ(s.max_us, 90'000.0);
  EXPECT_DOUBLE_EQ(s.p99_us, 90'000.0);
  EXPECT_EQ(LatencyHistogram().Summarize().samples, 0u);
}

}  // namespace
}  // namespace avs::onboard::control
