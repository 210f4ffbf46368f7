// SocketCAN needs a can/vcan interface; this workplace's kernels have none
// (DESIGN.md §5), so the cases that need one skip with instructions.
#include "onboard/hal/can/socket_can_bus.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace avs::onboard::hal {
namespace {

using ::testing::AnyOf;
using ::testing::HasSubstr;

constexpr char kNoCanMessage[] =
    "no SocketCAN interface (can*/vcan*) on this machine; to run these tests: "
    "sudo modprobe vcan && sudo ip link add dev vcan0 type vcan && sudo ip link set up vcan0";

SocketCanOptions Options(std::string interface) {
  SocketCanOptions o;
  o.interface = std::move(interface);
  return o;
}

std::string FirstCanInterface() {
  const auto names = SocketCanBus::ListCanInterfaces();
  return names.empty() ? std::string() : names.front();
}

TEST(SocketCanBusTest, MissingInterfaceGivesAClearError) {
  SocketCanBus bus(Options("avsnocan0"));
  const absl::Status s = bus.Configure();
  ASSERT_FALSE(s.ok());
  // NotFound where the kernel has CAN, Unavailable where it has none.
  EXPECT_THAT(s.code(), AnyOf(absl::StatusCode::kNotFound, absl::StatusCode::kUnavailable));
  EXPECT_THAT(std::string(s.message()), AnyOf(HasSubstr("'avsnocan0' does not exist"), HasSubstr("not available")));
  EXPECT_EQ(bus.Activate().code(), absl::StatusCode::kFailedPrecondition);
  CanFrame f;
  EXPECT_EQ(bus.Send(f), CanSendResult::kNotActive);
}

TEST(SocketCanBusTest, RejectsBadInterfaceNames) {
  EXPECT_EQ(SocketCanBus(Options("")).Configure().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(SocketCanBus(Options("a_name_longer_than_ifnamsiz")).Configure().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(SocketCanBusTest, RefusesNonCanInterfaces) {
  const absl::Status s = SocketCanBus(Options("lo")).Configure();
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.code(), AnyOf(absl::StatusCode::kInvalidArgument, absl::StatusCode::kUnavailable));
}

TEST(SocketCanBusTest, TwoSocketsOnOneInterfaceExchangeFrames) {
  const std::string ifname = FirstCanInterface();
  if (ifname.empty()) GTEST_SKIP() << kNoCanMessage;
  SocketCanBus a(Options(ifname));
  SocketCanBus b(Options(ifname));
  ASSERT_TRUE(a.Configure().ok());
  ASSERT_TRUE(b.Configure().ok());
  ASSERT_TRUE(a.Activate().ok());
  ASSERT_TRUE(b.Activate().ok());
  EXPECT_EQ(a.state(), CanBusState::kErrorActive);
  const CanFrame sent = CanFrame::Standard(0x181, {0x37, 0x02, 0, 0, 0, 0});
  ASSERT_EQ(a.Send(sent), CanSendResult::kOk);
  CanFrame got;
  CanReceiveResult r = CanReceiveResult::kEmpty;
  for (int i = 0; i < 1000 && r == CanReceiveResult::kEmpty; ++i) r = b.Receive(&got);
  ASSERT_EQ(r, CanReceiveResult::kFrame);
  EXPECT_EQ(got, sent);
  EXPECT_EQ(a.Receive(&got), CanReceiveResult::kEmpty) << "own frames are not received";
  EXPECT_EQ(a.Send(CanFrame::Standard(0x900, {})), CanSendResult::kInvalidFrame);
}

TEST(SocketCanBusTest, ListsOnlyCanInterfaces) {
  for (const std::string& name : SocketCanBus::ListCanInterfaces()) {
    EXPECT_NE(name, "lo");
  }
  if (FirstCanInterface().empty()) GTEST_SKIP() << kNoCanMessage;
}

}  // namespace
}  // namespace avs::onboard::hal
