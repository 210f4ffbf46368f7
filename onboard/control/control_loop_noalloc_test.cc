// The cycles that run PROCESSVIEW and the pan-tilt unit never touch the heap
// (DESIGN.md §5: no allocation in the control loop). A malloc interposer
// (forwarding to glibc's __libc_* entry points) counts calls made on this
// thread while a guard is armed; operator new goes through malloc. The
// path-following cycle over the CAN drives has its own such test
// (tests/rt_noalloc_test.cc); this one walks a view through every phase —
// drive, turn, point, settle, capture request, the perception's answer,
// preemption — plus SetPanTilt, with the pose history recording.
#include <gtest/gtest.h>

#include <cstdlib>

#include "onboard/common/allocation_counter.h"
#include "onboard/common/spsc_queue.h"
#include "onboard/control/control_loop.h"
#include "onboard/control/fake_hardware.h"

namespace avs::onboard::control {
namespace {

TEST(ControlLoopNoAllocTest, TheInterposerSeesAnAllocation) {
  long seen = 0;
  {
    common::AllocationGuard guard;
    void* volatile p = std::malloc(32);
    seen = guard.count();
    std::free(p);
  }
  EXPECT_EQ(seen, 1);
}

TEST(ControlLoopNoAllocTest, ProcessViewAndPanTiltCyclesAllocateNothing) {
  FakeBase base;
  FakeLaser laser;
  laser.SetWallAhead(3.0);
  FakePanTilt pan_tilt;
  LinkHealth link;
  common::SpscQueue<ControlCommand> commands(8);
  common::SpscQueue<CommandDone> done(64);
  common::SpscQueue<StatusSample> status(4096);
  common::SpscQueue<CaptureRequest> captures(4);
  common::SpscQueue<CaptureDone> captured(4);
  PoseHistory poses;
  ControlConfig config;
  config.realtime_priority = 0;
  ControlLoop loop(config, &base, &laser, &link, &commands, &done, &status);
  loop.AttachPerception({&pan_tilt, &captures, &captured, &poses});

  double t = 0;
  long allocations = 0;
  int requests = 0;
  CaptureRequest request;
  CommandDone finished;
  int outcomes[8] = {};
  auto cycles = [&](int n) {
    for (int i = 0; i < n; ++i) {
      t += 0.01;
      link.last_server_message_s.store(t);
      {
        common::AllocationGuard guard;
        loop.Step(t);
        allocations += guard.count();
      }
      if (captures.TryPop(&request)) {
        ++requests;
        captured.TryPush({request.command_id, true});
      }
      while (done.TryPop(&finished)) ++outcomes[static_cast<int>(finished.outcome)];
    }
  };
  ControlCommand view{};
  view.id = 1;
  view.kind = CommandKind::kProcessView;
  view.waypoint_count = 1;
  view.waypoints_odom[0] = {1.0, 0.5, 1.5};
  view.align_yaw = true;
  view.pan_rad = 0.5;
  view.tilt_rad = -0.3;
  view.labels.count = 1;
  ASSERT_TRUE(commands.TryPush(view));
  cycles(1500);  // drive, turn, point, settle, capture, done
  view.id = 2;
  view.waypoints_odom[0] = {0.0, 0.0, 0.0};
  ASSERT_TRUE(commands.TryPush(view));
  cycles(100);
  ControlCommand point{};  // preempts view 2 mid-way
  point.id = 3;
  point.kind = CommandKind::kSetPanTilt;
  point.pan_rad = -0.5;
  ASSERT_TRUE(commands.TryPush(point));
  cycles(300);
  EXPECT_EQ(allocations, 0) << "heap allocations inside PROCESSVIEW / pan-tilt control cycles";
  EXPECT_EQ(requests, 1) << "view 1 was captured";
  EXPECT_EQ(outcomes[static_cast<int>(CommandOutcome::kSucceeded)], 2) << "view 1 and the pan-tilt command";
  EXPECT_EQ(outcomes[static_cast<int>(CommandOutcome::kPreempted)], 1) << "view 2";
}

}  // namespace
}  // namespace avs::onboard::control
