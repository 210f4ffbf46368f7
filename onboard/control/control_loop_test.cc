#include "onboard/control/control_loop.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <optional>

#include "onboard/control/fake_hardware.h"
#include "onboard/control/stop_reason.h"

namespace avs::onboard::control {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;

struct Rig {
  ControlConfig config;
  FakeBase base;
  FakeLaser laser;
  FakePanTilt pan_tilt;
  LinkHealth link;
  common::SpscQueue<ControlCommand> commands{8};
  common::SpscQueue<CommandDone> done{8};
  common::SpscQueue<StatusSample> status{4096};
  common::SpscQueue<CaptureRequest> captures{4};
  common::SpscQueue<CaptureDone> captured{4};
  PoseHistory poses;
  std::unique_ptr<ControlLoop> loop;
  double t = 0;

  explicit Rig(const std::function<void(ControlConfig*)>& configure = {}) {
    config.realtime_priority = 0;
    if (configure) configure(&config);
    loop = std::make_unique<ControlLoop>(config, &base, &laser, &link, &commands, &done, &status);
    loop->AttachPerception({&pan_tilt, &captures, &captured, &poses});
  }
  void Step(bool link_alive = true) {
    t += 1.0 / config.rate_hz;
    if (link_alive) link.last_server_message_s = t;
    loop->Step(t);
  }
  void Run(double seconds, bool link_alive = true) {
    for (int i = 0; i < static_cast<int>(seconds * config.rate_hz); ++i) Step(link_alive);
  }
  void FollowTo(double x, double y, uint64_t id = 1) {
    ControlCommand c;
    c.id = id;
    c.kind = CommandKind::kFollowPath;
    c.waypoint_count = 1;
    c.waypoints_odom[0] = {x, y, 0};
    ASSERT_TRUE(commands.TryPush(c));
  }
  // A view at (x, y, yaw) in odom with the pan-tilt at (pan, tilt).
  void ViewAt(double x, double y, double yaw, double pan, double tilt, uint64_t id = 1) {
    ControlCommand c;
    c.id = id;
    c.kind = CommandKind::kProcessView;
    c.waypoint_count = 1;
    c.waypoints_odom[0] = {x, y, yaw};
    c.align_yaw = true;
    c.pan_rad = pan;
    c.tilt_rad = tilt;
    c.view_id = 100 + id;
    c.odom_in_map = {5.0, -1.0, 0.3};
    c.labels.count = 2;
    c.labels.ids = {3, 7};
    ASSERT_TRUE(commands.TryPush(c));
  }
  // Steps until a capture request appears (at most `seconds`).
  std::optional<CaptureRequest> RunUntilCapture(double seconds) {
    CaptureRequest r;
    for (int i = 0; i < static_cast<int>(seconds * config.rate_hz); ++i) {
      Step();
      if (captures.TryPop(&r)) return r;
    }
    return std::nullopt;
  }
  // The perception answers the view `id`; the loop ends it with `outcome`.
  CommandDone AnswerCapture(uint64_t id, bool ok, CommandOutcome outcome) {
    EXPECT_TRUE(captured.TryPush({id, ok}));
    Step();
    CommandDone d;
    EXPECT_TRUE(done.TryPop(&d));
    EXPECT_EQ(d.id, id);
    EXPECT_EQ(d.outcome, outcome);
    return d;
  }
  // Steps until a command ends (at most `seconds`).
  std::optional<CommandDone> RunUntilDone(double seconds, bool link_alive = true) {
    CommandDone d;
    for (int i = 0; i < static_cast<int>(seconds * config.rate_hz); ++i) {
      Step(link_alive);
      if (done.TryPop(&d)) return d;
    }
    return std::nullopt;
  }
  double period() const { return 1.0 / config.rate_hz; }
  double ForwardSpeed() const {
    return 0.5 * (base.commanded_left + base.commanded_right) * config.wheel_radius_m;
  }
};

TEST(ControlLoopTest, FollowsAPathToItsGoal) {
  Rig rig;
  rig.FollowTo(2.0, 1.0);
  rig.Run(15);
  EXPECT_NEAR(rig.loop->pose_odom().x, 2.0, 0.2);
  EXPECT_NEAR(rig.loop->pose_odom().y, 1.0, 0.2);
  CommandDone done;
  ASSERT_TRUE(rig.done.TryPop(&done));
  EXPECT_EQ(done.id, 1u);
  EXPECT_EQ(done.outcome, CommandOutcome::kSucceeded);
}

TEST(ControlLoopTest, NeverEntersTheSafetyMarginWhateverTheCommand) {
  // A wall across the way (the line x = 1.5) and a goal behind it: whatever arcs
  // the avoidance tries, the robot's centre never comes closer to the wall than
  // robot radius + safety margin, and it ends up stopped in front of it.
  for (double goal_y : {0.0, 0.8, -2.0}) {
    Rig rig;
    rig.FollowTo(5.0, goal_y);
    double closest = 1e9;
    for (int i = 0; i < 1500; ++i) {
      rig.laser.SetScene(rig.loop->pose_odom(), 1.5, {});
      rig.Run(0.01);
      closest = std::min(closest, 1.5 - rig.loop->pose_odom().x);
    }
    const double keep = rig.config.robot_radius_m + rig.config.safety_margin_m;
    EXPECT_GE(closest, keep - 0.01) << "goal y " << goal_y;
    EXPECT_LT(closest, keep + 0.15) << "it did approach, goal y " << goal_y;
  }
}

// Drives the rig among `pillars` (fixed in odom) for up to `seconds` or until the active
// command ends: how close the body came to any pillar's surface, when the robot first
// turned more than 0.05 rad from its start heading, and how the command ended.
struct PillarRun {
  double closest = 1e9;
  double first_turn_s = -1;
  std::optional<CommandDone> done;
};
PillarRun RunAmongPillars(Rig& rig, const std::vector<FakeLaser::Pillar>& pillars, double seconds) {
  PillarRun run;
  const double yaw0 = rig.loop->pose_odom().yaw;
  for (int i = 0; i < static_cast<int>(seconds / 0.01) && !run.done; ++i) {
    rig.laser.SetScene(rig.loop->pose_odom(), 1e9, pillars);
    rig.Run(0.01);
    const Pose2& p = rig.loop->pose_odom();
    for (const FakeLaser::Pillar& q : pillars) {
      run.closest = std::min(run.closest, std::hypot(p.x - q.x, p.y - q.y) - q.radius);
    }
    const bool turned = std::abs(std::remainder(p.yaw - yaw0, 2 * M_PI)) > 0.05;
    if (run.first_turn_s < 0 && turned) run.first_turn_s = 0.01 * (i + 1);
    CommandDone d;
    if (rig.done.TryPop(&d)) run.done = d;
  }
  return run;
}

// A post whose surface is `gap` from the robot's centre at 60° to its right.
FakeLaser::Pillar PostAtTheRight(double gap) {
  const double a = -M_PI / 3;
  return {(gap + 0.05) * std::cos(a), (gap + 0.05) * std::sin(a), 0.05};
}

TEST(ControlLoopTest, SteersAroundAPillarOnTheWayToItsGoal) {
  Rig rig;
  const FakeLaser::Pillar pillar{2.0, 0.05, 0.2};
  rig.FollowTo(4.0, 0.0);
  const PillarRun run = RunAmongPillars(rig, {pillar}, 30.0);
  const bool succeeded = run.done && run.done->outcome == CommandOutcome::kSucceeded;
  EXPECT_TRUE(succeeded) << "stuck at " << rig.loop->pose_odom().x << ", " << rig.loop->pose_odom().y;
  EXPECT_GE(run.closest, rig.config.robot_radius_m + rig.config.safety_margin_m - 0.01);
}

// The robot stands with a post's surface 0.33 m from its centre at 60° to its right,
// inside radius + margin (0.45 m here), and its goal straight ahead: every forward arc
// starts towards the post. Turning towards the path asks for no turn at all, so the
// robot used to stand there until BLOCKED; it turns away on the spot until a way is
// free, drives out and reaches the goal, never closer to the post than it started.
TEST(ControlLoopTest, BoxedInByAReturnInsideTheMarginItTurnsAwayAndDrivesOut) {
  Rig rig;
  const double start_gap = 0.33;
  ASSERT_LT(start_gap, rig.config.robot_radius_m + rig.config.safety_margin_m);
  rig.FollowTo(3.0, 0.0);
  const PillarRun run = RunAmongPillars(rig, {PostAtTheRight(start_gap)}, 30.0);
  ASSERT_TRUE(run.done.has_value()) << "still going after 30 s at " << rig.loop->pose_odom().x << ", "
                                    << rig.loop->pose_odom().y;
  EXPECT_EQ(run.done->outcome, CommandOutcome::kSucceeded)
      << "ended at " << run.done->pose_odom.x << ", " << run.done->pose_odom.y;
  EXPECT_GE(run.closest, start_gap - 0.01);
  // A recovery: the robot holds its heading while obstacle-stopped for escape_after_s.
  EXPECT_GE(run.first_turn_s, rig.config.escape_after_s);
}

// The same post, but the goal only 0.6 m ahead: a goal that close which the robot cannot
// reach is not escaped from (turning away frees only the way back in). It ends BLOCKED
// after blocked_timeout_s, facing where it did.
TEST(ControlLoopTest, ANearGoalBehindAReturnAtTheMarginEndsBlockedWithoutAnEscape) {
  Rig rig([](ControlConfig* c) { c->blocked_timeout_s = 6.0; });
  rig.FollowTo(0.6, 0.0);
  const PillarRun run = RunAmongPillars(rig, {PostAtTheRight(0.33)}, 10.0);
  ASSERT_TRUE(run.done.has_value());
  EXPECT_EQ(run.done->outcome, CommandOutcome::kBlocked);
  EXPECT_LT(run.first_turn_s, 0.0) << "turned at " << run.first_turn_s << " s";
}

TEST(ControlLoopTest, LinkSilenceZeroesVelocityInTheSameCycle) {
  Rig rig;
  rig.FollowTo(10.0, 0.0);
  rig.Run(2);
  ASSERT_GT(rig.ForwardSpeed(), 0.1);
  // Silence: the first cycle past the timeout must write zero.
  const double silent_from = rig.t;
  const double period = 1.0 / rig.config.rate_hz;
  bool stopped = false;
  while (!stopped && rig.t < silent_from + 1.0) {
    rig.t += period;
    rig.loop->Step(rig.t);
    stopped = rig.base.commanded_left == 0 && rig.base.commanded_right == 0;
  }
  ASSERT_TRUE(stopped);
  EXPECT_LE(rig.t - silent_from, rig.config.link_timeout_s + period + 1e-9);
  CommandDone done;
  EXPECT_FALSE(rig.done.TryPop(&done)) << "a short outage pauses the path";
  rig.Run(rig.config.link_abort_s, /*link_alive=*/false);
  ASSERT_TRUE(rig.done.TryPop(&done));
  EXPECT_EQ(done.outcome, CommandOutcome::kAbortedSafety);
}

TEST(ControlLoopTest, APathResumesAfterAShortLinkOutage) {
  Rig rig;
  rig.FollowTo(3.0, 0.0);
  rig.Run(1.0);
  rig.Run(0.6, /*link_alive=*/false);
  const double paused_at = rig.loop->pose_odom().x;
  EXPECT_NEAR(rig.ForwardSpeed(), 0.0, 1e-12);
  rig.Run(10.0);
  CommandDone done;
  ASSERT_TRUE(rig.done.TryPop(&done));
  EXPECT_EQ(done.outcome, CommandOutcome::kSucceeded);
  EXPECT_GT(rig.loop->pose_odom().x, paused_at + 1.0);
}

TEST(ControlLoopTest, StaleLaserStops) {
  Rig rig;
  rig.FollowTo(10.0, 0.0);
  rig.Run(2);
  ASSERT_GT(rig.ForwardSpeed(), 0.1);
  rig.laser.publishing = false;
  rig.Run(rig.config.laser_timeout_s + 0.05);
  EXPECT_EQ(rig.ForwardSpeed(), 0.0);
}

TEST(ControlLoopTest, ACommandWaitsForTheFirstLaserScan) {
  Rig rig;
  rig.laser.publishing = false;  // the laser is still starting
  rig.FollowTo(1.0, 0.0);
  rig.Run(1.0);
  EXPECT_NEAR(rig.ForwardSpeed(), 0.0, 1e-12);
  CommandDone done;
  EXPECT_FALSE(rig.done.TryPop(&done)) << "held, not aborted";
  rig.laser.publishing = true;
  rig.Run(5.0);
  ASSERT_TRUE(rig.done.TryPop(&done));
  EXPECT_EQ(done.outcome, CommandOutcome::kSucceeded);
  // Once it has delivered, a laser that goes quiet stops and aborts at once.
  rig.FollowTo(3.0, 0.0, 2);
  rig.Run(0.5);
  rig.laser.publishing = false;
  rig.Run(1.0);
  ASSERT_TRUE(rig.done.TryPop(&done));
  EXPECT_EQ(done.outcome, CommandOutcome::kAbortedSafety);
}

TEST(ControlLoopTest, ACommandWaitsForTheDrivesToComeUp) {
  Rig rig;
  rig.base.booting = true;
  rig.FollowTo(1.0, 0.0);
  rig.Run(1.0);
  EXPECT_NEAR(rig.ForwardSpeed(), 0.0, 1e-12);
  CommandDone done;
  EXPECT_FALSE(rig.done.TryPop(&done)) << "held, not aborted";
  rig.base.booting = false;
  rig.Run(5.0);
  ASSERT_TRUE(rig.done.TryPop(&done));
  EXPECT_EQ(done.outcome, CommandOutcome::kSucceeded);
}

TEST(ControlLoopTest, DriveFaultQuickStops) {
  Rig rig;
  rig.FollowTo(10.0, 0.0);
  rig.Run(2);
  rig.base.feedback.heartbeat_lost = true;
  rig.Run(0.01);
  EXPECT_TRUE(rig.base.quick_stop);
  EXPECT_EQ(rig.ForwardSpeed(), 0.0);
}

TEST(ControlLoopTest, AFaultTheBaseResetsItselfAbortsTheActivePathAndHoldsTheNext) {
  Rig rig;
  rig.FollowTo(10.0, 0.0, 1);
  rig.Run(2);
  ASSERT_GT(rig.ForwardSpeed(), 0.1);
  // The drives lost our heartbeat (EMCY 0x8130); the base resets that itself.
  rig.base.feedback.fault = true;
  rig.base.feedback.fault_recovering = true;
  rig.base.feedback.emcy_code = 0x8130;
  rig.Step();
  CommandDone done;
  ASSERT_TRUE(rig.done.TryPop(&done)) << "the path active when the fault came ends";
  EXPECT_EQ(done.id, 1u);
  EXPECT_EQ(done.outcome, CommandOutcome::kAbortedSafety);
  EXPECT_EQ(done.reason.cause, StopCause::kDriveFault);
  EXPECT_THAT(DescribeStop(done.reason), HasSubstr("EMCY 0x8130"));
  // The next path arrives during the reset: held at zero velocity.
  rig.FollowTo(10.0, 0.0, 2);
  rig.Run(1.0);
  EXPECT_FALSE(rig.done.TryPop(&done)) << "held, not aborted";
  EXPECT_EQ(rig.ForwardSpeed(), 0.0);
  EXPECT_TRUE(rig.base.quick_stop);
  // The reset is done: it drives.
  rig.base.feedback.fault = false;
  rig.base.feedback.fault_recovering = false;
  rig.base.feedback.emcy_code = 0;
  rig.Run(1.0);
  EXPECT_GT(rig.ForwardSpeed(), 0.1);
  EXPECT_FALSE(rig.done.TryPop(&done));
  EXPECT_EQ(rig.loop->stops(StopCause::kDriveFault), 1u);
}

TEST(ControlLoopTest, AHeldCommandIsAbortedWhenTheRecoveryGivesUp) {
  Rig rig;
  rig.base.feedback.fault = true;
  rig.base.feedback.fault_recovering = true;
  rig.base.feedback.emcy_code = 0x8130;
  rig.Run(0.5);
  rig.FollowTo(10.0, 0.0, 1);
  rig.Run(0.5);
  CommandDone done;
  EXPECT_FALSE(rig.done.TryPop(&done));
  rig.base.feedback.fault_recovering = false;  // e.g. this minute's resets are used up
  rig.Step();
  ASSERT_TRUE(rig.done.TryPop(&done));
  EXPECT_EQ(done.outcome, CommandOutcome::kAbortedSafety);
  EXPECT_EQ(done.reason.cause, StopCause::kDriveFault);
  // A fault for a person aborts a new command in its first cycle.
  rig.FollowTo(10.0, 0.0, 2);
  rig.Step();
  ASSERT_TRUE(rig.done.TryPop(&done));
  EXPECT_EQ(done.id, 2u);
  EXPECT_EQ(done.outcome, CommandOutcome::kAbortedSafety);
}

TEST(ControlLoopTest, NewCommandPreemptsTheOld) {
  Rig rig;
  rig.FollowTo(10.0, 0.0, 1);
  rig.Run(1);
  ControlCommand stop;
  stop.id = 2;
  stop.kind = CommandKind::kStop;
  ASSERT_TRUE(rig.commands.TryPush(stop));
  rig.Run(3);
  CommandDone first, second;
  ASSERT_TRUE(rig.done.TryPop(&first));
  EXPECT_EQ(first.id, 1u);
  EXPECT_EQ(first.outcome, CommandOutcome::kPreempted);
  EXPECT_EQ(first.reason.cause, StopCause::kNone);
  EXPECT_EQ(DescribeStop(first.reason), "");
  ASSERT_TRUE(rig.done.TryPop(&second));
  EXPECT_EQ(second.id, 2u);
  EXPECT_EQ(second.outcome, CommandOutcome::kSucceeded);
  EXPECT_EQ(second.reason.cause, StopCause::kNone);
  EXPECT_EQ(rig.ForwardSpeed(), 0.0);
}

TEST(ControlLoopTest, PublishesStatusAtTheTelemetryRate) {
  Rig rig;
  rig.Run(1.0);
  int samples = 0;
  StatusSample s;
  while (rig.status.TryPop(&s)) ++samples;
  EXPECT_NEAR(samples, rig.config.telemetry_rate_hz, 2);
}

// --- PROCESSVIEW -----------------------------------------------------------

TEST(ProcessViewTest, DrivesTurnsPointsSettlesThenRequestsACapture) {
  Rig rig;
  rig.ViewAt(2.0, 1.0, M_PI / 2, 0.4, -0.3);
  const double period = 1.0 / rig.config.rate_hz;
  double arrived_s = -1, still_and_pointed_s = -1;
  std::optional<CaptureRequest> request;
  CaptureRequest r;
  for (int i = 0; i < 3000 && !request; ++i) {
    rig.Step();
    const Pose2& p = rig.loop->pose_odom();
    const bool at_pose = std::hypot(p.x - 2.0, p.y - 1.0) < rig.config.goal_tolerance_m &&
                         std::abs(std::remainder(p.yaw - M_PI / 2, 2 * M_PI)) < rig.config.yaw_tolerance_rad;
    if (at_pose && arrived_s < 0) arrived_s = rig.t;
    if (arrived_s < 0) {
      // The unit is pointed only once the robot is at the view pose.
      EXPECT_EQ(rig.pan_tilt.target_pan, 0.0) << "at t " << rig.t;
      EXPECT_EQ(rig.pan_tilt.target_tilt, 0.0) << "at t " << rig.t;
    }
    const bool still = rig.base.commanded_left == 0 && rig.base.commanded_right == 0;
    if (still && rig.pan_tilt.state.in_position && rig.pan_tilt.state.pan_rad == 0.4 && still_and_pointed_s < 0) {
      still_and_pointed_s = rig.t;
    }
    if (rig.captures.TryPop(&r)) request = r;
  }
  ASSERT_TRUE(request) << "no capture at " << rig.loop->pose_odom().x << ", " << rig.loop->pose_odom().y;
  ASSERT_GT(arrived_s, 0);
  ASSERT_GT(still_and_pointed_s, 0);
  // Settled for view_settle_s before the request, and the request says where.
  EXPECT_GE(request->stamp_s - still_and_pointed_s, rig.config.view_settle_s - 2 * period);
  EXPECT_LE(request->stamp_s - still_and_pointed_s, rig.config.view_settle_s + 3 * period);
  EXPECT_EQ(request->command_id, 1u);
  EXPECT_EQ(request->view_id, 101u);
  EXPECT_NEAR(request->pose_odom.x, 2.0, rig.config.goal_tolerance_m);
  EXPECT_NEAR(request->pose_odom.y, 1.0, rig.config.goal_tolerance_m);
  EXPECT_NEAR(request->pose_odom.yaw, M_PI / 2, rig.config.yaw_tolerance_rad);
  EXPECT_DOUBLE_EQ(request->pan_rad, 0.4);
  EXPECT_DOUBLE_EQ(request->tilt_rad, -0.3);
  EXPECT_DOUBLE_EQ(request->odom_in_map.x, 5.0);
  EXPECT_DOUBLE_EQ(request->odom_in_map.yaw, 0.3);
  ASSERT_EQ(request->labels.count, 2);
  EXPECT_EQ(request->labels.ids[1], 7);
  // While the perception works the robot holds still and the command stays open.
  rig.Run(1.0);
  CommandDone done;
  EXPECT_FALSE(rig.done.TryPop(&done));
  EXPECT_EQ(rig.ForwardSpeed(), 0.0);
  EXPECT_FALSE(rig.captures.TryPop(&r)) << "one capture per view";
  rig.AnswerCapture(1, true, CommandOutcome::kSucceeded);
}

TEST(ProcessViewTest, SettleTimeIsConfigurable) {
  for (double settle_s : {0.2, 1.5}) {
    Rig rig([&](ControlConfig* c) { c->view_settle_s = settle_s; });
    rig.ViewAt(0.0, 0.0, 0.0, 0.0, 0.0);  // already there, nothing to point
    const std::optional<CaptureRequest> request = rig.RunUntilCapture(5.0);
    ASSERT_TRUE(request);
    EXPECT_NEAR(request->stamp_s, settle_s, 0.05) << settle_s;
  }
}

TEST(ProcessViewTest, APerceptionFailureEndsFailedAndSilenceEndsTimedOut) {
  Rig rig;
  rig.ViewAt(0.5, 0.0, 0.0, 0.0, 0.0);
  ASSERT_TRUE(rig.RunUntilCapture(10.0));
  const CommandDone failed = rig.AnswerCapture(1, false, CommandOutcome::kFailed);
  EXPECT_EQ(failed.reason.cause, StopCause::kViewCaptureFailed);
  CommandDone done;

  rig.ViewAt(0.5, 0.0, 0.0, 0.0, 0.0, 2);
  ASSERT_TRUE(rig.RunUntilCapture(10.0));
  rig.Run(rig.config.view_timeout_s - 1.0);
  EXPECT_FALSE(rig.done.TryPop(&done));
  rig.Run(1.5);
  ASSERT_TRUE(rig.done.TryPop(&done));
  EXPECT_EQ(done.id, 2u);
  EXPECT_EQ(done.outcome, CommandOutcome::kTimedOut);
  // Captured, so the perception is what it waited for; the figures are the loop's.
  EXPECT_EQ(done.reason.cause, StopCause::kViewNoAnswer);
  EXPECT_DOUBLE_EQ(done.reason.limit, rig.config.view_timeout_s);
  EXPECT_GT(done.reason.value, rig.config.view_timeout_s);
  EXPECT_LE(done.reason.value, rig.config.view_timeout_s + rig.period() + 1e-9);
  EXPECT_THAT(DescribeStop(done.reason), HasSubstr("no answer from the perception 10."));
}

TEST(ProcessViewTest, ANewerCommandPreemptsItInEveryPhase) {
  // While driving: no capture is ever requested.
  {
    Rig rig;
    rig.ViewAt(3.0, 0.0, 0.0, 0.0, 0.0, 1);
    rig.Run(1.0);
    rig.FollowTo(0.5, 0.0, 2);
    rig.Run(10.0);
    CommandDone done;
    ASSERT_TRUE(rig.done.TryPop(&done));
    EXPECT_EQ(done.id, 1u);
    EXPECT_EQ(done.outcome, CommandOutcome::kPreempted);
    CaptureRequest r;
    EXPECT_FALSE(rig.captures.TryPop(&r));
  }
  // While the perception works: its late answer does not end the new command.
  {
    Rig rig;
    rig.ViewAt(0.3, 0.0, 0.0, 0.0, 0.0, 1);
    ASSERT_TRUE(rig.RunUntilCapture(10.0));
    rig.ViewAt(0.3, 0.0, 1.0, 0.0, 0.0, 2);
    rig.Step();
    CommandDone done;
    ASSERT_TRUE(rig.done.TryPop(&done));
    EXPECT_EQ(done.id, 1u);
    EXPECT_EQ(done.outcome, CommandOutcome::kPreempted);
    ASSERT_TRUE(rig.captured.TryPush({1, true}));  // the old view's answer
    rig.Run(0.2);
    EXPECT_FALSE(rig.done.TryPop(&done)) << "a preempted view's capture does not complete the next one";
    const std::optional<CaptureRequest> second = rig.RunUntilCapture(10.0);
    ASSERT_TRUE(second);
    EXPECT_EQ(second->command_id, 2u);
    rig.AnswerCapture(2, true, CommandOutcome::kSucceeded);
  }
}

TEST(ProcessViewTest, LinkLossAndDriveFaultsAbortIt) {
  {
    Rig rig;
    rig.ViewAt(0.3, 0.0, 0.0, 0.0, 0.0);
    ASSERT_TRUE(rig.RunUntilCapture(10.0));
    rig.Run(rig.config.link_abort_s + 0.1, /*link_alive=*/false);
    CommandDone done;
    ASSERT_TRUE(rig.done.TryPop(&done));
    EXPECT_EQ(done.outcome, CommandOutcome::kAbortedSafety);
    EXPECT_EQ(done.reason.cause, StopCause::kLinkLost);
  }
  {
    Rig rig;
    rig.ViewAt(3.0, 0.0, 0.0, 0.0, 0.0);
    rig.Run(1.0);
    rig.base.feedback.heartbeat_lost = true;
    rig.Step();
    CommandDone done;
    ASSERT_TRUE(rig.done.TryPop(&done));
    EXPECT_EQ(done.outcome, CommandOutcome::kAbortedSafety);
    EXPECT_EQ(done.reason.cause, StopCause::kDriveHeartbeatLost);
    EXPECT_TRUE(rig.base.quick_stop);
  }
}

TEST(ProcessViewTest, ObstacleAvoidanceStaysActiveOnTheWayToAView) {
  // A wall across the straight path to the view: the robot stops short of the
  // margin and the view ends BLOCKED; no capture is taken.
  Rig rig([](ControlConfig* c) { c->blocked_timeout_s = 2.0; });
  rig.ViewAt(4.0, 0.0, 0.0, 0.0, 0.0);
  double closest = 1e9;
  CommandDone done;
  bool finished = false;
  for (int i = 0; i < 2000 && !finished; ++i) {
    rig.laser.SetScene(rig.loop->pose_odom(), 1.5, {});
    rig.Step();
    closest = std::min(closest, 1.5 - rig.loop->pose_odom().x);
    finished = rig.done.TryPop(&done);
  }
  ASSERT_TRUE(finished);
  EXPECT_EQ(done.outcome, CommandOutcome::kBlocked);
  EXPECT_EQ(done.reason.cause, StopCause::kBlocked);
  EXPECT_GE(closest, rig.config.robot_radius_m + rig.config.safety_margin_m - 0.01);
  CaptureRequest r;
  EXPECT_FALSE(rig.captures.TryPop(&r));
}

TEST(ProcessViewTest, SetPanTiltEndsOnceTheUnitIsInPosition) {
  Rig rig;
  rig.pan_tilt.speed_radps = 0.5;
  ControlCommand c;
  c.id = 1;
  c.kind = CommandKind::kSetPanTilt;
  c.pan_rad = -1.0;
  c.tilt_rad = 0.2;
  ASSERT_TRUE(rig.commands.TryPush(c));
  rig.Run(1.5);  // 1 rad at 0.5 rad/s takes 2 s
  CommandDone done;
  EXPECT_FALSE(rig.done.TryPop(&done));
  rig.Run(1.0);
  ASSERT_TRUE(rig.done.TryPop(&done));
  EXPECT_EQ(done.outcome, CommandOutcome::kSucceeded);
  EXPECT_DOUBLE_EQ(rig.pan_tilt.state.pan_rad, -1.0);
  EXPECT_DOUBLE_EQ(rig.pan_tilt.state.tilt_rad, 0.2);
}

TEST(ControlLoopTest, RecordsItsOdometryInThePoseHistory) {
  Rig rig;
  rig.FollowTo(2.0, 0.0);
  rig.Run(2.0);
  const std::optional<PoseHistory::Sample> latest = rig.poses.Latest();
  ASSERT_TRUE(latest);
  EXPECT_DOUBLE_EQ(latest->stamp_s, rig.t);
  EXPECT_DOUBLE_EQ(latest->pose.x, rig.loop->pose_odom().x);
  const std::optional<Pose2> earlier = rig.poses.At(rig.t - 1.0);
  ASSERT_TRUE(earlier);
  EXPECT_LT(earlier->x, latest->pose.x - 0.2) << "the robot was behind a second ago";
}

TEST(ControlLoopTest, LinkWatchdogCountsWallSecondsUnderATimeScale) {
  // At 10x, 1 s of loop time is 0.1 s of wall time: within the 0.25 s link
  // timeout. 3 s of loop time (0.3 s wall) is not.
  LoopClock fast(10.0);
  Rig rig;
  rig.loop->SetClock(&fast);
  rig.FollowTo(20.0, 0.0);
  rig.Run(2.0);
  ASSERT_GT(rig.ForwardSpeed(), 0.1);
  rig.Run(1.0, /*link_alive=*/false);
  EXPECT_GT(rig.ForwardSpeed(), 0.1);
  rig.Run(2.0, /*link_alive=*/false);
  EXPECT_EQ(rig.ForwardSpeed(), 0.0);
}

// --- Why a command stopped (StopReason) -----------------------------------

TEST(StopReasonTest, AStaleLaserAbortsAPathSayingHowOldTheLastScanWas) {
  Rig rig([](ControlConfig* c) { c->laser_timeout_s = 0.3; });
  rig.FollowTo(10.0, 0.0);
  rig.Run(2);
  ASSERT_GT(rig.ForwardSpeed(), 0.1);
  const double last_scan_s = rig.t;
  rig.laser.publishing = false;
  const std::optional<CommandDone> done = rig.RunUntilDone(2.0);
  ASSERT_TRUE(done);
  EXPECT_EQ(done->outcome, CommandOutcome::kAbortedSafety);
  EXPECT_EQ(rig.ForwardSpeed(), 0.0);
  const StopReason& r = done->reason;
  EXPECT_EQ(r.cause, StopCause::kLaserStale);
  EXPECT_DOUBLE_EQ(r.limit, 0.3);
  EXPECT_NEAR(r.value, done->stamp_s - last_scan_s, 1e-9);
  EXPECT_GT(r.value, 0.3);
  EXPECT_LE(r.value, 0.3 + rig.period() + 1e-9) << "stopped in the first cycle past the limit";
  EXPECT_EQ(r.also, 0) << "the link was alive, the drives fine";
  EXPECT_THAT(DescribeStop(r), MatchesRegex("laser stale: last scan 0\\.3[01]? s ago \\(limit 0\\.3 s\\)"));
  EXPECT_EQ(rig.loop->stops(StopCause::kLaserStale), 1u);
  EXPECT_EQ(rig.loop->stops(StopCause::kLinkLost), 0u);
}

TEST(StopReasonTest, UnderATimeScaleTheLaserAgeIsLoopTimeAndTheTextGivesTheWallTimeToo) {
  // At time scale 3 the 0.5 s limit is 0.17 s of wall time: the figure a
  // starved laser thread has to beat.
  LoopClock fast(3.0);
  Rig rig;
  rig.loop->SetClock(&fast);
  rig.FollowTo(10.0, 0.0);
  rig.Run(2);
  rig.laser.publishing = false;
  const std::optional<CommandDone> done = rig.RunUntilDone(2.0);
  ASSERT_TRUE(done);
  EXPECT_EQ(done->reason.cause, StopCause::kLaserStale);
  EXPECT_GT(done->reason.value, rig.config.laser_timeout_s);
  EXPECT_DOUBLE_EQ(done->reason.time_scale, 3.0);
  EXPECT_THAT(
      DescribeStop(done->reason),
      MatchesRegex("laser stale: last scan 0\\.5[01]? s ago \\(limit 0\\.5 s; 0\\.17 s wall at time scale 3\\.0\\)"));
}

TEST(StopReasonTest, ALaserThatNeverDeliversEndsTheCommandAfterTheGrace) {
  Rig rig([](ControlConfig* c) { c->laser_startup_grace_s = 1.0; });
  rig.laser.publishing = false;
  rig.FollowTo(2.0, 0.0);
  const std::optional<CommandDone> done = rig.RunUntilDone(3.0);
  ASSERT_TRUE(done);
  EXPECT_EQ(done->outcome, CommandOutcome::kAbortedSafety);
  EXPECT_EQ(done->reason.cause, StopCause::kLaserNoScan);
  EXPECT_DOUBLE_EQ(done->reason.limit, 1.0);
  EXPECT_GE(done->reason.value, 1.0 - 1e-9);
  EXPECT_LE(done->reason.value, 1.0 + rig.period() + 1e-9);
  EXPECT_LT(done->reason.scan_age_s, 0) << "no scan ever";
  EXPECT_THAT(DescribeStop(done->reason), HasSubstr("laser: no scan in the 1.0"));
}

TEST(StopReasonTest, LinkLossAbortsAPathSayingHowLongTheServerWasSilentInWallSeconds) {
  for (double scale : {1.0, 4.0}) {
    LoopClock clock(scale);
    Rig rig;
    rig.loop->SetClock(&clock);
    rig.FollowTo(50.0, 0.0);
    rig.Run(1.0);
    const double last_heard_s = rig.t;
    const std::optional<CommandDone> done = rig.RunUntilDone(20.0, /*link_alive=*/false);
    ASSERT_TRUE(done) << scale;
    EXPECT_EQ(done->outcome, CommandOutcome::kAbortedSafety);
    const StopReason& r = done->reason;
    EXPECT_EQ(r.cause, StopCause::kLinkLost) << scale;
    EXPECT_DOUBLE_EQ(r.limit, rig.config.link_abort_s);
    EXPECT_NEAR(r.value, (done->stamp_s - last_heard_s) / scale, 1e-9) << "wall seconds, time scale " << scale;
    EXPECT_GT(r.value, rig.config.link_abort_s);
    EXPECT_LE(r.value, rig.config.link_abort_s + rig.period() / scale + 1e-9);
    EXPECT_EQ(r.also, 0) << "a silent link is the cause, not an extra";
    EXPECT_THAT(DescribeStop(r), MatchesRegex("link lost: server silent 2\\.0[0-9]? s wall \\(abort after 2\\.0 s\\)"));
    EXPECT_EQ(rig.loop->stops(StopCause::kLinkLost), 1u);
  }
}

TEST(StopReasonTest, DriveHeartbeatLossFaultsAndBusErrorsAbortAPathEachNamed) {
  struct Case {
    const char* name;
    std::function<void(FakeBase*)> inject;
    StopCause cause;
    const char* text;
  };
  const std::vector<Case> cases = {
      {"heartbeat", [](FakeBase* b) { b->feedback.heartbeat_lost = true; }, StopCause::kDriveHeartbeatLost,
       "drive heartbeat lost (an axis silent beyond drives.heartbeat_timeout_s)"},
      {"fault with EMCY",
       [](FakeBase* b) {
         b->feedback.fault = true;
         b->feedback.emcy_code = 0x7500;
       },
       StopCause::kDriveFault, "drive fault: EMCY 0x7500"},
      {"fault without EMCY", [](FakeBase* b) { b->feedback.fault = true; }, StopCause::kDriveFault,
       "drive fault (no EMCY code reported)"},
      {"bus error", [](FakeBase* b) { b->io_error = true; }, StopCause::kBaseIoError,
       "base IO error: reading the drives failed (bus error)"},
  };
  for (const Case& c : cases) {
    Rig rig;
    rig.FollowTo(10.0, 0.0);
    rig.Run(2);
    ASSERT_GT(rig.ForwardSpeed(), 0.1) << c.name;
    c.inject(&rig.base);
    rig.Step();
    CommandDone done;
    ASSERT_TRUE(rig.done.TryPop(&done)) << c.name << ": in the same cycle";
    EXPECT_EQ(done.outcome, CommandOutcome::kAbortedSafety) << c.name;
    EXPECT_EQ(done.reason.cause, c.cause) << c.name;
    EXPECT_EQ(DescribeStop(done.reason), c.text) << c.name;
    EXPECT_TRUE(rig.base.quick_stop) << c.name;
    EXPECT_EQ(rig.loop->stops(c.cause), 1u) << c.name;
  }
}

TEST(StopReasonTest, WhatElseHeldInTheSameCycleIsListed) {
  // Laser and link go quiet together: the laser trips its 0.5 s first; the
  // link, silent as long, is past its 0.25 s pause but not its abort.
  Rig rig;
  rig.FollowTo(10.0, 0.0);
  rig.Run(2);
  rig.laser.publishing = false;
  const std::optional<CommandDone> done = rig.RunUntilDone(1.0, /*link_alive=*/false);
  ASSERT_TRUE(done);
  EXPECT_EQ(done->reason.cause, StopCause::kLaserStale);
  EXPECT_EQ(done->reason.also, kStopFlagLinkSilent);
  EXPECT_NEAR(done->reason.link_silent_wall_s, done->reason.value, 1e-9);
  EXPECT_THAT(
      DescribeStop(done->reason),
      MatchesRegex("laser stale: last scan 0\\.5[01]? s ago \\(limit 0\\.5 s\\); also: link silent 0\\.5[01]? s wall"));
}

TEST(StopReasonTest, BlockedSaysWhatIsInTheWayAndHowFar) {
  Rig rig([](ControlConfig* c) { c->blocked_timeout_s = 2.0; });
  rig.FollowTo(5.0, 0.0);
  std::optional<CommandDone> done;
  for (int i = 0; i < 3000 && !done; ++i) {
    rig.laser.SetScene(rig.loop->pose_odom(), 1.5, {});
    rig.Step();
    CommandDone d;
    if (rig.done.TryPop(&d)) done = d;
  }
  ASSERT_TRUE(done);
  EXPECT_EQ(done->outcome, CommandOutcome::kBlocked);
  const StopReason& r = done->reason;
  EXPECT_EQ(r.cause, StopCause::kBlocked);
  EXPECT_DOUBLE_EQ(r.limit, 2.0);
  EXPECT_GT(r.value, 2.0);
  EXPECT_LE(r.value, 2.0 + rig.period() + 1e-9);
  // The wall straight ahead, where the robot stopped: at the margin's edge.
  const double keep = rig.config.robot_radius_m + rig.config.safety_margin_m;
  ASSERT_TRUE(r.obstacle_found);
  EXPECT_NEAR(r.obstacle_x_m, 1.5 - rig.loop->pose_odom().x, 0.02);
  EXPECT_NEAR(r.obstacle_y_m, 0.0, 0.1);
  EXPECT_GE(std::hypot(r.obstacle_x_m, r.obstacle_y_m), keep - 0.01);
  EXPECT_LT(std::hypot(r.obstacle_x_m, r.obstacle_y_m), keep + 0.15);
  EXPECT_LT(r.free_path_m, 0.05);
  EXPECT_DOUBLE_EQ(r.keep_m, keep);
  EXPECT_THAT(DescribeStop(r),
              MatchesRegex("blocked 2\\.0[01]? s \\(limit 2\\.0 s\\): laser return 0\\.[456][0-9]? m "
                           "from the robot's centre at [-+][0-9]+ deg \\(radius \\+ margin 0\\.45 m\\), "
                           "0\\.[0-9]+ m free along the path"));
  EXPECT_EQ(rig.loop->stops(StopCause::kBlocked), 1u);
}

TEST(StopReasonTest, AViewThatNeverSettlesSaysWhatItWaitedFor) {
  // The pan-tilt unit cannot reach the view's pan in time: the view times out
  // in the settle phase with the base still and the unit not in position.
  Rig rig([](ControlConfig* c) { c->view_timeout_s = 2.0; });
  rig.pan_tilt.speed_radps = 0.1;
  rig.ViewAt(0.0, 0.0, 0.0, 1.0, 0.0);
  const std::optional<CommandDone> done = rig.RunUntilDone(5.0);
  ASSERT_TRUE(done);
  EXPECT_EQ(done->outcome, CommandOutcome::kTimedOut);
  EXPECT_EQ(done->reason.cause, StopCause::kViewNotSettled);
  EXPECT_EQ(done->reason.code, kViewBaseStill);
  EXPECT_THAT(DescribeStop(done->reason), HasSubstr("(limit 2.0 s): base still: yes, pan-tilt in position: no"));
}

}  // namespace
}  // namespace avs::onboard::control
