#include "onboard/control/pose_history.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace avs::onboard::control {
namespace {

TEST(PoseHistoryTest, InterpolatesBetweenSamplesAndBoundsTheRange) {
  PoseHistory h;
  EXPECT_FALSE(h.Latest());
  EXPECT_FALSE(h.At(0.0));
  for (int i = 0; i < 10; ++i) h.Push(i * 0.01, {i * 0.1, 0.0, 0.0});
  const auto mid = h.At(0.035);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid->x, 0.35, 1e-9);
  EXPECT_NEAR(h.At(0.09 + 0.05)->x, 0.9, 1e-12) << "a little past the newest: the newest";
  EXPECT_FALSE(h.At(0.09 + 0.5)) << "far ahead";
  EXPECT_FALSE(h.At(-1.0)) << "older than the ring";
}

TEST(PoseHistoryTest, InterpolatesYawAcrossPi) {
  PoseHistory h;
  h.Push(0.0, {0, 0, M_PI - 0.1});
  h.Push(1.0, {0, 0, -M_PI + 0.1});
  EXPECT_NEAR(std::abs(h.At(0.5)->yaw), M_PI, 1e-9);
}

TEST(PoseHistoryTest, KeepsOnlyTheLastCapacitySamples) {
  PoseHistory h;
  const int n = PoseHistory::kCapacity * 3 + 7;
  for (int i = 0; i < n; ++i) h.Push(i, {static_cast<double>(i), 0, 0});
  EXPECT_DOUBLE_EQ(h.Latest()->pose.x, n - 1);
  EXPECT_NEAR(h.At(n - 100.5)->x, n - 100.5, 1e-9);
  EXPECT_FALSE(h.At(n - PoseHistory::kCapacity - 2.0));
}

TEST(PoseHistoryTest, ReadersNeverSeeATornPose) {
  // The writer keeps x == y == yaw; a torn read would break that.
  PoseHistory h;
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    for (int i = 0; !stop.load(); ++i) {
      const double v = (i % 1000) * 1e-3;
      h.Push(i * 1e-3, {v, v, v});
    }
  });
  int checked = 0;
  while (checked < 20000) {
    if (const auto s = h.Latest()) {
      ASSERT_EQ(s->pose.x, s->pose.y);
      ASSERT_EQ(s->pose.x, s->pose.yaw);
      ++checked;
    }
  }
  stop = true;
  writer.join();
}

}  // namespace
}  // namespace avs::onboard::control
