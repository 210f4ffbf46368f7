#include "onboard/drivers/canopen/cia402.h"

#include <gtest/gtest.h>

namespace avs::onboard::drivers::canopen {
namespace {

struct StatuswordCase {
  uint16_t statusword;
  Cia402State state;
};

// CiA 402-2 Table 30, with don't-care bits both clear and set.
TEST(Cia402Test, StatuswordTable) {
  const StatuswordCase cases[] = {
      {0x0000, Cia402State::kNotReadyToSwitchOn},
      {0x0010, Cia402State::kNotReadyToSwitchOn},  // voltage enabled is don't-care
      {0xFF30, Cia402State::kNotReadyToSwitchOn},  // x0xx 0000 with high bits set
      {0x0040, Cia402State::kSwitchOnDisabled},
      {0x0250, Cia402State::kSwitchOnDisabled},  // remote + voltage
      {0x0060, Cia402State::kSwitchOnDisabled},  // bit 5 is don't-care here
      {0x0021, Cia402State::kReadyToSwitchOn},
      {0x0231, Cia402State::kReadyToSwitchOn},
      {0x0023, Cia402State::kSwitchedOn},
      {0x0233, Cia402State::kSwitchedOn},
      {0x0027, Cia402State::kOperationEnabled},
      {0x0637, Cia402State::kOperationEnabled},  // target reached + remote
      {0x0007, Cia402State::kQuickStopActive},
      {0x0217, Cia402State::kQuickStopActive},
      {0x000F, Cia402State::kFaultReactionActive},
      {0x003F, Cia402State::kFaultReactionActive},
      {0x0008, Cia402State::kFault},
      {0x0238, Cia402State::kFault},
      {0x0288, Cia402State::kFault},    // warning set
      {0x0001, Cia402State::kUnknown},  // ready without quick stop bit: no state
      {0x0061, Cia402State::kUnknown},  // ready with switch-on-disabled set
  };
  for (const auto& c : cases) {
    EXPECT_EQ(DecodeStatusword(c.statusword), c.state) << std::hex << "0x" << c.statusword;
  }
}

TEST(Cia402Test, CanonicalStatuswordsDecodeToTheirState) {
  for (Cia402State s : {Cia402State::kNotReadyToSwitchOn, Cia402State::kSwitchOnDisabled, Cia402State::kReadyToSwitchOn,
                        Cia402State::kSwitchedOn, Cia402State::kOperationEnabled, Cia402State::kQuickStopActive,
                        Cia402State::kFaultReactionActive, Cia402State::kFault}) {
    EXPECT_EQ(DecodeStatusword(StatuswordFor(s)), s) << ToString(s);
  }
  EXPECT_EQ(StatuswordFor(Cia402State::kOperationEnabled), 0x0037);
  EXPECT_EQ(StatuswordFor(Cia402State::kQuickStopActive) & kSwQuickStop, 0) << "quick stop is active low";
}

// CiA 402-2 Table 28.
TEST(Cia402Test, ControlwordCommands) {
  EXPECT_EQ(ControlwordFor(Cia402Command::kShutdown), 0x0006);
  EXPECT_EQ(ControlwordFor(Cia402Command::kSwitchOn), 0x0007);
  EXPECT_EQ(ControlwordFor(Cia402Command::kEnableOperation), 0x000F);
  EXPECT_EQ(ControlwordFor(Cia402Command::kDisableVoltage), 0x0000);
  EXPECT_EQ(ControlwordFor(Cia402Command::kQuickStop), 0x0002);
  EXPECT_EQ(ControlwordFor(Cia402Command::kFaultReset), 0x0080);
}

TEST(Cia402Test, DeviceSideControlwordDecoding) {
  struct Case {
    uint16_t cw;
    Cia402Command cmd;
  };
  const Case cases[] = {
      {0x0006, Cia402Command::kShutdown},        {0x000E, Cia402Command::kShutdown},  // bit 3 don't-care
      {0x0007, Cia402Command::kSwitchOn},        {0x000F, Cia402Command::kEnableOperation},
      {0x010F, Cia402Command::kEnableOperation},  // halt bit is not a state command
      {0x0000, Cia402Command::kDisableVoltage},  {0x000D, Cia402Command::kDisableVoltage},
      {0x0005, Cia402Command::kDisableVoltage},  {0x0002, Cia402Command::kQuickStop},
      {0x000B, Cia402Command::kQuickStop},       {0x0080, Cia402Command::kFaultReset},
      {0x008F, Cia402Command::kFaultReset},
  };
  for (const auto& c : cases) EXPECT_EQ(DecodeControlword(c.cw), c.cmd) << std::hex << "0x" << c.cw;
  for (Cia402Command c : {Cia402Command::kShutdown, Cia402Command::kSwitchOn, Cia402Command::kEnableOperation,
                          Cia402Command::kDisableVoltage, Cia402Command::kQuickStop, Cia402Command::kFaultReset}) {
    EXPECT_EQ(DecodeControlword(ControlwordFor(c)), c) << ToString(c);
  }
}

}  // namespace
}  // namespace avs::onboard::drivers::canopen
