#include "tools/sim/drives/sim_cia402_drive.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>
#include <optional>
#include <vector>

namespace avs::sim {
namespace {

using canopen::Cia402State;
using canopen::NmtCommand;
using canopen::NmtState;
using std::chrono::milliseconds;
using std::chrono::nanoseconds;

// `master_timeout_s` 0 disables the heartbeat consumer, so tests that are not
// about it need not feed master heartbeats.
SimDriveOptions Options(double master_timeout_s = 0.0) {
  SimDriveOptions o;
  o.master_heartbeat_timeout_s = master_timeout_s;
  o.node_id = 1;
  o.master_node_id = 127;
  o.pdo = canopen::DefaultPdoLayout(1);
  o.encoder_counts_per_rev = 1000;
  o.gear_ratio = 10.0;
  o.profile_acceleration_cps2 = 100000;
  o.quick_stop_deceleration_cps2 = 200000;
  o.max_motor_velocity_cps = 50000;
  return o;
}

class SimDriveTest : public ::testing::Test {
 protected:
  SimDriveTest() : SimDriveTest(Options()) {}
  explicit SimDriveTest(SimDriveOptions o) : drive_(std::move(o)) {}

  std::vector<CanFrame> Step(milliseconds dt = milliseconds(10)) {
    now_ += dt;
    CanFrameBuffer tx(32);
    drive_.Step(now_, dt, &tx);
    return {tx.frames().begin(), tx.frames().end()};
  }
  void Send(const CanFrame& f) { drive_.OnFrame(f, now_); }
  void Nmt(NmtCommand c, uint8_t node = 1) { Send(canopen::MakeNmtCommand(c, node)); }
  void MasterHeartbeat() { Send(canopen::MakeHeartbeat(127, NmtState::kOperational)); }
  void Rpdo(uint16_t cw, int32_t target = 0) { Send(canopen::PackRpdo(drive_.options().pdo.rpdos[0], {cw, target})); }
  // Boots, starts and enables the drive.
  void Enable() {
    while (!drive_.booted()) Step();
    Nmt(NmtCommand::kStart);
    MasterHeartbeat();
    Rpdo(0x06);
    Rpdo(0x07);
    Rpdo(0x0F);
    ASSERT_EQ(drive_.state(), Cia402State::kOperationEnabled);
  }
  static std::optional<canopen::TxPdoValues> Tpdo1(const std::vector<CanFrame>& frames) {
    for (const CanFrame& f : frames) {
      canopen::TxPdoValues v;
      uint8_t present = 0;
      if (canopen::UnpackTpdo(canopen::DefaultPdoLayout(1).tpdos[0], f, &v, &present)) return v;
    }
    return std::nullopt;
  }
  static int Count(const std::vector<CanFrame>& frames, uint32_t id) {
    int n = 0;
    for (const CanFrame& f : frames) n += f.id == id;
    return n;
  }

  SimCia402Drive drive_;
  nanoseconds now_{0};
};

// With the heartbeat consumer of the master enabled (0x1016 = 0.3 s).
class SimDriveConsumerTest : public SimDriveTest {
 protected:
  SimDriveConsumerTest() : SimDriveTest(Options(0.3)) {}
};

TEST_F(SimDriveTest, BootsAfterTheDelayThenSendsPreOperationalHeartbeats) {
  std::vector<CanFrame> frames;
  while (frames.empty() && now_ < milliseconds(500)) frames = Step();
  EXPECT_EQ(now_, milliseconds(60)) << "first step (power-on) at 10 ms + boot delay 50 ms";
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0], CanFrame::Standard(0x701, {0x00})) << "boot-up message";
  EXPECT_EQ(drive_.nmt_state(), NmtState::kPreOperational);
  EXPECT_EQ(drive_.state(), Cia402State::kSwitchOnDisabled);
  std::vector<CanFrame> all;
  for (int i = 0; i < 30; ++i) {
    for (const CanFrame& f : Step()) all.push_back(f);
  }
  EXPECT_EQ(Count(all, 0x701), 3) << "every 100 ms";
  EXPECT_EQ(all[0], CanFrame::Standard(0x701, {0x7F}));
  EXPECT_EQ(Count(all, 0x181), 0) << "no PDOs in pre-operational";
}

TEST_F(SimDriveTest, RpdosNeedOperational) {
  while (!drive_.booted()) Step();
  Rpdo(0x06);
  EXPECT_EQ(drive_.state(), Cia402State::kSwitchOnDisabled);
  EXPECT_EQ(drive_.counters().rpdos_ignored, 1u);
  Nmt(NmtCommand::kStart, 2);  // another node
  EXPECT_EQ(drive_.nmt_state(), NmtState::kPreOperational);
  Nmt(NmtCommand::kStart, 0);  // all nodes
  EXPECT_EQ(drive_.nmt_state(), NmtState::kOperational);
  Rpdo(0x06);
  EXPECT_EQ(drive_.state(), Cia402State::kReadyToSwitchOn);
}

TEST_F(SimDriveTest, TpdosOnStartPeriodicallyAndOnStatuswordChange) {
  while (!drive_.booted()) Step();
  Nmt(NmtCommand::kStart);
  auto frames = Step(milliseconds(1));
  ASSERT_TRUE(Tpdo1(frames).has_value()) << "right after start";
  EXPECT_EQ(Tpdo1(frames)->statusword, 0x0240) << "switch on disabled + remote";
  EXPECT_EQ(Count(frames, 0x281), 1) << "position TPDO too";
  EXPECT_FALSE(Tpdo1(Step(milliseconds(1))).has_value()) << "event timer 10 ms";
  Rpdo(0x06);
  frames = Step(milliseconds(1));
  ASSERT_TRUE(Tpdo1(frames).has_value()) << "statusword changed";
  EXPECT_EQ(Tpdo1(frames)->statusword, 0x0231);
  EXPECT_FALSE(Tpdo1(Step(milliseconds(5))).has_value());
  EXPECT_TRUE(Tpdo1(Step(milliseconds(5))).has_value());
}

// CiA 402-2 Figure 14 transitions, driven only by controlwords.
TEST_F(SimDriveTest, StateMachineTransitions) {
  while (!drive_.booted()) Step();
  Nmt(NmtCommand::kStart);
  struct Case {
    uint16_t cw;
    Cia402State after;
  };
  const Case walk[] = {
      {0x0007, Cia402State::kSwitchOnDisabled},  // switch on is not valid from SOD
      {0x0006, Cia402State::kReadyToSwitchOn},   // 2
      {0x0007, Cia402State::kSwitchedOn},        // 3
      {0x0006, Cia402State::kReadyToSwitchOn},   // 6
      {0x000F, Cia402State::kOperationEnabled},  // 3 + 4
      {0x0007, Cia402State::kSwitchedOn},        // 5
      {0x000F, Cia402State::kOperationEnabled},  // 4
      {0x0006, Cia402State::kReadyToSwitchOn},   // 8
      {0x0000, Cia402State::kSwitchOnDisabled},  // 7
      {0x0006, Cia402State::kReadyToSwitchOn},  {0x0007, Cia402State::kSwitchedOn},
      {0x0002, Cia402State::kSwitchOnDisabled},  // 10
      {0x0006, Cia402State::kReadyToSwitchOn},  {0x000F, Cia402State::kOperationEnabled},
      {0x0000, Cia402State::kSwitchOnDisabled},  // 9
      {0x0006, Cia402State::kReadyToSwitchOn},  {0x000F, Cia402State::kOperationEnabled},
      {0x0002, Cia402State::kQuickStopActive},   // 11
      {0x000F, Cia402State::kQuickStopActive},   // option code 2: no way back to enabled
      {0x0000, Cia402State::kSwitchOnDisabled},  // 12
  };
  for (const Case& c : walk) {
    Rpdo(c.cw);
    EXPECT_EQ(drive_.state(), c.after) << std::hex << "cw 0x" << c.cw;
    EXPECT_EQ(canopen::DecodeStatusword(drive_.statusword()), c.after);
  }
}

TEST_F(SimDriveTest, FollowsTheTargetWithTheAccelerationLimit) {
  Enable();
  Rpdo(0x0F, 10000);
  for (int i = 0; i < 5; ++i) Step();
  EXPECT_DOUBLE_EQ(drive_.motor_velocity_cps(), 5000) << "100000 counts/s^2 for 50 ms";
  EXPECT_NEAR(drive_.position_counts(), 0.5 * 100000 * 0.05 * 0.05, 1e-6);
  for (int i = 0; i < 10; ++i) Step();
  EXPECT_DOUBLE_EQ(drive_.motor_velocity_cps(), 10000);
  const auto tpdo = Tpdo1(Step());
  ASSERT_TRUE(tpdo.has_value());
  EXPECT_EQ(tpdo->velocity_actual, 10000);
  EXPECT_NE(tpdo->statusword & canopen::kSwTargetReached, 0);
  // Wheel units for the physics: 1000 counts x 10:1 per wheel revolution.
  EXPECT_NEAR(drive_.wheel_velocity_radps(), 10000 / (1000 * 10 / (2 * std::numbers::pi)), 1e-12);
  Rpdo(0x0F, 1000000);
  for (int i = 0; i < 100; ++i) Step();
  EXPECT_DOUBLE_EQ(drive_.motor_velocity_cps(), 50000) << "clamped to the motor speed limit";
  EXPECT_NE(drive_.statusword() & canopen::kSwInternalLimit, 0);
  Rpdo(0x010F, 1000000);  // halt
  for (int i = 0; i < 100; ++i) Step();
  EXPECT_EQ(drive_.motor_velocity_cps(), 0);
}

TEST_F(SimDriveTest, QuickStopRampsDownThenSwitchOnDisabled) {
  Enable();
  Rpdo(0x0F, 20000);
  for (int i = 0; i < 30; ++i) Step();
  Rpdo(0x02, 20000);
  EXPECT_EQ(drive_.state(), Cia402State::kQuickStopActive);
  Step();
  EXPECT_DOUBLE_EQ(drive_.motor_velocity_cps(), 18000) << "200000 counts/s^2";
  for (int i = 0; i < 9; ++i) Step();
  EXPECT_EQ(drive_.motor_velocity_cps(), 0);
  EXPECT_EQ(drive_.state(), Cia402State::kSwitchOnDisabled);
  EXPECT_EQ(drive_.counters().quick_stops, 1u);
}

TEST_F(SimDriveConsumerTest, MasterHeartbeatTimeoutQuickStopsAndSendsEmcy) {
  Enable();
  Rpdo(0x0F, 20000);
  std::vector<CanFrame> frames;
  for (int i = 0; i < 30; ++i) frames = Step();  // last master heartbeat at boot (60 ms), timeout 0.3 s
  EXPECT_EQ(drive_.state(), Cia402State::kOperationEnabled);
  frames = Step();  // 0.37 s: 0.31 s of silence
  EXPECT_EQ(drive_.state(), Cia402State::kQuickStopActive);
  EXPECT_EQ(drive_.counters().master_heartbeat_timeouts, 1u);
  ASSERT_EQ(Count(frames, 0x081), 1);
  for (const CanFrame& f : frames) {
    if (f.id == 0x081) {
      EXPECT_EQ(f, CanFrame::Standard(0x081, {0x30, 0x81, 0x11, 0, 0, 0, 0, 0}));
    }
  }
  for (int i = 0; i < 20; ++i) Step();
  EXPECT_EQ(drive_.state(), Cia402State::kSwitchOnDisabled);
  EXPECT_EQ(drive_.counters().master_heartbeat_timeouts, 1u) << "once per loss";
}

SimDriveOptions WithAbortOption(AbortConnectionOption option) {
  SimDriveOptions o = Options(0.3);
  o.abort_connection_option = option;
  return o;
}

// Abort connection option 1: losing the master faults the drive.
class SimDriveFaultOnLossTest : public SimDriveTest {
 protected:
  SimDriveFaultOnLossTest() : SimDriveTest(WithAbortOption(AbortConnectionOption::kFault)) {}
};

TEST_F(SimDriveFaultOnLossTest, MasterHeartbeatTimeoutFaultsAndResetWaitsForTheHeartbeat) {
  Enable();
  Rpdo(0x0F, 20000);
  std::vector<CanFrame> frames;
  for (int i = 0; i < 31 && drive_.counters().master_heartbeat_timeouts == 0; ++i) frames = Step();
  ASSERT_EQ(drive_.counters().master_heartbeat_timeouts, 1u);
  EXPECT_EQ(drive_.state(), Cia402State::kFaultReactionActive) << "ramps down first";
  EXPECT_EQ(Count(frames, 0x081), 1) << "EMCY 0x8130";
  for (int i = 0; i < 20; ++i) Step();
  EXPECT_EQ(drive_.state(), Cia402State::kFault);
  EXPECT_EQ(drive_.motor_velocity_cps(), 0);
  // Still no master heartbeat: the cause is present, a reset edge does nothing.
  Rpdo(0x00);
  Rpdo(0x80);
  EXPECT_EQ(drive_.state(), Cia402State::kFault) << "reset refused while the master is unheard";
  // The master's heartbeat is back: the next rising edge resets (transition 15).
  MasterHeartbeat();
  Rpdo(0x80);
  EXPECT_EQ(drive_.state(), Cia402State::kFault) << "bit 7 held high is not an edge";
  Rpdo(0x00);
  Rpdo(0x80);
  EXPECT_EQ(drive_.state(), Cia402State::kSwitchOnDisabled);
  frames = Step();
  bool error_reset = false;
  for (const CanFrame& f : frames) error_reset |= f == CanFrame::Standard(0x081, {0, 0, 0, 0, 0, 0, 0, 0});
  EXPECT_TRUE(error_reset) << "EMCY 0x0000 after the reset";
  // And the normal state machine enables it again.
  Rpdo(0x06);
  Rpdo(0x07);
  Rpdo(0x0F, 20000);
  EXPECT_EQ(drive_.state(), Cia402State::kOperationEnabled);
  MasterHeartbeat();
  for (int i = 0; i < 10; ++i) Step();
  EXPECT_GT(drive_.motor_velocity_cps(), 0);
}

TEST(SimDriveAbortOptionTest, DisableVoltageAndNoAction) {
  for (AbortConnectionOption option : {AbortConnectionOption::kDisableVoltage, AbortConnectionOption::kNoAction}) {
    SimCia402Drive drive(WithAbortOption(option));
    nanoseconds now{0};
    CanFrameBuffer tx(32);
    auto step = [&] {
      tx.Clear();
      now += milliseconds(10);
      drive.Step(now, milliseconds(10), &tx);
    };
    while (!drive.booted()) step();
    drive.OnFrame(canopen::MakeNmtCommand(NmtCommand::kStart, 1), now);
    drive.OnFrame(canopen::MakeHeartbeat(127, NmtState::kOperational), now);
    for (uint16_t cw : {0x06, 0x07, 0x0F}) {
      drive.OnFrame(canopen::PackRpdo(drive.options().pdo.rpdos[0], {cw, 0}), now);
    }
    ASSERT_EQ(drive.state(), Cia402State::kOperationEnabled);
    for (int i = 0; i < 40; ++i) step();
    EXPECT_EQ(drive.counters().master_heartbeat_timeouts, 1u);
    EXPECT_EQ(drive.state(), option == AbortConnectionOption::kNoAction ? Cia402State::kOperationEnabled
                                                                        : Cia402State::kSwitchOnDisabled);
  }
}

TEST_F(SimDriveConsumerTest, ConsumerIsArmedByTheFirstMasterHeartbeat) {
  while (!drive_.booted()) Step();
  Nmt(NmtCommand::kStart);
  for (int i = 0; i < 100; ++i) Step();
  EXPECT_EQ(drive_.counters().master_heartbeat_timeouts, 0u);
}

TEST_F(SimDriveTest, FaultReactionFaultAndResetOnRisingEdge) {
  Enable();
  Rpdo(0x0F, 20000);
  for (int i = 0; i < 30; ++i) {
    MasterHeartbeat();
    Step();
  }
  drive_.InjectFault(canopen::kEmcyOverCurrent);
  EXPECT_EQ(drive_.state(), Cia402State::kFaultReactionActive);
  auto frames = Step();
  ASSERT_EQ(Count(frames, 0x081), 1);
  for (int i = 0; i < 20; ++i) Step();
  EXPECT_EQ(drive_.state(), Cia402State::kFault);
  EXPECT_EQ(drive_.motor_velocity_cps(), 0);
  EXPECT_NE(drive_.statusword() & canopen::kSwFault, 0);
  Rpdo(0x0F);
  EXPECT_EQ(drive_.state(), Cia402State::kFault) << "only fault reset leaves Fault";
  Rpdo(0x80);
  EXPECT_EQ(drive_.state(), Cia402State::kSwitchOnDisabled);
  frames = Step();
  for (const CanFrame& f : frames) {
    if (f.id == 0x081) {
      EXPECT_EQ(f.data[0] | f.data[1], 0) << "EMCY error reset";
    }
  }
}

TEST_F(SimDriveTest, FaultResetNeedsARisingEdgeAndAClearedCause) {
  Enable();
  drive_.InjectFault(canopen::kEmcyOverTemperature, /*persistent=*/true);
  Step();
  EXPECT_EQ(drive_.state(), Cia402State::kFault);
  Rpdo(0x80);
  EXPECT_EQ(drive_.state(), Cia402State::kFault) << "cause still present";
  drive_.ClearFault();
  Rpdo(0x80);
  EXPECT_EQ(drive_.state(), Cia402State::kFault) << "bit 7 held high is not an edge";
  Rpdo(0x00);
  Rpdo(0x80);
  EXPECT_EQ(drive_.state(), Cia402State::kSwitchOnDisabled);
}

TEST_F(SimDriveTest, ResetNodeRebootsAndLeavingOperationalQuickStops) {
  Enable();
  Nmt(NmtCommand::kStop);
  EXPECT_EQ(drive_.state(), Cia402State::kQuickStopActive) << "communication lost while enabled";
  EXPECT_EQ(drive_.nmt_state(), NmtState::kStopped);
  Nmt(NmtCommand::kResetNode);
  EXPECT_FALSE(drive_.booted());
  std::vector<CanFrame> frames;
  for (int i = 0; i < 5 && frames.empty(); ++i) frames = Step();
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames[0], CanFrame::Standard(0x701, {0x00}));
  EXPECT_EQ(drive_.counters().boots, 2u);
}

TEST_F(SimDriveTest, PowerLossIsSilence) {
  Enable();
  drive_.SetPowered(false);
  for (int i = 0; i < 50; ++i) EXPECT_TRUE(Step().empty());
  drive_.SetPowered(true);
  std::vector<CanFrame> frames;
  for (int i = 0; i < 10 && frames.empty(); ++i) frames = Step();
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames[0], CanFrame::Standard(0x701, {0x00}));
}

TEST(SimDriveOptionsTest, FromTheRobotConfig) {
  canopen::DrivesConfig c;
  c.drive_heartbeat_period_s = 0.05;
  c.drive_heartbeat_timeout_s = 0.2;
  c.master_node_id = 100;
  c.axes.push_back({"left", 3, 4096, 24.0, true, 10.0, canopen::DefaultPdoLayout(3)});
  SimDriveDynamics d;
  d.max_acceleration_radps2 = 2 * std::numbers::pi;  // one wheel revolution per s^2
  const SimDriveOptions o = MakeSimDriveOptions(c, 0, d);
  EXPECT_EQ(o.node_id, 3);
  EXPECT_EQ(o.master_node_id, 100);
  EXPECT_TRUE(o.invert);
  EXPECT_DOUBLE_EQ(o.heartbeat_period_s, 0.05);
  EXPECT_DOUBLE_EQ(o.master_heartbeat_timeout_s, 0.2);
  EXPECT_NEAR(o.profile_acceleration_cps2, 4096 * 24.0, 1e-6);
  EXPECT_EQ(o.pdo, c.axes[0].pdo);
}

TEST(SimDriveOptionsTest, ParsesDynamics) {
  auto doc = common::ParseConfigString("sim_drives: {max_acceleration_radps2: 5, tpdo_period_s: 0.02}\n", "sim.yaml");
  ASSERT_TRUE(doc.ok());
  common::ConfigReader root(*doc);
  SimDriveDynamics d;
  absl::Status s;
  root.Section("sim_drives", true, [&](common::ConfigReader& r) { s = ParseSimDriveDynamics(r, &d); });
  ASSERT_TRUE(root.Finish().ok());
  ASSERT_TRUE(s.ok()) << s;
  EXPECT_DOUBLE_EQ(d.max_acceleration_radps2, 5);
  EXPECT_DOUBLE_EQ(d.tpdo_period_s, 0.02);
  EXPECT_DOUBLE_EQ(d.boot_delay_s, 0.05);
  EXPECT_EQ(d.abort_connection_option, AbortConnectionOption::kQuickStop) << "default";
}

TEST(SimDriveOptionsTest, ParsesTheAbortConnectionOption) {
  for (const auto& [yaml, ok] :
       std::vector<std::pair<std::string, bool>>{{"sim_drives: {abort_connection_option: 1}\n", true},
                                                 {"sim_drives: {abort_connection_option: 4}\n", false}}) {
    auto doc = common::ParseConfigString(yaml, "sim.yaml");
    ASSERT_TRUE(doc.ok());
    common::ConfigReader root(*doc);
    SimDriveDynamics d;
    absl::Status s;
    root.Section("sim_drives", true, [&](common::ConfigReader& r) { s = ParseSimDriveDynamics(r, &d); });
    absl::Status all = root.Finish();
    if (all.ok()) all = s;
    if (ok) {
      ASSERT_TRUE(all.ok()) << all;
      EXPECT_EQ(d.abort_connection_option, AbortConnectionOption::kFault);
      canopen::DrivesConfig c;
      c.axes.push_back({"left", 1, 4096, 24.0, false, 10.0, canopen::DefaultPdoLayout(1)});
      EXPECT_EQ(MakeSimDriveOptions(c, 0, d).abort_connection_option, AbortConnectionOption::kFault);
    } else {
      EXPECT_THAT(std::string(all.message()), ::testing::HasSubstr("sim.yaml:1:"));
      EXPECT_THAT(std::string(all.message()), ::testing::HasSubstr("sim_drives.abort_connection_option"));
    }
  }
}

}  // namespace
}  // namespace avs::sim
