// The onboard drive master (onboard/drivers/canopen) against the simulated
// drives over the in-process bus, on simulated time: every cycle is
// master.Read -> master.Write -> drives.Step, 10 ms apart.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>
#include <vector>

#include "onboard/drivers/canopen/drive_system.h"
#include "onboard/hal/can/in_process_bus.h"
#include "tools/sim/drives/sim_drive_group.h"

namespace avs::sim {
namespace {

using canopen::AxisState;
using canopen::Cia402State;
using canopen::DriveSystem;
using std::chrono::milliseconds;
using std::chrono::nanoseconds;

constexpr milliseconds kCycle(10);

canopen::DrivesConfig TwoWheels() {
  canopen::DrivesConfig c;
  c.heartbeat_period_s = 0.1;
  c.heartbeat_timeout_s = 0.3;
  c.drive_heartbeat_period_s = 0.1;
  c.drive_heartbeat_timeout_s = 0.25;
  c.axes.push_back({"left", 1, 4096, 24.0, false, 12.0, canopen::DefaultPdoLayout(1)});
  c.axes.push_back({"right", 2, 4096, 24.0, true, 12.0, canopen::DefaultPdoLayout(2)});
  return c;
}

struct SpyFrame {
  nanoseconds t;
  CanFrame frame;
};

class DrivesIntegrationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    master_bus_ = bus_.CreateEndpoint({.name = "master", .rx_capacity = 1024});
    sim_bus_ = bus_.CreateEndpoint({.name = "sim", .rx_capacity = 1024});
    spy_bus_ = bus_.CreateEndpoint({.name = "spy", .rx_capacity = 1 << 16});
    for (auto* b : {master_bus_.get(), sim_bus_.get(), spy_bus_.get()}) {
      ASSERT_TRUE(b->Configure().ok());
      ASSERT_TRUE(b->Activate().ok());
    }
    master_ = std::make_unique<DriveSystem>(config_, master_bus_.get());
    ASSERT_TRUE(master_->Configure().ok());
    ASSERT_TRUE(master_->Activate(now_).ok());
    auto group = SimDriveGroup::Create(config_, dynamics_, sim_bus_.get());
    ASSERT_TRUE(group.ok()) << group.status();
    sims_ = std::move(*group);
  }

  void Cycle(bool master_runs = true) {
    now_ += kCycle;
    if (master_runs) {
      master_->Read(now_);
      master_->Write(now_, kCycle);
      for (const canopen::RecoveryEvent& e : master_->recovery_events()) events_.push_back(e);
    }
    sims_->Step(now_, kCycle);
    CanFrame f;
    while (spy_bus_->Receive(&f) == onboard::hal::CanReceiveResult::kFrame) spy_.push_back({now_, f});
  }
  // Runs until `done` or `max_cycles`; returns the cycles it took.
  template <typename Done>
  int RunUntil(Done done, int max_cycles) {
    for (int i = 1; i <= max_cycles; ++i) {
      Cycle();
      if (done()) return i;
    }
    return -1;
  }
  void BringUp() {
    ASSERT_TRUE(master_->Enable());
    ASSERT_GT(RunUntil([&] { return master_->status().all_enabled; }, 100), 0);
  }

  // The master process stops for `cycles` control cycles; the drives run on.
  void PauseMaster(int cycles) {
    for (int i = 0; i < cycles; ++i) Cycle(/*master_runs=*/false);
  }
  std::vector<canopen::RecoveryEvent> Events(canopen::RecoveryEventKind kind) const {
    std::vector<canopen::RecoveryEvent> out;
    for (const auto& e : events_) {
      if (e.kind == kind) out.push_back(e);
    }
    return out;
  }
  // RPDOs to `node` on the wire carrying a fault reset (controlword bit 7).
  int FaultResetRpdos(uint8_t node) const {
    int n = 0;
    for (const SpyFrame& s : spy_) {
      canopen::RxPdoValues v;
      uint8_t present = 0;
      if (canopen::UnpackRpdo(config_.axes[node - 1].pdo.rpdos[0], s.frame, &v, &present) &&
          (v.controlword & canopen::kCwFaultReset) != 0) {
        ++n;
      }
    }
    return n;
  }

  canopen::DrivesConfig config_ = TwoWheels();
  SimDriveDynamics dynamics_;  // 20 rad/s^2, quick stop 40 rad/s^2
  onboard::hal::InProcessBus bus_;
  std::unique_ptr<onboard::hal::CanBusInterface> master_bus_, sim_bus_, spy_bus_;
  std::unique_ptr<DriveSystem> master_;
  std::unique_ptr<SimDriveGroup> sims_;
  nanoseconds now_{0};
  std::vector<SpyFrame> spy_;
  std::vector<canopen::RecoveryEvent> events_;
};

TEST_F(DrivesIntegrationTest, BringUpReachesOperationEnabledWritingTargetZeroFirst) {
  const double w[] = {2.0, 2.0};
  master_->SetWheelVelocities(w);  // commanded before enabling: must not leak through
  BringUp();
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(sims_->drive(i).state(), Cia402State::kOperationEnabled);
    EXPECT_EQ(sims_->drive(i).nmt_state(), canopen::NmtState::kOperational);
  }
  // On the wire, per node: boot-up, NMT start, then shutdown, switch on,
  // enable operation, every RPDO up to and including the enable carrying target 0.
  for (uint8_t node : {1, 2}) {
    std::vector<uint16_t> controlwords;
    bool saw_boot = false, saw_start = false, saw_enable = false;
    for (const SpyFrame& s : spy_) {
      const CanFrame& f = s.frame;
      if (f == canopen::MakeHeartbeat(node, canopen::NmtState::kBootUp)) saw_boot = true;
      if (f == canopen::MakeNmtCommand(canopen::NmtCommand::kStart, node)) {
        EXPECT_TRUE(saw_boot) << "start after boot-up";
        saw_start = true;
      }
      canopen::RxPdoValues v;
      uint8_t present = 0;
      if (!canopen::UnpackRpdo(config_.axes[node - 1].pdo.rpdos[0], f, &v, &present)) continue;
      EXPECT_TRUE(saw_start) << "no RPDO before NMT start";
      if (!saw_enable) {
        EXPECT_EQ(v.target_velocity, 0) << "cw 0x" << std::hex << v.controlword;
      }
      if (v.controlword == 0x000F) saw_enable = true;
      if (controlwords.empty() || controlwords.back() != v.controlword) controlwords.push_back(v.controlword);
    }
    EXPECT_THAT(controlwords, ::testing::ElementsAre(0x0006, 0x0007, 0x000F)) << "node " << int{node};
  }
  EXPECT_EQ(sims_->drive(0).counters().rpdos_ignored, 0u);
}

TEST_F(DrivesIntegrationTest, VelocityCommandRoundTripsWithUnitConversion) {
  BringUp();
  const double w[] = {1.5, 1.5};
  ASSERT_TRUE(master_->SetWheelVelocities(w));
  for (int i = 0; i < 50; ++i) Cycle();  // 1.5 rad/s at 20 rad/s^2 takes 75 ms
  const double counts_per_rad = 4096 * 24.0 / (2 * std::numbers::pi);
  EXPECT_NEAR(sims_->drive(0).motor_velocity_cps(), std::round(1.5 * counts_per_rad), 1e-9);
  EXPECT_NEAR(sims_->drive(1).motor_velocity_cps(), -std::round(1.5 * counts_per_rad), 1e-9) << "inverted mount";
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(sims_->drive(i).wheel_velocity_radps(), 1.5, 1.0 / counts_per_rad) << "physics sees wheel rad/s";
    EXPECT_NEAR(master_->axis_status(i).velocity_radps, 1.5, 1.0 / counts_per_rad) << "odometry sees wheel rad/s";
  }
  // Stop and compare odometry with the simulated wheel angle.
  const double zero[] = {0.0, 0.0};
  master_->SetWheelVelocities(zero);
  for (int i = 0; i < 30; ++i) Cycle();
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(sims_->drive(i).motor_velocity_cps(), 0.0);
    EXPECT_GT(master_->axis_status(i).position_rad, 0.5) << "both wheels rolled forward";
    EXPECT_NEAR(master_->axis_status(i).position_rad, sims_->drive(i).wheel_angle_rad(), 1.0 / counts_per_rad);
  }
}

TEST_F(DrivesIntegrationTest, FaultStopsEveryAxisAndStaysUntilResetRequested) {
  BringUp();
  const double w[] = {3.0, 3.0};
  master_->SetWheelVelocities(w);
  for (int i = 0; i < 30; ++i) Cycle();
  sims_->drive(1).InjectFault(canopen::kEmcyOverCurrent);
  ASSERT_GT(RunUntil([&] { return master_->status().stop_latched; }, 5), 0);
  EXPECT_NE(master_->axis_status(1).faults & canopen::kAxisFaultEmcy, 0u);
  EXPECT_EQ(master_->axis_status(1).last_emcy.error_code, canopen::kEmcyOverCurrent);
  // 3 rad/s at 40 rad/s^2 stops in 75 ms.
  for (int i = 0; i < 20; ++i) Cycle();
  for (size_t i = 0; i < 2; ++i) EXPECT_EQ(sims_->drive(i).motor_velocity_cps(), 0.0) << "axis " << i;
  EXPECT_EQ(sims_->drive(0).state(), Cia402State::kSwitchOnDisabled) << "healthy axis quick-stopped";
  EXPECT_EQ(sims_->drive(1).state(), Cia402State::kFault);
  EXPECT_FALSE(master_->Enable());
  for (int i = 0; i < 300; ++i) {  // 3 s: an over-current is not reset by itself
    Cycle();
    EXPECT_FALSE(master_->status().recovering);
  }
  EXPECT_EQ(master_->axis_status(1).state, AxisState::kFault);
  EXPECT_EQ(sims_->drive(1).state(), Cia402State::kFault);
  EXPECT_TRUE(master_->status().stop_latched);
  EXPECT_EQ(FaultResetRpdos(2), 0) << "no fault reset on the wire";
  EXPECT_EQ(master_->status().auto_fault_resets, 0u);
  const auto left = Events(canopen::RecoveryEventKind::kNeedsOperator);
  ASSERT_EQ(left.size(), 1u) << "said once";
  EXPECT_EQ(left[0].axis, 1);
  EXPECT_EQ(canopen::DescribeRecoveryEvent(left[0], "right"),
            "drives: axis right: EMCY 0x2310 (current) is not a communication fault: latched, a person must check "
            "the drive and reset it");

  master_->RequestFaultReset();
  ASSERT_GT(RunUntil([&] { return !master_->status().stop_latched; }, 20), 0);
  EXPECT_EQ(sims_->drive(1).state(), Cia402State::kReadyToSwitchOn) << "reset, then disabled";
  EXPECT_EQ(master_->axis_status(1).state, AxisState::kDisabled);
  BringUp();
}

TEST_F(DrivesIntegrationTest, MasterSilenceMakesTheDrivesQuickStopWithinTheirTimeout) {
  BringUp();
  const double w[] = {2.0, 2.0};
  master_->SetWheelVelocities(w);
  for (int i = 0; i < 30; ++i) Cycle();
  // The master dies right after a heartbeat.
  RunUntil([&] { return master_->status().last_heartbeat_sent == now_; }, 20);
  const nanoseconds last_heartbeat = master_->status().last_heartbeat_sent;
  nanoseconds quick_stop_at{-1};
  for (int i = 0; i < 100 && quick_stop_at.count() < 0; ++i) {
    Cycle(/*master_runs=*/false);
    if (sims_->drive(0).state() == Cia402State::kQuickStopActive) quick_stop_at = now_;
  }
  ASSERT_GE(quick_stop_at.count(), 0) << "drives never quick-stopped";
  const nanoseconds timeout = canopen::SecondsToDuration(config_.drive_heartbeat_timeout_s);
  EXPECT_GT(quick_stop_at - last_heartbeat, timeout);
  EXPECT_LE(quick_stop_at - last_heartbeat, timeout + kCycle) << "within one step of the consumer timeout";
  EXPECT_EQ(sims_->drive(1).state(), Cia402State::kQuickStopActive);
  // 2 rad/s at 40 rad/s^2: at rest within 50 ms, then Switch On Disabled.
  for (int i = 0; i < 6; ++i) Cycle(false);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(sims_->drive(i).motor_velocity_cps(), 0.0);
    EXPECT_EQ(sims_->drive(i).state(), Cia402State::kSwitchOnDisabled);
    EXPECT_EQ(sims_->drive(i).counters().master_heartbeat_timeouts, 1u);
  }
  // When the master comes back it sees why: EMCY 0x8130 and the lost enable.
  Cycle();
  Cycle();
  EXPECT_TRUE(master_->status().stop_latched);
  EXPECT_EQ(master_->axis_status(0).last_emcy.error_code, canopen::kEmcyHeartbeat);
}

// A paused master (a CPU hiccup longer than the drives' 0x1016 consumer
// time): both drives report EMCY 0x8130 and quick-stop (0x6007 = 3); once our
// heartbeat has been back for the hold time the master resets them itself,
// the axes walk back to Operation Enabled at target 0, and the next command
// drives.
TEST_F(DrivesIntegrationTest, PausedMasterResetsTheHeartbeatFaultItselfAndDrivesAgain) {
  BringUp();
  const double w[] = {2.0, 2.0};
  master_->SetWheelVelocities(w);
  for (int i = 0; i < 30; ++i) Cycle();
  PauseMaster(40);
  for (size_t i = 0; i < 2; ++i) ASSERT_EQ(sims_->drive(i).counters().master_heartbeat_timeouts, 1u);
  const nanoseconds resumed_at = now_ + kCycle;
  Cycle();
  Cycle();
  EXPECT_TRUE(master_->status().stop_latched);
  EXPECT_TRUE(master_->status().recovering);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_TRUE(master_->axis(i).faulted()) << i;
    EXPECT_EQ(master_->axis_status(i).last_emcy.error_code, canopen::kEmcyHeartbeat) << i;
  }
  ASSERT_GT(RunUntil([&] { return master_->status().all_enabled; }, 200), 0) << "never came back";
  const auto issued = Events(canopen::RecoveryEventKind::kResetIssued);
  ASSERT_EQ(issued.size(), 2u);
  EXPECT_GE(issued[0].at - resumed_at, master_->recovery_hold()) << "our heartbeat back for the hold first";
  EXPECT_EQ(canopen::DescribeRecoveryEvent(issued[0], "left"),
            "drives: fault reset after EMCY 0x8130 on axis left (1 of 3 this minute)");
  EXPECT_EQ(canopen::DescribeRecoveryEvent(issued[1], "right"),
            "drives: fault reset after EMCY 0x8130 on axis right (1 of 3 this minute)");
  EXPECT_EQ(Events(canopen::RecoveryEventKind::kResetDone).size(), 2u);
  EXPECT_EQ(master_->status().auto_fault_resets, 2u);
  EXPECT_EQ(master_->status().stop_events, 1u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(sims_->drive(i).state(), Cia402State::kOperationEnabled) << i;
    EXPECT_EQ(sims_->drive(i).target_velocity_cps(), 0) << "the old command does not come back";
    EXPECT_EQ(sims_->drive(i).motor_velocity_cps(), 0.0);
  }
  const double again[] = {1.5, 1.5};
  ASSERT_TRUE(master_->SetWheelVelocities(again));
  for (int i = 0; i < 50; ++i) Cycle();
  for (size_t i = 0; i < 2; ++i) EXPECT_NEAR(sims_->drive(i).wheel_velocity_radps(), 1.5, 1e-3) << i;
  EXPECT_FALSE(master_->status().stop_latched);
}

// Drives that fault on a lost master (0x6007 = 1) sit in Fault with 0x8130:
// the master sends the fault-reset edge and the drives answer as CiA 402 says.
class DrivesFaultOnLossTest : public DrivesIntegrationTest {
 protected:
  DrivesFaultOnLossTest() { dynamics_.abort_connection_option = AbortConnectionOption::kFault; }
};

TEST_F(DrivesFaultOnLossTest, DrivesInFaultAreResetWithTheRisingEdgeAndEnabledAgain) {
  BringUp();
  const double w[] = {2.0, 2.0};
  master_->SetWheelVelocities(w);
  for (int i = 0; i < 30; ++i) Cycle();
  PauseMaster(40);
  for (size_t i = 0; i < 2; ++i) ASSERT_EQ(sims_->drive(i).state(), Cia402State::kFault) << i;
  EXPECT_EQ(FaultResetRpdos(1), 0);
  ASSERT_GT(RunUntil([&] { return master_->status().all_enabled; }, 200), 0) << "never came back";
  EXPECT_GT(FaultResetRpdos(1), 0);
  EXPECT_GT(FaultResetRpdos(2), 0);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(sims_->drive(i).state(), Cia402State::kOperationEnabled);
    EXPECT_EQ(master_->axis_status(i).last_emcy.error_code, canopen::kEmcyNoError) << "the drive's error reset";
  }
  EXPECT_EQ(master_->status().auto_fault_resets, 2u);
  EXPECT_EQ(master_->status().auto_fault_reset_failures, 0u);
  const double again[] = {1.0, 1.0};
  master_->SetWheelVelocities(again);
  for (int i = 0; i < 50; ++i) Cycle();
  EXPECT_NEAR(sims_->drive(0).wheel_velocity_radps(), 1.0, 1e-3);
}

TEST_F(DrivesIntegrationTest, AtMostThreeAutomaticResetsPerAxisInAnyMinute) {
  BringUp();
  std::vector<nanoseconds> reset_times;
  for (int pause = 0; pause < 4; ++pause) {
    PauseMaster(40);
    const size_t before = Events(canopen::RecoveryEventKind::kResetIssued).size();
    if (pause < 3) {
      ASSERT_GT(RunUntil([&] { return master_->status().all_enabled; }, 200), 0) << "pause " << pause;
      const auto issued = Events(canopen::RecoveryEventKind::kResetIssued);
      ASSERT_EQ(issued.size(), before + 2);
      EXPECT_EQ(issued.back().resets_this_minute, static_cast<uint32_t>(pause + 1));
      reset_times.push_back(issued.back().at);
      for (int i = 0; i < 100; ++i) Cycle();  // a second of work between hiccups
    }
  }
  // The fourth within the minute stays latched, said once per axis.
  for (int i = 0; i < 300; ++i) Cycle();
  EXPECT_TRUE(master_->status().stop_latched);
  EXPECT_FALSE(master_->status().recovering) << "no reset coming soon: commands must not wait";
  const auto limited = Events(canopen::RecoveryEventKind::kRateLimited);
  ASSERT_EQ(limited.size(), 2u);
  EXPECT_EQ(canopen::DescribeRecoveryEvent(limited[0], "left"),
            "drives: axis left: EMCY 0x8130 not reset: 3 automatic resets in the last minute already "
            "(drives.max_fault_resets_per_min: 3); latched until the minute has passed or an explicit reset");
  EXPECT_EQ(master_->status().auto_fault_resets, 6u);
  // Once the first reset is a minute old, the budget allows one more.
  ASSERT_GT(RunUntil([&] { return master_->status().all_enabled; }, 7000), 0);
  const auto issued = Events(canopen::RecoveryEventKind::kResetIssued);
  ASSERT_EQ(issued.size(), 8u);
  EXPECT_GE(issued.back().at - reset_times.front(), std::chrono::seconds(60));
  EXPECT_LE(issued.back().at - reset_times.front(), std::chrono::seconds(60) + kCycle);
  EXPECT_EQ(issued.back().resets_this_minute, 3u) << "the other two are still within the minute";
}

class DrivesNoAutoResetTest : public DrivesIntegrationTest {
 protected:
  DrivesNoAutoResetTest() { config_.auto_reset_comm_faults = false; }
};

TEST_F(DrivesNoAutoResetTest, TurnedOffTheHeartbeatFaultWaitsForAnExplicitReset) {
  BringUp();
  PauseMaster(40);
  for (int i = 0; i < 300; ++i) Cycle();
  EXPECT_TRUE(master_->status().stop_latched);
  EXPECT_FALSE(master_->status().recovering);
  EXPECT_EQ(master_->status().auto_fault_resets, 0u);
  const auto off = Events(canopen::RecoveryEventKind::kAutoResetOff);
  ASSERT_EQ(off.size(), 2u);
  EXPECT_EQ(canopen::DescribeRecoveryEvent(off[1], "right"),
            "drives: axis right: EMCY 0x8130 not reset (drives.auto_reset_comm_faults: false); latched until an "
            "explicit reset");
  master_->RequestFaultReset();
  ASSERT_GT(RunUntil([&] { return !master_->status().stop_latched; }, 50), 0);
  BringUp();
}

TEST_F(DrivesIntegrationTest, AHeartbeatFaultBesideAnOverCurrentIsNotResetEither) {
  BringUp();
  const double w[] = {2.0, 2.0};
  master_->SetWheelVelocities(w);
  for (int i = 0; i < 30; ++i) Cycle();
  PauseMaster(35);
  sims_->drive(1).InjectFault(canopen::kEmcyOverCurrent);  // while the master is away
  PauseMaster(5);
  for (int i = 0; i < 300; ++i) Cycle();
  EXPECT_TRUE(master_->status().stop_latched);
  EXPECT_EQ(master_->status().auto_fault_resets, 0u) << "the left axis waits for the person too";
  EXPECT_EQ(FaultResetRpdos(1), 0);
  EXPECT_EQ(FaultResetRpdos(2), 0);
  const auto left = Events(canopen::RecoveryEventKind::kNeedsOperator);
  ASSERT_EQ(left.size(), 1u);
  EXPECT_EQ(left[0].axis, 1);
  EXPECT_EQ(left[0].diagnosis.emcy_code, canopen::kEmcyOverCurrent);
}

TEST_F(DrivesIntegrationTest, LostDriveHeartbeatIsReportedAndStopsTheOtherAxis) {
  BringUp();
  const double w[] = {2.0, 2.0};
  master_->SetWheelVelocities(w);
  for (int i = 0; i < 30; ++i) Cycle();
  sims_->drive(0).SetPowered(false);
  const nanoseconds lost_at = now_;
  ASSERT_GT(RunUntil([&] { return (master_->axis_status(0).faults & canopen::kAxisFaultHeartbeatLost) != 0; }, 100), 0);
  // The drive's last heartbeat was at most one heartbeat period before power loss.
  EXPECT_LE(now_ - lost_at, canopen::SecondsToDuration(config_.heartbeat_timeout_s) + kCycle);
  EXPECT_EQ(master_->axis_status(0).state, AxisState::kFault);
  EXPECT_TRUE(master_->status().stop_latched);
  for (int i = 0; i < 10; ++i) Cycle();
  EXPECT_EQ(sims_->drive(1).motor_velocity_cps(), 0.0);
  EXPECT_EQ(sims_->drive(1).state(), Cia402State::kSwitchOnDisabled);
  // Power back: the drive boots again, but the axis stays faulted until reset.
  sims_->drive(0).SetPowered(true);
  for (int i = 0; i < 50; ++i) Cycle();
  EXPECT_EQ(sims_->drive(0).nmt_state(), canopen::NmtState::kOperational) << "master restarted the node";
  EXPECT_EQ(master_->axis_status(0).state, AxisState::kFault);
  master_->RequestFaultReset();
  ASSERT_GT(RunUntil([&] { return !master_->status().stop_latched; }, 50), 0);
  BringUp();
}

TEST_F(DrivesIntegrationTest, NoDriveOnTheBusIsABootTimeout) {
  sims_->drive(0).SetPowered(false);
  sims_->drive(1).SetPowered(false);
  master_->Enable();
  const int cycles = RunUntil([&] { return master_->status().stop_latched; }, 1000);
  EXPECT_EQ(cycles, 501) << "boot_timeout_s = 5";
  EXPECT_EQ(master_->axis_status(0).first_fault, static_cast<uint32_t>(canopen::kAxisFaultBootTimeout));
}

}  // namespace
}  // namespace avs::sim
