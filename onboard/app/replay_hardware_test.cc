#include "onboard/app/replay_hardware.h"

#include <gtest/gtest.h>

#include <cmath>

#include "onboard/control/fake_hardware.h"

namespace avs::onboard::app {
namespace {

// A recorded drive: 2 m straight, a quarter turn on the spot, 1 m on, at 20 Hz.
Recording Drive() {
  Recording r;
  double x = 0, y = 0, yaw = 0, t = 0;
  auto add = [&](double v, double w) {
    r.odometry.push_back({t, x, y, yaw, v, w});
    t += 0.05;
  };
  for (int i = 0; i < 100; ++i) {
    add(0.4, 0);
    x += 0.4 * 0.05;
  }
  for (int i = 0; i < 30; ++i) {
    add(0, M_PI / 2 / 1.5);
    yaw += M_PI / 2 / 30;
  }
  for (int i = 0; i < 50; ++i) {
    add(0.4, 0);
    x += 0.4 * 0.05 * std::cos(yaw);
    y += 0.4 * 0.05 * std::sin(yaw);
  }
  add(0, 0);
  r.duration_s = r.odometry.back().t_s;
  return r;
}

TEST(ReplayBaseTest, TheControlLoopsOdometryRetracesTheRecording) {
  const Recording recording = Drive();
  ReplayClock clock;
  ReplayBase base(&recording, &clock, 0.1, 0.45);
  ASSERT_TRUE(base.Configure().ok());
  control::FakeLaser laser;
  control::LinkHealth health;
  common::SpscQueue<control::ControlCommand> commands(4);
  common::SpscQueue<control::CommandDone> done(4);
  common::SpscQueue<control::StatusSample> status(4096);
  control::ControlConfig config;
  config.wheel_radius_m = 0.1;
  config.track_width_m = 0.45;
  control::ControlLoop loop(config, &base, &laser, &health, &commands, &done, &status);
  double now = 100.0;
  for (int i = 0; i < 1000 && !base.finished(); ++i) {
    now += 0.01;
    health.last_server_message_s.store(now);
    loop.Step(now);
  }
  ASSERT_TRUE(base.finished());
  const auto& last = recording.odometry.back();
  EXPECT_NEAR(loop.pose_odom().x, last.x, 0.01);
  EXPECT_NEAR(loop.pose_odom().y, last.y, 0.01);
  EXPECT_NEAR(loop.pose_odom().yaw, last.yaw, 0.01);
  // The clock started at the first Read: the recording took its own duration.
  EXPECT_NEAR(clock.At(now), recording.duration_s, 0.02);
}

TEST(ReplayBaseTest, RejectsARecordingWithoutOdometryAndUnreadableFiles) {
  Recording empty;
  ReplayClock clock;
  EXPECT_FALSE(ReplayBase(&empty, &clock, 0.1, 0.45).Configure().ok());
  absl::StatusOr<Recording> missing = LoadRecording("no/such/recording.mcap");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("no/such/recording.mcap"), std::string::npos);
}

}  // namespace
}  // namespace avs::onboard::app
