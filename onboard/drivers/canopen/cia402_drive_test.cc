#include "onboard/drivers/canopen/cia402_drive.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>
#include <vector>

namespace avs::onboard::drivers::canopen {
namespace {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;

AxisConfig TestAxis(uint32_t node) { return AxisConfig{"axis", node, 4096, 24.0, false, 10.0, DefaultPdoLayout(node)}; }

// Drives one Cia402Drive by hand: frames in, a 10 ms cycle, frames out.
class AxisHarness {
 public:
  explicit AxisHarness(AxisConfig axis = TestAxis(1)) : drive_(axis, DrivesConfig{}), node_(axis.node_id) {
    drive_.Start(now_);
  }

  Cia402Drive& drive() { return drive_; }
  const AxisStatus& status() { return drive_.status(); }
  nanoseconds now() const { return now_; }

  void Feed(const CanFrame& f) { EXPECT_TRUE(drive_.OnFrame(f, now_)) << DebugString(f); }
  void Heartbeat(NmtState s) { Feed(MakeHeartbeat(static_cast<uint8_t>(node_), s)); }
  void Statusword(uint16_t sw, int32_t velocity = 0) {
    Feed(PackTpdo(DefaultPdoLayout(node_).tpdos[0], {sw, velocity, 0}));
  }
  void StatuswordFor(Cia402State s) { Statusword(static_cast<uint16_t>(canopen::StatuswordFor(s) | kSwRemote)); }
  void Position(int32_t counts) { Feed(PackTpdo(DefaultPdoLayout(node_).tpdos[1], {0, 0, counts})); }

  std::vector<CanFrame> Step(milliseconds dt = milliseconds(10)) {
    now_ += dt;
    hal::CanFrameBuffer tx(32);
    drive_.Step(now_, dt, &tx);
    return {tx.frames().begin(), tx.frames().end()};
  }
  // Steps and returns the (only) RPDO's values; fails if there is none.
  RxPdoValues StepRpdo(milliseconds dt = milliseconds(10)) {
    RxPdoValues v;
    uint8_t present = 0;
    bool found = false;
    for (const CanFrame& f : Step(dt)) {
      if (f.id == RpdoCobId(1, node_)) found = UnpackRpdo(DefaultPdoLayout(node_).rpdos[0], f, &v, &present);
    }
    EXPECT_TRUE(found) << "no RPDO this cycle";
    return v;
  }

  // Boot-up, NMT start, Operational, walk to Operation Enabled.
  void BringUp() {
    Heartbeat(NmtState::kBootUp);
    Step();
    Heartbeat(NmtState::kOperational);
    StatuswordFor(Cia402State::kSwitchOnDisabled);
    ASSERT_TRUE(drive_.Enable());
    EXPECT_EQ(StepRpdo().controlword, 0x0006);
    StatuswordFor(Cia402State::kReadyToSwitchOn);
    EXPECT_EQ(StepRpdo().controlword, 0x0007);
    StatuswordFor(Cia402State::kSwitchedOn);
    EXPECT_EQ(StepRpdo().controlword, 0x000F);
    StatuswordFor(Cia402State::kOperationEnabled);
    EXPECT_EQ(StepRpdo().controlword, 0x000F);
    ASSERT_EQ(status().state, AxisState::kOperationEnabled);
    Heartbeat(NmtState::kOperational);
  }

 private:
  Cia402Drive drive_;
  uint32_t node_;
  nanoseconds now_{0};
};

TEST(Cia402DriveTest, WaitsForTheDriveThenStartsTheNode) {
  AxisHarness h;
  EXPECT_TRUE(h.Step().empty());
  EXPECT_EQ(h.status().state, AxisState::kWaitingForDrive);
  h.Heartbeat(NmtState::kBootUp);
  const auto frames = h.Step();
  ASSERT_EQ(frames.size(), 1u) << "NMT start only; no RPDO before Operational";
  EXPECT_EQ(frames[0], CanFrame::Standard(0x000, {0x01, 0x01}));
  EXPECT_EQ(h.status().state, AxisState::kStartingNode);
  EXPECT_TRUE(h.Step().empty()) << "start is not repeated every cycle";
  // Still pre-operational after heartbeat_timeout_s: start again.
  h.Heartbeat(NmtState::kPreOperational);
  EXPECT_EQ(h.Step(milliseconds(300)).size(), 1u);
}

TEST(Cia402DriveTest, BringUpWritesTargetZeroUntilEnabled) {
  AxisHarness h;
  h.drive().SetVelocity(3.0);  // a command before enabling must not reach the drive
  h.Heartbeat(NmtState::kBootUp);
  h.Step();
  h.Heartbeat(NmtState::kOperational);
  h.StatuswordFor(Cia402State::kSwitchOnDisabled);
  RxPdoValues v = h.StepRpdo();
  EXPECT_EQ(v.controlword, 0x0006) << "disabled: shutdown to ready to switch on";
  EXPECT_EQ(h.status().state, AxisState::kDisabled);
  ASSERT_TRUE(h.drive().Enable());
  for (Cia402State s : {Cia402State::kSwitchOnDisabled, Cia402State::kReadyToSwitchOn, Cia402State::kSwitchedOn}) {
    h.StatuswordFor(s);
    v = h.StepRpdo();
    EXPECT_EQ(v.target_velocity, 0) << ToString(s);
    EXPECT_EQ(h.status().state, AxisState::kEnabling);
  }
  EXPECT_EQ(v.controlword, 0x000F) << "enable operation sent with target 0";
  h.StatuswordFor(Cia402State::kOperationEnabled);
  v = h.StepRpdo();
  EXPECT_EQ(h.status().state, AxisState::kOperationEnabled);
  EXPECT_EQ(v.target_velocity, h.drive().scaling().WheelVelocityToCounts(3.0));
}

TEST(Cia402DriveTest, SplitRpdosSendTargetVelocityFirst) {
  AxisConfig axis = TestAxis(1);
  axis.pdo.rpdos = {{0x201, {{PdoObject::kControlword, 0}}}, {0x301, {{PdoObject::kTargetVelocity, 0}}}};
  AxisHarness h(axis);
  h.Heartbeat(NmtState::kOperational);
  h.StatuswordFor(Cia402State::kSwitchedOn);
  h.drive().Enable();
  const auto frames = h.Step();
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0], CanFrame::Standard(0x301, {0, 0, 0, 0}));
  EXPECT_EQ(frames[1], CanFrame::Standard(0x201, {0x0F, 0x00}));
}

TEST(Cia402DriveTest, VelocityCommandsAreConvertedClampedAndSanitised) {
  AxisHarness h;
  h.BringUp();
  h.drive().SetVelocity(2 * std::numbers::pi);
  EXPECT_EQ(h.StepRpdo().target_velocity, 98304) << "4096 counts x 24:1 per wheel revolution";
  h.drive().SetVelocity(50.0);
  EXPECT_EQ(h.StepRpdo().target_velocity, h.drive().scaling().WheelVelocityToCounts(10.0));
  EXPECT_EQ(h.status().clamped_commands, 1u);
  h.drive().SetVelocity(std::nan(""));
  EXPECT_EQ(h.StepRpdo().target_velocity, 0);
  EXPECT_EQ(h.status().rejected_commands, 1u);
}

TEST(Cia402DriveTest, InvertedAxisFlipsCommandsAndFeedback) {
  AxisConfig axis = TestAxis(1);
  axis.invert = true;
  AxisHarness h(axis);
  h.BringUp();
  h.drive().SetVelocity(1.0);
  const int32_t counts = h.StepRpdo().target_velocity;
  EXPECT_LT(counts, 0);
  h.Statusword(canopen::StatuswordFor(Cia402State::kOperationEnabled), counts);
  h.Position(-1000);
  h.Step();
  EXPECT_NEAR(h.status().velocity_radps, 1.0, 1e-4);
  EXPECT_GT(h.status().position_rad, 0);
}

TEST(Cia402DriveTest, PositionIsUnwrappedAcrossInt32Overflow) {
  AxisHarness h;
  h.BringUp();
  h.Position(2147483000);
  h.Position(-2147483000);  // wrapped: +1296 counts
  EXPECT_EQ(h.status().position_counts, int64_t{2147483000} + 1296);
  h.Position(2147483000);  // and back
  EXPECT_EQ(h.status().position_counts, 2147483000);
  EXPECT_TRUE(h.status().feedback_valid);
}

TEST(Cia402DriveTest, BootTimeoutIsAFault) {
  AxisHarness h;
  h.Step(milliseconds(4990));
  EXPECT_EQ(h.status().faults, 0u);
  h.Step(milliseconds(20));
  EXPECT_EQ(h.status().faults, static_cast<uint32_t>(kAxisFaultBootTimeout));
  EXPECT_EQ(h.status().state, AxisState::kFault);
  EXPECT_FALSE(h.drive().Enable());
}

TEST(Cia402DriveTest, HeartbeatLossLatchesAndCommandsQuickStop) {
  AxisHarness h;
  h.BringUp();
  h.drive().SetVelocity(5.0);
  h.Step(milliseconds(290));  // heartbeat_timeout_s is 0.3 after the last heartbeat
  EXPECT_EQ(h.status().faults, 0u);
  const RxPdoValues v = h.StepRpdo(milliseconds(20));
  EXPECT_EQ(h.status().faults, static_cast<uint32_t>(kAxisFaultHeartbeatLost));
  EXPECT_EQ(h.status().state, AxisState::kFault);
  EXPECT_EQ(v.controlword, 0x0002) << "quick stop";
  EXPECT_EQ(v.target_velocity, 0);
  // The heartbeat coming back does not clear the fault.
  h.Heartbeat(NmtState::kOperational);
  for (int i = 0; i < 50; ++i) h.Step();
  EXPECT_EQ(h.status().state, AxisState::kFault);
}

TEST(Cia402DriveTest, EmcyFaultNeedsAnExplicitResetThenEnable) {
  AxisHarness h;
  h.BringUp();
  h.Feed(MakeEmcy(1, {kEmcyOverCurrent, ErrorRegisterFor(kEmcyOverCurrent), {}}));
  h.StatuswordFor(Cia402State::kFault);
  EXPECT_EQ(h.StepRpdo().controlword, 0x0000) << "drive in fault: hold disable voltage (bit 7 low)";
  EXPECT_EQ(h.status().faults, kAxisFaultEmcy | kAxisFaultDrive);
  EXPECT_EQ(h.status().first_fault, static_cast<uint32_t>(kAxisFaultEmcy));
  EXPECT_EQ(h.status().last_emcy.error_code, kEmcyOverCurrent);
  EXPECT_EQ(h.status().fault_events, 1u);

  // A drive that clears itself does not clear the master's latch.
  h.Heartbeat(NmtState::kOperational);
  h.StatuswordFor(Cia402State::kSwitchOnDisabled);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(h.StepRpdo().controlword, 0x0002);
  EXPECT_EQ(h.status().state, AxisState::kFault);

  h.StatuswordFor(Cia402State::kFault);
  h.Step();
  h.Heartbeat(NmtState::kOperational);
  h.drive().RequestFaultReset();
  EXPECT_EQ(h.StepRpdo().controlword, 0x0080) << "rising edge of bit 7";
  EXPECT_EQ(h.status().state, AxisState::kResettingFault);
  EXPECT_EQ(h.StepRpdo().controlword, 0x0080);
  h.StatuswordFor(Cia402State::kSwitchOnDisabled);
  EXPECT_EQ(h.StepRpdo().controlword, 0x0006);
  EXPECT_EQ(h.status().state, AxisState::kDisabled) << "reset leaves the axis disabled";
  EXPECT_EQ(h.status().faults, 0u);
  ASSERT_TRUE(h.drive().Enable());
  h.StatuswordFor(Cia402State::kReadyToSwitchOn);
  EXPECT_EQ(h.StepRpdo().controlword, 0x0007);
}

TEST(Cia402DriveTest, ResetThatDoesNotTakeFallsBackToFault) {
  AxisHarness h;
  h.BringUp();
  h.StatuswordFor(Cia402State::kFault);
  h.Step();
  h.drive().RequestFaultReset();
  for (int i = 0; i < 250; ++i) h.Step();  // enable_timeout_s = 2
  EXPECT_EQ(h.status().state, AxisState::kFault);
  EXPECT_EQ(h.status().fault_reset_failures, 1u);
}

TEST(Cia402DriveTest, ErrorResetEmcyIsNotAFault) {
  AxisHarness h;
  h.BringUp();
  h.Feed(MakeEmcy(1, {kEmcyNoError, 0, {}}));
  h.Step();
  EXPECT_EQ(h.status().faults, 0u);
  EXPECT_EQ(h.status().emcy_count, 1u);
}

TEST(Cia402DriveTest, LeavingOperationEnabledUnexpectedlyIsAFault) {
  AxisHarness h;
  h.BringUp();
  h.StatuswordFor(Cia402State::kQuickStopActive);  // e.g. the drive's own heartbeat consumer fired
  h.Step();
  EXPECT_EQ(h.status().faults, static_cast<uint32_t>(kAxisFaultUnexpectedState));
}

TEST(Cia402DriveTest, UnexpectedBootUpIsAFault) {
  AxisHarness h;
  h.BringUp();
  h.Heartbeat(NmtState::kBootUp);
  const auto frames = h.Step();
  EXPECT_EQ(h.status().faults & kAxisFaultUnexpectedBoot, static_cast<uint32_t>(kAxisFaultUnexpectedBoot));
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames[0], CanFrame::Standard(0x000, {0x01, 0x01})) << "restarted so the quick stop can reach it";
}

TEST(Cia402DriveTest, EnableTimeout) {
  AxisHarness h;
  h.Heartbeat(NmtState::kOperational);
  h.StatuswordFor(Cia402State::kSwitchOnDisabled);
  h.drive().Enable();
  for (int i = 0; i < 150; ++i) {
    if (i % 10 == 0) h.Heartbeat(NmtState::kOperational);
    h.StatuswordFor(Cia402State::kSwitchOnDisabled);  // e.g. safe torque off active
    h.Step(milliseconds(15));
  }
  EXPECT_EQ(h.status().faults, static_cast<uint32_t>(kAxisFaultEnableTimeout));
}

TEST(Cia402DriveTest, QuickStopAndDisable) {
  AxisHarness h;
  h.BringUp();
  h.drive().SetVelocity(2.0);
  h.drive().QuickStop();
  RxPdoValues v = h.StepRpdo();
  EXPECT_EQ(v.controlword, 0x0002);
  EXPECT_EQ(v.target_velocity, 0);
  EXPECT_EQ(h.status().state, AxisState::kQuickStop);
  EXPECT_EQ(h.status().faults, 0u) << "a commanded quick stop is not a fault";
  h.drive().Disable();
  h.StatuswordFor(Cia402State::kOperationEnabled);
  EXPECT_EQ(h.StepRpdo().controlword, 0x0007) << "disable operation first";
  h.StatuswordFor(Cia402State::kSwitchedOn);
  EXPECT_EQ(h.StepRpdo().controlword, 0x0006);
}

TEST(Cia402DriveTest, IgnoresOtherNodesAndCountsMalformedFrames) {
  AxisHarness h;
  EXPECT_FALSE(h.drive().OnFrame(MakeHeartbeat(2, NmtState::kOperational), h.now()));
  EXPECT_FALSE(h.drive().OnFrame(CanFrame::Standard(0x182, {0, 0}), h.now()));
  EXPECT_TRUE(h.drive().OnFrame(CanFrame::Standard(0x181, {0x37}), h.now())) << "ours, but short";
  EXPECT_TRUE(h.drive().OnFrame(CanFrame::Standard(0x701, {0x33}), h.now()));
  EXPECT_EQ(h.status().malformed_frames, 2u);
}

}  // namespace
}  // namespace avs::onboard::drivers::canopen
