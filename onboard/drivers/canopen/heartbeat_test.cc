#include "onboard/drivers/canopen/heartbeat.h"

#include <gtest/gtest.h>

namespace avs::onboard::drivers::canopen {
namespace {

using std::chrono::milliseconds;

TEST(HeartbeatProducerTest, FirstImmediatelyThenEveryPeriodWithoutBursts) {
  HeartbeatProducer p(milliseconds(100));
  EXPECT_TRUE(p.Due(milliseconds(0)));
  EXPECT_FALSE(p.Due(milliseconds(50)));
  EXPECT_FALSE(p.Due(milliseconds(99)));
  EXPECT_TRUE(p.Due(milliseconds(100)));
  EXPECT_TRUE(p.Due(milliseconds(205)));  // slightly late: schedule kept
  EXPECT_FALSE(p.Due(milliseconds(250)));
  EXPECT_TRUE(p.Due(milliseconds(300)));
  EXPECT_TRUE(p.Due(milliseconds(1000)));  // very late: one message, then resync
  EXPECT_FALSE(p.Due(milliseconds(1050)));
  EXPECT_TRUE(p.Due(milliseconds(1100)));
  p.Reset();
  EXPECT_TRUE(p.Due(milliseconds(1101)));
}

TEST(HeartbeatConsumerTest, ArmedByFirstHeartbeatReportsOncePerLoss) {
  HeartbeatConsumer c(milliseconds(250));
  EXPECT_FALSE(c.CheckTimeout(milliseconds(10000))) << "never armed";
  c.OnHeartbeat(milliseconds(1000));
  EXPECT_TRUE(c.alive());
  EXPECT_FALSE(c.CheckTimeout(milliseconds(1250)));
  EXPECT_TRUE(c.CheckTimeout(milliseconds(1251)));
  EXPECT_FALSE(c.alive());
  EXPECT_FALSE(c.CheckTimeout(milliseconds(2000))) << "reported once";
  c.OnHeartbeat(milliseconds(2000));
  EXPECT_TRUE(c.alive());
  EXPECT_TRUE(c.ever_heard());
  EXPECT_EQ(c.last_heartbeat(), milliseconds(2000));
}

TEST(HeartbeatConsumerTest, SteadyForCountsFromTheFirstHeartbeatAfterAGap) {
  HeartbeatConsumer c(milliseconds(300));
  const milliseconds hold(300);
  EXPECT_FALSE(c.SteadyFor(milliseconds(0), milliseconds(0))) << "nothing heard";
  for (int t = 0; t <= 1000; t += 100) c.OnHeartbeat(milliseconds(t));
  EXPECT_TRUE(c.SteadyFor(milliseconds(1000), hold));
  EXPECT_FALSE(c.SteadyFor(milliseconds(1400), hold)) << "last heartbeat too old";
  // A 400 ms gap (no CheckTimeout in between, as after a paused process):
  // the run starts again at 1400.
  c.OnHeartbeat(milliseconds(1400));
  EXPECT_FALSE(c.SteadyFor(milliseconds(1400), hold));
  c.OnHeartbeat(milliseconds(1500));
  c.OnHeartbeat(milliseconds(1600));
  EXPECT_FALSE(c.SteadyFor(milliseconds(1699), hold));
  c.OnHeartbeat(milliseconds(1700));
  EXPECT_TRUE(c.SteadyFor(milliseconds(1700), hold));
  // A reported loss disarms; the next heartbeat starts a new run.
  EXPECT_TRUE(c.CheckTimeout(milliseconds(2001)));
  EXPECT_FALSE(c.SteadyFor(milliseconds(2001), milliseconds(0)));
  c.OnHeartbeat(milliseconds(2100));
  EXPECT_TRUE(c.SteadyFor(milliseconds(2100), milliseconds(0)));
  EXPECT_FALSE(c.SteadyFor(milliseconds(2100), hold));
  HeartbeatConsumer off(milliseconds(0));
  off.OnHeartbeat(milliseconds(0));
  EXPECT_FALSE(off.SteadyFor(milliseconds(0), milliseconds(0))) << "no supervision, no runs";
}

}  // namespace
}  // namespace avs::onboard::drivers::canopen
