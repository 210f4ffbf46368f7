// The cycles that run PROCESSVIEW and the pan-tilt unit never touch the heap
// (DESIGN.md §5: no allocation in the control loop). A malloc interposer
// (forwarding to glibc's __libc_* entry points) counts calls made on this
// thread while a guard is armed; operator new goes through malloc. The
// path-following cycle over the CAN drives has its own such test
// (tests/rt_noalloc_test.cc); this one walks a view through every phase —
// drive, turn, point, settle, capture request, the perception's answer,
// preemption — plus SetPanTilt, with the pose history recording; and every
// stop that carries a StopReason (watchdogs, BLOCKED, a view's timeout).
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>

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

// The loop on fake hardware, a wall 3 m ahead, pan-tilt unit, perception queues
// and pose history attached.
struct Rig {
  FakeBase base;
  FakeLaser laser;
  FakePanTilt pan_tilt;
  LinkHealth link;
  common::SpscQueue<ControlCommand> commands{8};
  common::SpscQueue<CommandDone> done{64};
  common::SpscQueue<StatusSample> status{4096};
  common::SpscQueue<CaptureRequest> captures{4};
  common::SpscQueue<CaptureDone> captured{4};
  PoseHistory poses;
  std::unique_ptr<ControlLoop> loop;

  explicit Rig(ControlConfig config = {}) {
    laser.SetWallAhead(3.0);
    config.realtime_priority = 0;
    loop = std::make_unique<ControlLoop>(config, &base, &laser, &link, &commands, &done, &status);
    loop->AttachPerception({&pan_tilt, &captures, &captured, &poses});
  }
};

TEST(ControlLoopNoAllocTest, ProcessViewAndPanTiltCyclesAllocateNothing) {
  Rig rig;
  auto& [base, laser, pan_tilt, link, commands, done, status, captures, captured, poses, loop_ptr] = rig;
  ControlLoop& loop = *loop_ptr;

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

TEST(ControlLoopNoAllocTest, SafetyStopsAndTheirReasonsAllocateNothing) {
  // Every way the loop ends a moving command with a reason: a stale laser, a
  // lost link, a lost drive heartbeat, a drive fault, a bus error, an obstacle
  // (BLOCKED) and a view the perception never answers (TIMED_OUT).
  ControlConfig config;
  config.blocked_timeout_s = 1.0;
  config.view_timeout_s = 2.0;
  Rig rig(config);
  auto& [base, laser, pan_tilt, link, commands, done, status, captures, captured, poses, loop_ptr] = rig;
  ControlLoop& loop = *loop_ptr;

  double t = 0;
  long allocations = 0;
  int causes[kStopCauseCount] = {};
  CaptureRequest request;
  CommandDone finished;
  auto cycles = [&](int n, bool link_alive) {
    for (int i = 0; i < n; ++i) {
      t += 0.01;
      if (link_alive) link.last_server_message_s.store(t);
      {
        common::AllocationGuard guard;
        loop.Step(t);
        allocations += guard.count();
      }
      while (captures.TryPop(&request)) {
      }  // the perception never answers
      while (done.TryPop(&finished)) ++causes[static_cast<int>(finished.reason.cause)];
    }
  };
  uint64_t id = 0;
  auto follow = [&] {
    ControlCommand c{};
    c.id = ++id;
    c.kind = CommandKind::kFollowPath;
    c.waypoint_count = 1;
    c.waypoints_odom[0] = {100.0, 0.0, 0.0};
    ASSERT_TRUE(commands.TryPush(c));
  };
  follow();
  cycles(100, true);
  laser.publishing = false;
  cycles(100, true);
  laser.publishing = true;
  follow();
  cycles(300, false);
  follow();
  cycles(50, true);
  base.feedback.heartbeat_lost = true;
  cycles(10, true);
  base.feedback.heartbeat_lost = false;
  base.feedback.fault = true;
  base.feedback.emcy_code = 0x2310;
  follow();
  cycles(10, true);
  base.feedback.fault = false;
  cycles(10, true);  // healthy feedback again before the bus fails
  base.io_error = true;
  follow();
  cycles(10, true);
  base.io_error = false;
  laser.SetWallAhead(0.4);  // inside the margin, whichever way the robot turns
  follow();
  cycles(200, true);
  laser.SetWallAhead(3.0);
  ControlCommand view{};
  view.id = ++id;
  view.kind = CommandKind::kProcessView;
  view.waypoint_count = 1;
  view.waypoints_odom[0] = loop.pose_odom();
  view.align_yaw = true;
  ASSERT_TRUE(commands.TryPush(view));
  cycles(400, true);
  EXPECT_EQ(allocations, 0) << "heap allocations in control cycles that stop commands";
  EXPECT_EQ(causes[static_cast<int>(StopCause::kLaserStale)], 1);
  EXPECT_EQ(causes[static_cast<int>(StopCause::kLinkLost)], 1);
  EXPECT_EQ(causes[static_cast<int>(StopCause::kDriveHeartbeatLost)], 1);
  EXPECT_EQ(causes[static_cast<int>(StopCause::kDriveFault)], 1);
  EXPECT_EQ(causes[static_cast<int>(StopCause::kBaseIoError)], 1);
  EXPECT_EQ(causes[static_cast<int>(StopCause::kBlocked)], 1);
  EXPECT_EQ(causes[static_cast<int>(StopCause::kViewNoAnswer)], 1);
}

}  // namespace
}  // namespace avs::onboard::control
