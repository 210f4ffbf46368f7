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

}  // namespace
}  // namespace avs::onboard::drivers::canopen
