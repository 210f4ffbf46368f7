#include "onboard/common/spsc_queue.h"

#include <gtest/gtest.h>

#include <thread>

namespace avs::common {
namespace {

TEST(SpscQueueTest, FifoAndBounded) {
  SpscQueue<int> q(3);
  EXPECT_TRUE(q.TryPush(1));
  EXPECT_TRUE(q.TryPush(2));
  EXPECT_TRUE(q.TryPush(3));
  EXPECT_FALSE(q.TryPush(4));
  int v = 0;
  EXPECT_TRUE(q.TryPop(&v));
  EXPECT_EQ(v, 1);
  EXPECT_TRUE(q.TryPush(4));
  for (int expected : {2, 3, 4}) {
    ASSERT_TRUE(q.TryPop(&v));
    EXPECT_EQ(v, expected);
  }
  EXPECT_FALSE(q.TryPop(&v));
}

TEST(SpscQueueTest, TwoThreadsLoseNothing) {
  SpscQueue<uint64_t> q(64);
  constexpr uint64_t kCount = 200000;
  std::thread producer([&] {
    for (uint64_t i = 1; i <= kCount;) {
      if (q.TryPush(i)) ++i;
    }
  });
  uint64_t expected = 1, v = 0;
  while (expected <= kCount) {
    if (q.TryPop(&v)) {
      ASSERT_EQ(v, expected);
      ++expected;
    }
  }
  producer.join();
}

}  // namespace
}  // namespace avs::common
