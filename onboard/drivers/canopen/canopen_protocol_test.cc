#include "onboard/drivers/canopen/canopen_protocol.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace avs::onboard::drivers::canopen {
namespace {

TEST(CanopenProtocolTest, PredefinedConnectionSet) {
  EXPECT_EQ(kNmtCobId, 0x000u);
  EXPECT_EQ(EmcyCobId(5), 0x085u);
  EXPECT_EQ(TpdoCobId(1, 5), 0x185u);
  EXPECT_EQ(TpdoCobId(2, 5), 0x285u);
  EXPECT_EQ(TpdoCobId(4, 127), 0x4FFu);
  EXPECT_EQ(RpdoCobId(1, 5), 0x205u);
  EXPECT_EQ(RpdoCobId(4, 1), 0x501u);
  EXPECT_EQ(HeartbeatCobId(5), 0x705u);
  EXPECT_TRUE(IsPdoCobId(0x181));
  EXPECT_FALSE(IsPdoCobId(0x180)) << "node id 0 is not a node";
  EXPECT_FALSE(IsPdoCobId(0x580)) << "SDO range";
  EXPECT_FALSE(IsValidNodeId(0));
  EXPECT_FALSE(IsValidNodeId(128));
}

TEST(CanopenProtocolTest, NmtCommandFrames) {
  EXPECT_EQ(MakeNmtCommand(NmtCommand::kStart, 3), CanFrame::Standard(0x000, {0x01, 0x03}));
  EXPECT_EQ(MakeNmtCommand(NmtCommand::kResetCommunication, 0), CanFrame::Standard(0x000, {0x82, 0x00}));
  NmtCommand cmd;
  uint8_t node = 0;
  ASSERT_TRUE(ParseNmtCommand(CanFrame::Standard(0, {0x80, 7}), &cmd, &node));
  EXPECT_EQ(cmd, NmtCommand::kEnterPreOperational);
  EXPECT_EQ(node, 7);
  EXPECT_FALSE(ParseNmtCommand(CanFrame::Standard(0, {0x03, 7}), &cmd, &node)) << "unknown specifier";
  EXPECT_FALSE(ParseNmtCommand(CanFrame::Standard(0, {0x01}), &cmd, &node)) << "short";
  EXPECT_FALSE(ParseNmtCommand(CanFrame::Standard(0, {0x01, 200}), &cmd, &node)) << "node id";
  EXPECT_FALSE(ParseNmtCommand(CanFrame::Standard(1, {0x01, 1}), &cmd, &node)) << "COB-id";
}

TEST(CanopenProtocolTest, HeartbeatFrames) {
  EXPECT_EQ(MakeHeartbeat(0x7F, NmtState::kOperational), CanFrame::Standard(0x77F, {0x05}));
  EXPECT_EQ(MakeHeartbeat(2, NmtState::kBootUp), CanFrame::Standard(0x702, {0x00}));
  uint8_t node = 0;
  NmtState s;
  ASSERT_TRUE(ParseHeartbeat(CanFrame::Standard(0x703, {0x7F}), &node, &s));
  EXPECT_EQ(node, 3);
  EXPECT_EQ(s, NmtState::kPreOperational);
  ASSERT_TRUE(ParseHeartbeat(CanFrame::Standard(0x703, {0x85}), &node, &s)) << "toggle bit ignored";
  EXPECT_EQ(s, NmtState::kOperational);
  EXPECT_FALSE(ParseHeartbeat(CanFrame::Standard(0x703, {0x06}), &node, &s));
  EXPECT_FALSE(ParseHeartbeat(CanFrame::Standard(0x703, {0x05, 0}), &node, &s));
  EXPECT_FALSE(ParseHeartbeat(CanFrame::Standard(0x700, {0x05}), &node, &s));
  EXPECT_FALSE(ParseHeartbeat(CanFrame::Standard(0x603, {0x05}), &node, &s));
}

TEST(CanopenProtocolTest, EmcyRoundTripAndLayout) {
  Emcy e{kEmcyOverCurrent, ErrorRegisterFor(kEmcyOverCurrent), {1, 2, 3, 4, 5}};
  const CanFrame f = MakeEmcy(4, e);
  EXPECT_EQ(f, CanFrame::Standard(0x084, {0x10, 0x23, 0x03, 1, 2, 3, 4, 5}));
  uint8_t node = 0;
  Emcy got;
  ASSERT_TRUE(ParseEmcy(f, &node, &got));
  EXPECT_EQ(node, 4);
  EXPECT_EQ(got, e);
  ASSERT_TRUE(ParseEmcy(CanFrame::Standard(0x084, {0x30, 0x81, 0x11}), &node, &got)) << "vendor bytes optional";
  EXPECT_EQ(got.error_code, kEmcyHeartbeat);
  EXPECT_EQ(got.error_register, 0x11);
  EXPECT_EQ(got.vendor[0], 0);
  EXPECT_FALSE(ParseEmcy(CanFrame::Standard(0x084, {0x30, 0x81}), &node, &got));
  EXPECT_FALSE(ParseEmcy(CanFrame::Standard(0x080, {0, 0, 0, 0, 0, 0, 0, 0}), &node, &got)) << "SYNC";
}

TEST(CanopenProtocolTest, ErrorRegisterAndClasses) {
  EXPECT_EQ(ErrorRegisterFor(kEmcyNoError), 0);
  EXPECT_EQ(ErrorRegisterFor(kEmcyOverCurrent), kErrRegGeneric | kErrRegCurrent);
  EXPECT_EQ(ErrorRegisterFor(kEmcyDcLinkOverVoltage), kErrRegGeneric | kErrRegVoltage);
  EXPECT_EQ(ErrorRegisterFor(kEmcyOverTemperature), kErrRegGeneric | kErrRegTemperature);
  EXPECT_EQ(ErrorRegisterFor(kEmcyHeartbeat), kErrRegGeneric | kErrRegCommunication);
  EXPECT_EQ(EmcyErrorClass(kEmcyOverCurrent), "current");
  EXPECT_EQ(EmcyErrorClass(0xFF01), "device specific");
  EXPECT_EQ(EmcyErrorClass(0), "no error");
}

TEST(CanopenProtocolTest, LittleEndianHelpers) {
  uint8_t b[4];
  PutLe32(b, 0x11223344);
  EXPECT_THAT(b, ::testing::ElementsAre(0x44, 0x33, 0x22, 0x11));
  EXPECT_EQ(GetLe32(b), 0x11223344u);
  PutLe16(b, 0xBEEF);
  EXPECT_EQ(b[0], 0xEF);
  EXPECT_EQ(GetLe16(b), 0xBEEF);
  EXPECT_EQ(SecondsToDuration(0.25), std::chrono::milliseconds(250));
}

}  // namespace
}  // namespace avs::onboard::drivers::canopen
