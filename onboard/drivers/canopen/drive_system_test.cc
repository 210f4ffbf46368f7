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
