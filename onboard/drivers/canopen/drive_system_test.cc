#include "onboard/drivers/canopen/drive_system.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

#include "onboard/hal/can/fake_can_bus.h"

namespace avs::onboard::drivers::canopen {
namespace {

using hal::FakeCanBus;
using std::chrono::milliseconds;
using std::chrono::nanoseconds;
using ::testing::HasSubstr;

DrivesConfig TwoAxes() {
  DrivesConfig c;
  c.axes.push_back({"left", 1, 4096, 24.0, false, 10.0, DefaultPdoLayout(1)});
  c.axes.push_back({"right", 2, 4096, 24.0, true, 10.0, DefaultPdoLayout(2)});
  return c;
}

class DriveSystemTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(bus_.Configure().ok());
    ASSERT_TRUE(bus_.Activate().ok());
    ASSERT_TRUE(system_.Configure().ok());
    ASSERT_TRUE(system_.Activate(now_).ok());
  }

  // One control cycle; `script` injects what the drives "sent" since the last.
  std::vector<hal::CanFrame> Cycle() {
    now_ += milliseconds(10);
    bus_.ClearSent();
    system_.Read(now_);
    system_.Write(now_, milliseconds(10));
    return bus_.sent();
  }
  void DriveSays(uint8_t node, Cia402State s) {
    bus_.Inject(MakeHeartbeat(node, NmtState::kOperational));
    bus_.Inject(PackTpdo(DefaultPdoLayout(node).tpdos[0], {StatuswordFor(s), 0, 0}));
  }
  // Plays both drives through bring-up by answering each controlword.
  void BringUpBoth() {
    ASSERT_TRUE(system_.Enable());
    for (Cia402State s : {Cia402State::kSwitchOnDisabled, Cia402State::kReadyToSwitchOn, Cia402State::kSwitchedOn,
                          Cia402State::kOperationEnabled}) {
      DriveSays(1, s);
      DriveSays(2, s);
      Cycle();
    }
    ASSERT_TRUE(system_.status().all_enabled);
  }
  static std::optional<RxPdoValues> Rpdo(const std::vector<hal::CanFrame>& frames, uint8_t node) {
    for (const auto& f : frames) {
      RxPdoValues v;
      uint8_t present = 0;
      if (UnpackRpdo(DefaultPdoLayout(node).rpdos[0], f, &v, &present)) return v;
    }
    return std::nullopt;
  }

  FakeCanBus bus_;
  DriveSystem system_{TwoAxes(), &bus_};
  nanoseconds now_{0};
};

TEST_F(DriveSystemTest, MasterHeartbeatBootUpThenOperationalEveryPeriod) {
  auto frames = Cycle();
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames[0], hal::CanFrame::Standard(0x77F, {0x00})) << "boot-up first";
  int heartbeats = 0;
  for (int i = 0; i < 100; ++i) {  // one second
    for (const auto& f : Cycle()) {
      if (f.id == 0x77F) {
        EXPECT_EQ(f.data[0], 0x05);
        ++heartbeats;
      }
    }
  }
  EXPECT_EQ(heartbeats, 10);
}

TEST_F(DriveSystemTest, BringsUpEveryAxisAndSendsConvertedVelocities) {
  BringUpBoth();
  const double w[] = {1.0, 1.0};
  ASSERT_TRUE(system_.SetWheelVelocities(w));
  const auto frames = Cycle();
  const int32_t counts = system_.axis(0).scaling().WheelVelocityToCounts(1.0);
  EXPECT_EQ(Rpdo(frames, 1)->target_velocity, counts);
  EXPECT_EQ(Rpdo(frames, 2)->target_velocity, -counts) << "right axis is inverted";
  EXPECT_EQ(system_.FindAxis("right"), 1u);
  EXPECT_EQ(system_.FindAxis("middle"), std::nullopt);
}

TEST_F(DriveSystemTest, AnyFaultStopsEveryAxisUntilReset) {
  BringUpBoth();
  const double w[] = {2.0, 2.0};
  system_.SetWheelVelocities(w);
  bus_.Inject(MakeEmcy(2, {kEmcyOverTemperature, ErrorRegisterFor(kEmcyOverTemperature), {}}));
  DriveSays(2, Cia402State::kFault);
  DriveSays(1, Cia402State::kOperationEnabled);
  auto frames = Cycle();
  EXPECT_TRUE(system_.status().stop_latched);
  EXPECT_EQ(system_.status().faulted_axes, 0b10u);
  EXPECT_EQ(Rpdo(frames, 1)->controlword, 0x0002) << "healthy axis quick-stopped";
  EXPECT_EQ(Rpdo(frames, 1)->target_velocity, 0);
  EXPECT_EQ(Rpdo(frames, 2)->target_velocity, 0);
  EXPECT_FALSE(system_.Enable()) << "no re-enable while the stop is latched";

  for (int i = 0; i < 20; ++i) {
    DriveSays(1, Cia402State::kSwitchOnDisabled);
    DriveSays(2, Cia402State::kFault);
    frames = Cycle();
  }
  EXPECT_TRUE(system_.status().stop_latched) << "nothing resets on its own";
  EXPECT_EQ(system_.axis_status(1).state, AxisState::kFault);

  system_.RequestFaultReset();
  DriveSays(2, Cia402State::kFault);
  frames = Cycle();
  EXPECT_EQ(Rpdo(frames, 2)->controlword, 0x0080);
  DriveSays(2, Cia402State::kSwitchOnDisabled);
  Cycle();
  Cycle();
  EXPECT_FALSE(system_.status().stop_latched);
  EXPECT_EQ(system_.status().stop_events, 1u);
  EXPECT_TRUE(system_.Enable());
}

TEST_F(DriveSystemTest, BusOffLatchesTheStop) {
  BringUpBoth();
  bus_.set_state(hal::CanBusState::kBusOff);
  DriveSays(1, Cia402State::kOperationEnabled);
  EXPECT_EQ(system_.Read(now_), DriveIoResult::kBusError);
  Cycle();
  EXPECT_TRUE(system_.status().stop_latched);
  EXPECT_EQ(system_.status().bus_state, hal::CanBusState::kBusOff);
  bus_.set_state(hal::CanBusState::kErrorActive);
  Cycle();
  EXPECT_TRUE(system_.status().stop_latched);
  system_.RequestFaultReset();
  Cycle();
  EXPECT_FALSE(system_.status().stop_latched);
}

// The RPDO controlword the master sent to `node` this cycle (-1: none).
int Controlword(const std::vector<hal::CanFrame>& frames, uint8_t node) {
  for (const auto& f : frames) {
    RxPdoValues v;
    uint8_t present = 0;
    if (UnpackRpdo(DefaultPdoLayout(node).rpdos[0], f, &v, &present)) return v.controlword;
  }
  return -1;
}

TEST_F(DriveSystemTest, HeartbeatEmcyIsResetAfterTheHoldAndTheAxesComeBackAtZero) {
  BringUpBoth();
  const double w[] = {2.0, 2.0};
  system_.SetWheelVelocities(w);
  DriveSays(1, Cia402State::kOperationEnabled);
  DriveSays(2, Cia402State::kOperationEnabled);
  Cycle();
  // Drive 1 lost our heartbeat: EMCY 0x8130, then Fault (abort connection option 1).
  bus_.Inject(MakeEmcy(1, {kEmcyHeartbeat, ErrorRegisterFor(kEmcyHeartbeat), {}}));
  DriveSays(1, Cia402State::kFault);
  DriveSays(2, Cia402State::kOperationEnabled);
  Cycle();
  const nanoseconds latched_at = now_;
  EXPECT_TRUE(system_.status().stop_latched);
  EXPECT_TRUE(system_.status().recovering);
  EXPECT_FALSE(system_.Enable());

  nanoseconds reset_at{-1};
  for (int i = 0; i < 100 && reset_at.count() < 0; ++i) {
    DriveSays(1, Cia402State::kFault);
    DriveSays(2, Cia402State::kSwitchOnDisabled);
    const auto frames = Cycle();
    EXPECT_EQ(Controlword(frames, 2), 0x0002) << "the healthy axis stays quick-stopped";
    if (Controlword(frames, 1) == 0x0080) reset_at = now_;
  }
  ASSERT_GE(reset_at.count(), 0) << "no fault reset";
  EXPECT_GE(reset_at - latched_at, system_.recovery_hold()) << "not before the hold time";
  EXPECT_LE(reset_at - latched_at, system_.recovery_hold() + milliseconds(10));
  ASSERT_EQ(system_.recovery_events().size(), 1u);
  const RecoveryEvent& e = system_.recovery_events()[0];
  EXPECT_EQ(e.kind, RecoveryEventKind::kResetIssued);
  EXPECT_EQ(e.axis, 0);
  EXPECT_EQ(DescribeRecoveryEvent(e, "left"),
            "drives: fault reset after EMCY 0x8130 on axis left (1 of 3 this minute)");
  EXPECT_EQ(system_.status().auto_fault_resets, 1u);
  EXPECT_EQ(system_.axis_status(1).state, AxisState::kQuickStop) << "only the faulted axis is reset";

  // The drive leaves Fault; the stop clears and, Enable() having been the
  // last demand, both axes walk back to Operation Enabled with target 0.
  for (Cia402State s : {Cia402State::kSwitchOnDisabled, Cia402State::kSwitchOnDisabled, Cia402State::kReadyToSwitchOn,
                        Cia402State::kSwitchedOn, Cia402State::kOperationEnabled, Cia402State::kOperationEnabled}) {
    DriveSays(1, s);
    DriveSays(2, s);
    const auto frames = Cycle();
    for (uint8_t node : {1, 2}) {
      if (const auto v = Rpdo(frames, node)) {
        EXPECT_EQ(v->target_velocity, 0) << "the old command is over";
      }
    }
  }
  EXPECT_FALSE(system_.status().stop_latched);
  EXPECT_FALSE(system_.status().recovering);
  EXPECT_TRUE(system_.status().all_enabled);
  EXPECT_EQ(system_.axis_status(0).command_radps, 0.0);
  EXPECT_EQ(system_.status().stop_events, 1u);
}

TEST_F(DriveSystemTest, AFaultNoEmcyExplainsStaysLatchedForAPerson) {
  BringUpBoth();
  bool reported = false;
  for (int i = 0; i < 300; ++i) {  // 3 s
    DriveSays(1, Cia402State::kFault);
    DriveSays(2, i == 0 ? Cia402State::kOperationEnabled : Cia402State::kSwitchOnDisabled);
    const auto frames = Cycle();
    EXPECT_NE(Controlword(frames, 1), 0x0080) << "no reset at cycle " << i;
    EXPECT_FALSE(system_.status().recovering);
    for (const RecoveryEvent& e : system_.recovery_events()) {
      EXPECT_EQ(e.kind, RecoveryEventKind::kNeedsOperator);
      EXPECT_EQ(e.diagnosis.fault_bit, static_cast<uint32_t>(kAxisFaultDrive));
      EXPECT_FALSE(reported) << "reported once";
      reported = true;
    }
  }
  EXPECT_TRUE(reported);
  EXPECT_TRUE(system_.status().stop_latched);
  EXPECT_EQ(system_.status().auto_fault_resets, 0u);
  EXPECT_EQ(system_.status().faults_left_latched, 1u);
}

TEST_F(DriveSystemTest, NoResetWhileOurHeartbeatCannotGoOut) {
  BringUpBoth();
  bus_.Inject(MakeEmcy(1, {kEmcyHeartbeat, ErrorRegisterFor(kEmcyHeartbeat), {}}));
  bus_.set_send_result(hal::CanSendResult::kQueueFull);
  for (int i = 0; i < 100; ++i) {
    DriveSays(1, Cia402State::kSwitchOnDisabled);
    DriveSays(2, i == 0 ? Cia402State::kOperationEnabled : Cia402State::kSwitchOnDisabled);
    Cycle();
  }
  EXPECT_TRUE(system_.status().stop_latched);
  EXPECT_EQ(system_.status().auto_fault_resets, 0u) << "the drive would not hear us";
  EXPECT_FALSE(system_.status().recovering);
  bus_.set_send_result(hal::CanSendResult::kOk);
  nanoseconds first_heartbeat{-1}, reset_at{-1};
  for (int i = 0; i < 100 && reset_at.count() < 0; ++i) {
    DriveSays(1, Cia402State::kSwitchOnDisabled);
    DriveSays(2, Cia402State::kSwitchOnDisabled);
    const auto frames = Cycle();
    for (const auto& f : frames) {
      if (f.id == 0x77F && first_heartbeat.count() < 0) first_heartbeat = now_;
    }
    if (system_.status().auto_fault_resets > 0) reset_at = now_;
  }
  ASSERT_GE(first_heartbeat.count(), 0);
  ASSERT_GE(reset_at.count(), 0);
  EXPECT_GE(reset_at - first_heartbeat, system_.recovery_hold()) << "our heartbeat out for the hold time first";
  for (int i = 0; i < 3; ++i) {
    DriveSays(1, Cia402State::kSwitchOnDisabled);
    DriveSays(2, Cia402State::kSwitchOnDisabled);
    Cycle();
  }
  EXPECT_FALSE(system_.status().stop_latched);
}

TEST_F(DriveSystemTest, ASilentDriveIsResetOnceItsHeartbeatHasBeenBackForTheHold) {
  BringUpBoth();
  for (int i = 0; i < 50; ++i) {  // drive 1 silent for 0.5 s (a bus glitch, no reboot)
    DriveSays(2, Cia402State::kOperationEnabled);
    Cycle();
  }
  ASSERT_NE(system_.axis_status(0).faults & kAxisFaultHeartbeatLost, 0u);
  EXPECT_FALSE(system_.status().recovering) << "nothing to wait for while it is silent";
  EXPECT_EQ(system_.status().auto_fault_resets, 0u);
  const nanoseconds back_at = now_ + milliseconds(10);
  nanoseconds reset_at{-1};
  for (int i = 0; i < 100 && reset_at.count() < 0; ++i) {
    DriveSays(1, Cia402State::kSwitchOnDisabled);
    DriveSays(2, Cia402State::kSwitchOnDisabled);
    Cycle();
    if (i > 0) {
      EXPECT_TRUE(system_.status().recovering || system_.status().auto_fault_resets > 0) << i;
    }
    if (system_.status().auto_fault_resets > 0) reset_at = now_;
  }
  ASSERT_GE(reset_at.count(), 0);
  EXPECT_GE(reset_at - back_at, system_.recovery_hold());
  EXPECT_EQ(DescribeRecoveryEvent(system_.recovery_events()[0], "left"),
            "drives: fault reset after heartbeat lost on axis left (1 of 3 this minute)");
}

TEST_F(DriveSystemTest, RejectsWrongSizedOrNonFiniteCommands) {
  const double one[] = {1.0};
  EXPECT_FALSE(system_.SetWheelVelocities(one));
  const double bad[] = {1.0, std::numeric_limits<double>::infinity()};
  EXPECT_FALSE(system_.SetWheelVelocities(bad));
  EXPECT_EQ(system_.axis_status(1).command_radps, 0.0);
  EXPECT_EQ(system_.axis_status(0).command_radps, 1.0);
}

TEST_F(DriveSystemTest, CountsFramesNobodyClaims) {
  bus_.Inject(hal::CanFrame::Standard(0x123, {1}));
  bus_.Inject(MakeHeartbeat(9, NmtState::kOperational));
  Cycle();
  EXPECT_EQ(system_.status().unknown_frames, 2u);
  EXPECT_EQ(system_.status().frames_received, 2u);
}

TEST_F(DriveSystemTest, DeactivateSendsAFinalQuickStop) {
  BringUpBoth();
  bus_.ClearSent();
  ASSERT_TRUE(system_.Deactivate().ok());
  EXPECT_EQ(Rpdo(bus_.sent(), 1)->controlword, 0x0002);
  EXPECT_EQ(Rpdo(bus_.sent(), 2)->controlword, 0x0002);
  EXPECT_EQ(system_.Read(now_), DriveIoResult::kNotActive);
}

TEST(DriveSystemConfigTest, ConfigureValidates) {
  FakeCanBus bus;
  DrivesConfig c = TwoAxes();
  c.axes[1].node_id = 1;
  DriveSystem s(c, &bus);
  EXPECT_THAT(s.Configure().message(), HasSubstr("drives.axes[1].node_id: duplicate node id 1"));
  DriveSystem no_bus(TwoAxes(), nullptr);
  EXPECT_FALSE(no_bus.Configure().ok());
  DriveSystem early(TwoAxes(), &bus);
  EXPECT_EQ(early.Activate(nanoseconds(0)).code(), absl::StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace avs::onboard::drivers::canopen
