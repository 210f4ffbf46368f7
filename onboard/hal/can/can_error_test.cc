#include "onboard/hal/can/can_error.h"

#include <gtest/gtest.h>
#include <linux/can/error.h>

namespace avs::onboard::hal {
namespace {

using std::chrono::milliseconds;

CanFrame ErrorFrame(uint32_t error_class, std::array<uint8_t, 8> data = {}) {
  CanFrame f;
  f.id = error_class;
  f.flags = CanFrame::kError;
  f.dlc = CAN_ERR_DLC;
  f.data = data;
  return f;
}

TEST(CanErrorTest, DecodeIgnoresDataFrames) {
  CanErrorInfo info;
  info.bus_off = true;
  EXPECT_FALSE(DecodeCanErrorFrame(CanFrame::Standard(0x40, {}), &info));
  EXPECT_TRUE(info.bus_off) << "left untouched";
}

TEST(CanErrorTest, DecodesClassesControllerStateAndCounters) {
  CanErrorInfo info;
  ASSERT_TRUE(DecodeCanErrorFrame(ErrorFrame(CAN_ERR_BUSOFF), &info));
  EXPECT_TRUE(info.bus_off);
  EXPECT_FALSE(info.passive);

  ASSERT_TRUE(DecodeCanErrorFrame(
      ErrorFrame(CAN_ERR_CRTL | CAN_ERR_CNT, {0, CAN_ERR_CRTL_TX_PASSIVE, 0, 0, 0, 0, 130, 5}), &info));
  EXPECT_TRUE(info.passive);
  EXPECT_FALSE(info.warning);
  EXPECT_TRUE(info.has_error_counters);
  EXPECT_EQ(info.tx_error_count, 130);
  EXPECT_EQ(info.rx_error_count, 5);

  ASSERT_TRUE(
      DecodeCanErrorFrame(ErrorFrame(CAN_ERR_CRTL, {0, CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_RX_OVERFLOW}), &info));
  EXPECT_TRUE(info.warning);
  EXPECT_TRUE(info.rx_overflow);
  EXPECT_FALSE(info.has_error_counters);

  ASSERT_TRUE(DecodeCanErrorFrame(ErrorFrame(CAN_ERR_ACK | CAN_ERR_PROT | CAN_ERR_RESTARTED), &info));
  EXPECT_TRUE(info.no_ack);
  EXPECT_TRUE(info.protocol_violation);
  EXPECT_TRUE(info.restarted);
}

TEST(CanErrorTest, TrackerFollowsFaultConfinement) {
  CanErrorStateTracker t;
  CanErrorInfo info;
  DecodeCanErrorFrame(ErrorFrame(CAN_ERR_CRTL, {0, CAN_ERR_CRTL_TX_WARNING}), &info);
  EXPECT_EQ(t.Apply(info), CanBusState::kErrorWarning);
  DecodeCanErrorFrame(ErrorFrame(CAN_ERR_CRTL, {0, CAN_ERR_CRTL_TX_PASSIVE}), &info);
  EXPECT_EQ(t.Apply(info), CanBusState::kErrorPassive);
  DecodeCanErrorFrame(ErrorFrame(CAN_ERR_BUSOFF), &info);
  EXPECT_EQ(t.Apply(info), CanBusState::kBusOff);
  // A warning does not lift bus-off; only a restart does.
  DecodeCanErrorFrame(ErrorFrame(CAN_ERR_CRTL, {0, CAN_ERR_CRTL_RX_WARNING}), &info);
  EXPECT_EQ(t.Apply(info), CanBusState::kBusOff);
  DecodeCanErrorFrame(ErrorFrame(CAN_ERR_RESTARTED), &info);
  EXPECT_EQ(t.Apply(info), CanBusState::kErrorActive);
  // Counters alone (CAN_ERR_CNT): 96 warning, 128 passive.
  DecodeCanErrorFrame(ErrorFrame(CAN_ERR_CNT, {0, 0, 0, 0, 0, 0, 100, 0}), &info);
  EXPECT_EQ(t.Apply(info), CanBusState::kErrorWarning);
  DecodeCanErrorFrame(ErrorFrame(CAN_ERR_CNT, {0, 0, 0, 0, 0, 0, 0, 128}), &info);
  EXPECT_EQ(t.Apply(info), CanBusState::kErrorPassive);
  DecodeCanErrorFrame(ErrorFrame(CAN_ERR_CRTL, {0, CAN_ERR_CRTL_ACTIVE}), &info);
  EXPECT_EQ(t.Apply(info), CanBusState::kErrorActive);
}

TEST(BusOffRecoveryTest, RestartsAreDelayedAndBounded) {
  BusOffRecovery r({.max_restarts = 2, .restart_delay = milliseconds(100)});
  EXPECT_FALSE(r.ShouldRestart(milliseconds(0))) << "not bus-off";
  r.OnBusOff(milliseconds(1000));
  r.OnBusOff(milliseconds(1050));  // repeated report keeps the first time
  EXPECT_FALSE(r.ShouldRestart(milliseconds(1099)));
  EXPECT_TRUE(r.ShouldRestart(milliseconds(1100)));
  EXPECT_FALSE(r.ShouldRestart(milliseconds(1150))) << "next attempt waits another delay";
  EXPECT_TRUE(r.ShouldRestart(milliseconds(1200)));
  EXPECT_TRUE(r.exhausted());
  EXPECT_FALSE(r.ShouldRestart(milliseconds(5000))) << "budget spent";
  r.Reset();
  r.OnBusOff(milliseconds(6000));
  EXPECT_TRUE(r.ShouldRestart(milliseconds(6100)));
  r.OnRecovered();
  EXPECT_FALSE(r.pending());
}

TEST(BusOffRecoveryTest, ZeroRestartsDisablesRecovery) {
  BusOffRecovery r({.max_restarts = 0, .restart_delay = milliseconds(1)});
  r.OnBusOff(milliseconds(0));
  EXPECT_FALSE(r.ShouldRestart(milliseconds(1000)));
}

}  // namespace
}  // namespace avs::onboard::hal
