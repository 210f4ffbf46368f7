#include "onboard/hal/can/in_process_bus.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/can/error.h>

#include <thread>
#include <vector>

namespace avs::onboard::hal {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

std::unique_ptr<CanBusInterface> Endpoint(InProcessBus& bus, std::string name, size_t rx_capacity = 16) {
  auto ep = bus.CreateEndpoint({.name = std::move(name), .rx_capacity = rx_capacity});
  EXPECT_TRUE(ep->Configure().ok());
  EXPECT_TRUE(ep->Activate().ok());
  return ep;
}

std::vector<uint32_t> DrainIds(CanBusInterface& ep) {
  std::vector<uint32_t> ids;
  CanFrame f;
  while (ep.Receive(&f) == CanReceiveResult::kFrame) ids.push_back(f.id);
  return ids;
}

TEST(InProcessBusTest, EveryFrameReachesEveryOtherEndpointButNotTheSender) {
  InProcessBus bus;
  auto a = Endpoint(bus, "a");
  auto b = Endpoint(bus, "b");
  auto c = Endpoint(bus, "c");
  const CanFrame sent = CanFrame::Standard(0x181, {1, 2, 3});
  ASSERT_EQ(a->Send(sent), CanSendResult::kOk);
  for (CanBusInterface* rx : {b.get(), c.get()}) {
    CanFrame got;
    ASSERT_EQ(rx->Receive(&got), CanReceiveResult::kFrame) << rx->name();
    EXPECT_EQ(got, sent);
    EXPECT_EQ(rx->Receive(&got), CanReceiveResult::kEmpty);
  }
  CanFrame got;
  EXPECT_EQ(a->Receive(&got), CanReceiveResult::kEmpty);
  EXPECT_EQ(a->counters().tx_frames, 1u);
  EXPECT_EQ(b->counters().rx_frames, 1u);
}

TEST(InProcessBusTest, FramesFromSeveralSendersArriveInSendOrder) {
  InProcessBus bus;
  auto a = Endpoint(bus, "a");
  auto b = Endpoint(bus, "b");
  auto rx = Endpoint(bus, "rx");
  a->Send(CanFrame::Standard(1, {}));
  b->Send(CanFrame::Standard(2, {}));
  a->Send(CanFrame::Standard(3, {}));
  b->Send(CanFrame::Standard(4, {}));
  EXPECT_THAT(DrainIds(*rx), ElementsAre(1, 2, 3, 4));
}

TEST(InProcessBusTest, InactiveEndpointsReceiveNothingAndStaleFramesAreDropped) {
  InProcessBus bus;
  auto a = Endpoint(bus, "a");
  auto b = Endpoint(bus, "b");
  a->Send(CanFrame::Standard(1, {}));
  ASSERT_TRUE(b->Deactivate().ok());
  EXPECT_EQ(b->state(), CanBusState::kStopped);
  CanFrame f;
  EXPECT_EQ(b->Receive(&f), CanReceiveResult::kNotActive);
  EXPECT_EQ(b->Send(f), CanSendResult::kNotActive);
  a->Send(CanFrame::Standard(2, {}));  // b is off the bus
  ASSERT_TRUE(b->Activate().ok());
  a->Send(CanFrame::Standard(3, {}));
  EXPECT_THAT(DrainIds(*b), ElementsAre(3));
}

TEST(InProcessBusTest, FullRingDropsForThatReceiverOnly) {
  InProcessBus bus;
  auto tx = Endpoint(bus, "tx");
  auto slow = Endpoint(bus, "slow", 4);
  auto fast = Endpoint(bus, "fast", 64);
  for (uint32_t i = 0; i < 10; ++i) ASSERT_EQ(tx->Send(CanFrame::Standard(i, {})), CanSendResult::kOk);
  EXPECT_THAT(DrainIds(*slow), ElementsAre(0, 1, 2, 3));
  EXPECT_EQ(slow->counters().rx_dropped, 6u);
  EXPECT_EQ(DrainIds(*fast).size(), 10u);
  EXPECT_EQ(fast->counters().rx_dropped, 0u);
}

TEST(InProcessBusTest, EndpointsAreBoundedAndConfiguredOnce) {
  InProcessBus bus({.max_endpoints = 2});
  auto a = Endpoint(bus, "a");
  auto b = Endpoint(bus, "b");
  auto c = bus.CreateEndpoint({.name = "c", .rx_capacity = 16});
  const absl::Status s = c->Configure();
  EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(s.message(), HasSubstr("max 2"));
  EXPECT_EQ(a->Configure().code(), absl::StatusCode::kFailedPrecondition);
  auto d = bus.CreateEndpoint({});
  EXPECT_EQ(d->Activate().code(), absl::StatusCode::kFailedPrecondition);
}

TEST(InProcessBusTest, RejectsInvalidFrames) {
  InProcessBus bus;
  auto a = Endpoint(bus, "a");
  EXPECT_EQ(a->Send(CanFrame::Standard(0x800, {})), CanSendResult::kInvalidFrame);
}

TEST(InProcessBusTest, InjectedBusOffFailsSends) {
  InProcessBus bus;
  auto a = Endpoint(bus, "a");
  auto b = Endpoint(bus, "b");
  bus.InjectState(CanBusState::kBusOff);
  EXPECT_EQ(a->state(), CanBusState::kBusOff);
  EXPECT_EQ(a->Send(CanFrame::Standard(1, {})), CanSendResult::kBusOff);
  EXPECT_EQ(a->counters().tx_dropped, 1u);
  bus.InjectState(CanBusState::kErrorActive);
  EXPECT_EQ(a->Send(CanFrame::Standard(1, {})), CanSendResult::kOk);
  EXPECT_THAT(DrainIds(*b), ElementsAre(1));
}

TEST(InProcessBusTest, ErrorFramesUpdateReceiverStateAndAreNotDelivered) {
  InProcessBus bus;
  auto a = Endpoint(bus, "a");
  auto b = Endpoint(bus, "b");
  CanFrame err;
  err.id = CAN_ERR_BUSOFF;
  err.flags = CanFrame::kError;
  err.dlc = 8;
  ASSERT_EQ(a->Send(err), CanSendResult::kOk);
  a->Send(CanFrame::Standard(7, {}));
  EXPECT_THAT(DrainIds(*b), ElementsAre(7));
  EXPECT_EQ(b->state(), CanBusState::kBusOff);
  EXPECT_EQ(b->counters().bus_off_events, 1u);
  EXPECT_EQ(b->counters().errors, 1u);
  EXPECT_EQ(a->state(), CanBusState::kErrorActive);
}

TEST(InProcessBusTest, EndpointsOnDifferentThreads) {
  constexpr uint32_t kCount = 20000;
  InProcessBus bus;
  auto tx = Endpoint(bus, "tx", 256);
  auto rx = Endpoint(bus, "rx", 256);
  std::thread producer([&] {
    for (uint32_t i = 0; i < kCount;) {
      // Pace on the receiver's ring so nothing is dropped.
      if (tx->counters().tx_frames - rx->counters().rx_frames < 200) {
        tx->Send(CanFrame::Standard(i % 0x800, {static_cast<uint8_t>(i), static_cast<uint8_t>(i >> 8)}));
        ++i;
      } else {
        std::this_thread::yield();
      }
    }
  });
  uint32_t next = 0;
  CanFrame f;
  while (next < kCount) {
    if (rx->Receive(&f) == CanReceiveResult::kFrame) {
      ASSERT_EQ(f.id, next % 0x800);
      ASSERT_EQ(f.data[0], static_cast<uint8_t>(next));
      ++next;
    } else {
      std::this_thread::yield();
    }
  }
  producer.join();
  EXPECT_EQ(rx->counters().rx_dropped, 0u);
}

}  // namespace
}  // namespace avs::onboard::hal
