#include "onboard/hal/can/spsc_ring.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

namespace avs::onboard::hal {
namespace {

TEST(SpscRingTest, FifoAndBounded) {
  SpscRing<int> ring(3);
  EXPECT_EQ(ring.capacity(), 4u) << "rounded up to a power of two";
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.TryPush(i));
  EXPECT_FALSE(ring.TryPush(99)) << "full rings refuse, never overwrite";
  int v = -1;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.TryPop(&v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(ring.TryPop(&v));
  EXPECT_EQ(ring.Peek(), nullptr);
}

TEST(SpscRingTest, WrapsAround) {
  SpscRing<uint32_t> ring(2);
  uint32_t v = 0;
  for (uint32_t i = 0; i < 1000; ++i) {
    ASSERT_TRUE(ring.TryPush(i));
    ASSERT_TRUE(ring.TryPop(&v));
    EXPECT_EQ(v, i);
  }
}

// One producer and one consumer thread: every element arrives once, in order.
TEST(SpscRingTest, ConcurrentProducerConsumerKeepOrder) {
  constexpr uint64_t kCount = 200000;
  SpscRing<uint64_t> ring(64);
  std::thread producer([&] {
    for (uint64_t i = 0; i < kCount;) {
      if (ring.TryPush(i))
        ++i;
      else
        std::this_thread::yield();
    }
  });
  uint64_t expected = 0;
  uint64_t v = 0;
  while (expected < kCount) {
    if (ring.TryPop(&v)) {
      ASSERT_EQ(v, expected);
      ++expected;
    } else {
      std::this_thread::yield();
    }
  }
  producer.join();
  EXPECT_FALSE(ring.TryPop(&v));
}

}  // namespace
}  // namespace avs::onboard::hal
