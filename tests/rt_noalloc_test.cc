// The control cycle never touches the heap (DESIGN.md §5, issue: "a test with a
// malloc interposer fails if one happens"). This binary interposes malloc and
// friends (forwarding to glibc's __libc_* entry points) and counts calls made
// on the test thread while a guard is armed, then runs full control cycles:
// ControlLoop::Step with a path to follow, laser scans and obstacle clamping,
// over DriveBase → CiA 402 master → in-process CAN bus, with the simulated
// drives answering. operator new goes through malloc, so it is counted too.
#include <gtest/gtest.h>

#include <malloc.h>

#include <cstdlib>

#include "onboard/app/drive_base.h"
#include "onboard/app/robot_config.h"
#include "onboard/common/allocation_counter.h"
#include "onboard/common/spsc_queue.h"
#include "onboard/control/control_loop.h"
#include "onboard/control/fake_hardware.h"
#include "onboard/hal/can/in_process_bus.h"
#include "tools/sim/drives/sim_drive_group.h"

namespace avs::testing {
namespace {

namespace canopen = onboard::drivers::canopen;
using onboard::control::CommandKind;
using onboard::control::ControlCommand;

using common::AllocationGuard;

TEST(RtNoAllocTest, InterposerCountsAllocations) {
  // The counter itself works: a deliberate allocation is seen.
  long seen = 0;
  {
    AllocationGuard guard;
    void* volatile p = std::malloc(64);
    seen = guard.count();
    std::free(p);
  }
  EXPECT_EQ(seen, 1);
  {
    AllocationGuard guard;
    auto* volatile q = new int[16];
    seen = guard.count();
    delete[] q;
  }
  EXPECT_GE(seen, 1);
}

TEST(RtNoAllocTest, ControlCyclesOverTheCanDrivesAllocateNothing) {
  auto robot = onboard::app::LoadRobotConfig("firmware_config/robot.yaml");
  ASSERT_TRUE(robot.ok()) << robot.status();
  const canopen::DrivesConfig& drives = robot->drives;
  onboard::hal::InProcessBus bus;
  auto sim_side = bus.CreateEndpoint({.name = "drives"});
  auto master = bus.CreateEndpoint({.name = "master"});
  ASSERT_TRUE(sim_side->Configure().ok());
  ASSERT_TRUE(sim_side->Activate().ok());
  auto group = sim::SimDriveGroup::Create(drives, {}, sim_side.get());
  ASSERT_TRUE(group.ok());
  onboard::app::DriveBase base(drives, master.get());
  ASSERT_TRUE(base.Configure().ok());
  ASSERT_TRUE(base.Activate().ok());
  onboard::control::FakeLaser laser;
  laser.SetWallAhead(3.0);  // the obstacle clamp has work to do
  onboard::control::LinkHealth health;
  common::SpscQueue<ControlCommand> commands(8);
  common::SpscQueue<onboard::control::CommandDone> done(64);
  common::SpscQueue<onboard::control::StatusSample> status(4096);
  onboard::control::ControlConfig config;
  onboard::control::ControlLoop loop(config, &base, &laser, &health, &commands, &done, &status);

  double t = onboard::control::ControlLoop::Now();
  long allocations = 0;
  auto cycle = [&](bool count) {
    t += 0.01;
    health.last_server_message_s.store(t);
    (*group)->Step(std::chrono::nanoseconds(static_cast<int64_t>(t * 1e9)), std::chrono::milliseconds(10));
    if (count) {
      AllocationGuard guard;
      loop.Step(t);
      allocations += guard.count();
    } else {
      loop.Step(t);
    }
  };
  for (int i = 0; i < 50; ++i) cycle(false);  // bring-up (Configure/Activate may allocate; cycles may not)
  ASSERT_TRUE(base.drives().status().all_enabled);
  ControlCommand c{};
  c.id = 1;
  c.kind = CommandKind::kFollowPath;
  c.waypoint_count = 2;
  c.waypoints_odom[0] = {1.0, 0.5, 0.0};
  c.waypoints_odom[1] = {5.0, 0.5, 0.0};
  c.max_speed_mps = 0.5;
  ASSERT_TRUE(commands.TryPush(c));
  for (int i = 0; i < 1000; ++i) {
    if (i == 500) {  // a preempting command mid-path
      c.id = 2;
      ASSERT_TRUE(commands.TryPush(c));
    }
    cycle(true);
  }
  EXPECT_EQ(allocations, 0) << "heap allocations inside 1000 control cycles";
  EXPECT_GT(base.drives().status().frames_received, 100u) << "the cycles did real CAN work";
}

}  // namespace
}  // namespace avs::testing
