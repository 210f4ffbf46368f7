#include "onboard/control/loop_clock.h"

#include <gtest/gtest.h>

#include "onboard/control/control_loop.h"

namespace avs::onboard::control {
namespace {

TEST(LoopClockTest, AtScaleOneItIsTheMonotonicClock) {
  const LoopClock clock;
  const double before = ControlLoop::Now();
  const double now = clock.Now();
  const double after = ControlLoop::Now();
  EXPECT_GE(now, before);
  EXPECT_LE(now, after);
  // The robot clock is the wall-clock date.
  EXPECT_NEAR(clock.RobotTime(clock.Now()), LoopClock::RealtimeNow(), 0.01);
}

TEST(LoopClockTest, AScaledClockRunsFasterAndConvertsSpans) {
  const LoopClock clock(4.0);
  EXPECT_DOUBLE_EQ(clock.time_scale(), 4.0);
  const double wall = LoopClock::MonotonicNow();
  EXPECT_NEAR(clock.LoopAt(wall + 1.0) - clock.LoopAt(wall), 4.0, 1e-9);
  EXPECT_NEAR(clock.WallAt(clock.LoopAt(wall + 0.5)), wall + 0.5, 1e-9);
  EXPECT_DOUBLE_EQ(clock.WallSeconds(2.0), 0.5);
  // Sleeping 0.2 s of loop time takes about 0.05 s of wall time.
  const double start = clock.Now();
  clock.SleepUntil(start + 0.2);
  EXPECT_GE(clock.Now(), start + 0.2);
  EXPECT_GE(LoopClock::MonotonicNow() - wall, 0.05 - 1e-3);
}

TEST(LoopClockTest, NonsenseScalesMeanOne) {
  EXPECT_DOUBLE_EQ(LoopClock(0.0).time_scale(), 1.0);
  EXPECT_DOUBLE_EQ(LoopClock(-3.0).time_scale(), 1.0);
  EXPECT_DOUBLE_EQ(LoopClock(std::numeric_limits<double>::quiet_NaN()).time_scale(), 1.0);
}

}  // namespace
}  // namespace avs::onboard::control
