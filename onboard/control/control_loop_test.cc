#include "onboard/control/control_loop.h"

#include <gtest/gtest.h>

#include "onboard/control/fake_hardware.h"

namespace avs::onboard::control {
namespace {

struct Rig {
  ControlConfig config;
  FakeBase base;
  FakeLaser laser;
  LinkHealth link;
  common::SpscQueue<ControlCommand> commands{8};
  common::SpscQueue<CommandDone> done{8};
  common::SpscQueue<StatusSample> status{4096};
  std::unique_ptr<ControlLoop> loop;
  double t = 0;

  Rig() {
    config.realtime_priority = 0;
    loop = std::make_unique<ControlLoop>(config, &base, &laser, &link, &commands, &done, &status);
  }
  void Run(double seconds, bool link_alive = true) {
    const double period = 1.0 / config.rate_hz;
    for (int i = 0; i < static_cast<int>(seconds * config.rate_hz); ++i) {
      t += period;
      if (link_alive) link.last_server_message_s = t;
      loop->Step(t);
    }
  }
  void FollowTo(double x, double y, uint64_t id = 1) {
    ControlCommand c;
    c.id = id;
    c.kind = CommandKind::kFollowPath;
    c.waypoint_count = 1;
    c.waypoints_odom[0] = {x, y, 0};
    ASSERT_TRUE(commands.TryPush(c));
  }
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

TEST(ControlLoopTest, SteersAroundAPillarOnTheWayToItsGoal) {
  Rig rig;
  const FakeLaser::Pillar pillar{2.0, 0.05, 0.2};
  rig.FollowTo(4.0, 0.0);
  double closest = 1e9;
  bool succeeded = false;
  for (int i = 0; i < 3000 && !succeeded; ++i) {
    rig.laser.SetScene(rig.loop->pose_odom(), 1e9, {pillar});
    rig.Run(0.01);
    const Pose2& p = rig.loop->pose_odom();
    closest = std::min(closest, std::hypot(p.x - pillar.x, p.y - pillar.y) - pillar.radius);
    CommandDone done;
    while (rig.done.TryPop(&done)) succeeded = done.outcome == CommandOutcome::kSucceeded;
  }
  EXPECT_TRUE(succeeded) << "stuck at " << rig.loop->pose_odom().x << ", " << rig.loop->pose_odom().y;
  EXPECT_GE(closest, rig.config.robot_radius_m + rig.config.safety_margin_m - 0.01);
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
  ASSERT_TRUE(rig.done.TryPop(&second));
  EXPECT_EQ(second.id, 2u);
  EXPECT_EQ(second.outcome, CommandOutcome::kSucceeded);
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

}  // namespace
}  // namespace avs::onboard::control
