#include "tools/sim/world/diff_drive.h"

#include <cmath>
#include <numbers>

#include "gtest/gtest.h"

namespace avs::sim {
namespace {

constexpr double kDt = 0.01;
constexpr double kDeg = std::numbers::pi / 180.0;

World RoomWorld(double sx, double sy, Vec2 start) {
  WorldSpec spec;
  spec.name = "room";
  spec.rooms = {{"room", RoomCategory::kOffice, {{0, 0}, {sx, 0}, {sx, sy}, {0, sy}}, {}, {}, {}}};
  spec.robot_start = {start, 0};
  return *BuildWorld(spec);
}

// Rooms a = [0,4]×[0,4] and b = [4,8]×[0,4] with a 0.9 m door at (4, 2).
World TwoRoomsWithDoor(bool open) {
  WorldSpec spec;
  spec.name = "two_rooms";
  spec.rooms = {{"a", RoomCategory::kOffice, {{0, 0}, {4, 0}, {4, 4}, {0, 4}}, {}, {}, {}},
                {"b", RoomCategory::kKitchen, {{4, 0}, {8, 0}, {8, 4}, {4, 4}}, {}, {}, {}}};
  spec.doors = {{"d", {"a", "b"}, {4, 2}, 0.9, open}};
  spec.robot_start = {{2, 2}, 0};
  return *BuildWorld(spec);
}

DiffDriveOptions Noiseless() {
  DiffDriveOptions o;
  o.odometry_noise = {0, 0, 0, 0};
  return o;
}

void Drive(DiffDriveRobot& robot, const World& world, double seconds) {
  for (int k = 0, n = static_cast<int>(std::lround(seconds / kDt)); k < n; ++k) robot.Step(world, kDt);
}

TEST(SimIntegrateArcTest, HalfCircle) {
  const Pose2 end = IntegrateArc({{0, 0}, 0}, std::numbers::pi * 2.0, std::numbers::pi);
  EXPECT_NEAR(end.p.x, 0, 1e-12);
  EXPECT_NEAR(end.p.y, 4, 1e-12);
  EXPECT_NEAR(std::fabs(end.yaw_rad), std::numbers::pi, 1e-12);
}

TEST(SimDiffDriveTest, StraightLineFollowsTheWheels) {
  const World world = RoomWorld(20, 20, {2, 10});
  DiffDriveRobot robot(Noiseless(), {{2, 10}, 0}, 1);
  robot.SetWheelVelocityCommand(5, 5);
  Drive(robot, world, 2.0);
  const double r = robot.options().wheel_radius_m;
  // Ramp at 15 rad/s² to 5 rad/s (1/3 s), then cruise: 10 - 5/6 rad.
  EXPECT_NEAR(robot.wheels().left_angle_rad, 10.0 - 5.0 / 6.0, 2e-3);
  EXPECT_DOUBLE_EQ(robot.wheels().left_angle_rad, robot.wheels().right_angle_rad);
  EXPECT_NEAR(robot.X_map_base().p.x, 2 + r * robot.wheels().left_angle_rad, 1e-12);
  EXPECT_NEAR(robot.X_map_base().p.y, 10, 1e-12);
  EXPECT_NEAR(robot.linear_velocity_mps(), 5 * r, 1e-12);
  // Without noise, odometry is the true motion relative to the start.
  EXPECT_NEAR(robot.X_odom_base().p.x, robot.X_map_base().p.x - 2, 1e-12);
  EXPECT_NEAR(robot.distance_travelled_m(), r * robot.wheels().left_angle_rad, 1e-9);
  EXPECT_EQ(robot.collision_count(), 0);
}

TEST(SimDiffDriveTest, TurnsInPlace) {
  const World world = RoomWorld(20, 20, {10, 10});
  DiffDriveRobot robot(Noiseless(), {{10, 10}, 0}, 1);
  robot.SetWheelVelocityCommand(-3, 3);
  Drive(robot, world, 1.0);
  const DiffDriveOptions& o = robot.options();
  const double expected = o.wheel_radius_m * (robot.wheels().right_angle_rad - robot.wheels().left_angle_rad) /
                          o.track_width_m;
  EXPECT_NEAR(robot.X_map_base().yaw_rad, WrapAngle(expected), 1e-9);
  EXPECT_NEAR(robot.angular_velocity_radps(), o.wheel_radius_m * 6 / o.track_width_m, 1e-12);
  EXPECT_NEAR(robot.X_map_base().p.x, 10, 1e-12);
  EXPECT_NEAR(robot.X_map_base().p.y, 10, 1e-12);
}

TEST(SimDiffDriveTest, SpeedAndAccelerationLimits) {
  const World world = RoomWorld(100, 20, {2, 10});
  DiffDriveRobot robot(Noiseless(), {{2, 10}, 0}, 1);
  robot.SetWheelVelocityCommand(100, -100);
  robot.Step(world, kDt);
  EXPECT_NEAR(robot.wheels().left_velocity_radps, 15 * kDt, 1e-12);
  EXPECT_NEAR(robot.wheels().right_velocity_radps, -15 * kDt, 1e-12);
  Drive(robot, world, 2.0);
  EXPECT_DOUBLE_EQ(robot.wheels().left_velocity_radps, 12.0);
  EXPECT_DOUBLE_EQ(robot.wheels().right_velocity_radps, -12.0);
  robot.SetWheelVelocityCommand(NAN, INFINITY);  // garbage commands mean stop
  Drive(robot, world, 2.0);
  EXPECT_EQ(robot.wheels().left_velocity_radps, 0.0);
  EXPECT_EQ(robot.wheels().right_velocity_radps, 0.0);
}

TEST(SimDiffDriveTest, CollisionStopsTheRobotAndCountsOnce) {
  const World world = RoomWorld(10, 4, {2, 2});
  DiffDriveRobot robot(Noiseless(), {{2, 2}, 0}, 1);
  robot.SetWheelVelocityCommand(8, 8);
  bool collided = false;
  for (int k = 0; k < 3000; ++k) collided |= robot.Step(world, kDt).collided;  // 30 s into the wall
  EXPECT_TRUE(collided);
  EXPECT_EQ(robot.collision_count(), 1);
  EXPECT_TRUE(robot.in_contact());
  EXPECT_EQ(robot.wheels().left_velocity_radps, 8.0);  // spinning on the spot: the wheels slip
  const double radius = robot.options().body_radius_m;
  EXPECT_LT(robot.X_map_base().p.x, 10 - radius);
  EXPECT_GT(robot.X_map_base().p.x, 10 - radius - 1e-3);  // stopped at contact
  EXPECT_NEAR(robot.X_map_base().p.y, 2, 1e-12);

  // Back off, then hit the wall again: a second collision.
  robot.SetWheelVelocityCommand(-5, -5);
  Drive(robot, world, 1.0);
  EXPECT_FALSE(robot.in_contact());
  robot.SetWheelVelocityCommand(5, 5);
  Drive(robot, world, 5.0);
  EXPECT_EQ(robot.collision_count(), 2);
}

// Pressed against the wall and still driving on while it turns (an arc into the wall): the
// body stops at the contact but turns as its wheels do, so odometry keeps the body's heading
// (it used to stand still while the wheels turned, and odometry drifted by the whole turn);
// what the wheels drove on is slip, and odometry counts it.
TEST(SimDiffDriveTest, PressedAgainstAWallTheBodyStillTurnsAsItsWheelsDo) {
  const World world = RoomWorld(10, 4, {2, 2});
  DiffDriveRobot robot(Noiseless(), {{2, 2}, 0}, 1);
  robot.SetWheelVelocityCommand(8, 8);
  Drive(robot, world, 30.0);  // into the east wall
  ASSERT_TRUE(robot.in_contact());
  const Pose2 at_wall = robot.X_map_base();
  const double left0 = robot.wheels().left_angle_rad, right0 = robot.wheels().right_angle_rad;
  robot.SetWheelVelocityCommand(3, 5);  // forward and to the left: into the wall, turning
  Drive(robot, world, 1.0);
  const double r = robot.options().wheel_radius_m, b = robot.options().track_width_m;
  const double wheels_turn = r * ((robot.wheels().right_angle_rad - right0) - (robot.wheels().left_angle_rad - left0)) / b;
  EXPECT_GT(wheels_turn, 0.3);
  EXPECT_NEAR(robot.X_map_base().yaw_rad, WrapAngle(at_wall.yaw_rad + wheels_turn), 1e-9);
  EXPECT_NEAR(WrapAngle(robot.X_odom_base().yaw_rad - robot.X_map_base().yaw_rad), 0.0, 1e-9);
  EXPECT_LT(robot.X_map_base().p.x, 10 - robot.options().body_radius_m);
  EXPECT_GT(robot.X_odom_base().p.x - 2.0, robot.X_map_base().p.x - 2.0 + 0.1);  // slip, counted
}

TEST(SimDiffDriveTest, ClosedDoorBlocksMotionOpenDoorLetsThrough) {
  for (bool open : {true, false}) {
    const World world = TwoRoomsWithDoor(open);
    DiffDriveRobot robot(Noiseless(), world.robot_start(), 1);
    robot.SetWheelVelocityCommand(8, 8);
    Drive(robot, world, 6.0);  // 0.78 m/s × 6 s > 3.5 m
    if (open) {
      EXPECT_EQ(world.RoomAt(robot.X_map_base().p), 1) << "through the open door";
      EXPECT_EQ(robot.collision_count(), 0);
    } else {
      EXPECT_EQ(world.RoomAt(robot.X_map_base().p), 0) << "stopped by the closed door";
      EXPECT_NEAR(robot.X_map_base().p.x, 4 - robot.options().body_radius_m, 1e-3);
      EXPECT_EQ(robot.collision_count(), 1);
    }
  }
}

TEST(SimDiffDriveTest, DeskTopStopsTheBodyThoughTheLaserSeesOnlyLegs) {
  WorldSpec spec;
  spec.name = "desk";
  spec.rooms = {{"room", RoomCategory::kOffice, {{0, 0}, {8, 0}, {8, 4}, {0, 4}}, {}, {}, {}}};
  spec.furniture = {{"desk", "room", FurnitureType::kDesk, {5, 2}, {0.8, 1.6, 0.72}, 0.0}};
  spec.robot_start = {{1, 2}, 0};
  const World world = *BuildWorld(spec);
  DiffDriveRobot robot(Noiseless(), world.robot_start(), 1);
  robot.SetWheelVelocityCommand(8, 8);
  const DriveStepResult last = [&] {
    DriveStepResult r;
    for (int k = 0; k < 800; ++k) {
      const DriveStepResult s = robot.Step(world, kDt);
      if (s.collided) r = s;
    }
    return r;
  }();
  EXPECT_EQ(robot.collision_count(), 1);
  EXPECT_NEAR(robot.X_map_base().p.x, 4.6 - robot.options().body_radius_m, 1e-3);
  ASSERT_GE(last.obstacle, 0);
  EXPECT_EQ(world.obstacles().obstacles()[static_cast<size_t>(last.obstacle)].kind, ObstacleKind::kFurniture);
}

TEST(SimDiffDriveTest, TeleportedIntoContactCanOnlyBackAway) {
  const World world = RoomWorld(10, 4, {2, 2});
  DiffDriveRobot robot(Noiseless(), {{9.9, 2}, 0}, 1);  // body overlaps the east wall
  robot.SetWheelVelocityCommand(5, 5);
  Drive(robot, world, 1.0);
  EXPECT_NEAR(robot.X_map_base().p.x, 9.9, 1e-9);
  robot.SetWheelVelocityCommand(-5, -5);
  Drive(robot, world, 2.0);  // the wheels first slow from their slipping +5 rad/s
  EXPECT_LT(robot.X_map_base().p.x, 9.6);
}

TEST(SimDiffDriveTest, OdometryRandomWalkMatchesTheConfiguredModel) {
  // A long straight drive in an open hall; errors per metre of travel.
  const World world = RoomWorld(600, 600, {300, 300});
  DiffDriveOptions options;  // defaults: 2 % of distance, 1° per metre
  DiffDriveRobot robot(options, {{300, 300}, 0}, 2024);
  robot.SetWheelVelocityCommand(10, 10);
  const double r = options.wheel_radius_m;
  std::vector<double> distance_errors, heading_errors;
  double last_odom = 0, last_true = 0, last_yaw = 0;
  int next_metre = 1;
  while (distance_errors.size() < 250) {
    robot.Step(world, kDt);
    const double odom = r * 0.5 * (robot.wheels().left_angle_rad + robot.wheels().right_angle_rad);
    if (odom < next_metre) continue;
    const double yaw = robot.X_map_base().yaw_rad;
    // The segment is 1 m plus at most one step; scale the error to exactly 1 m.
    const double scale = 1.0 / std::sqrt(odom - last_odom);
    distance_errors.push_back(scale * ((robot.distance_travelled_m() - last_true) - (odom - last_odom)));
    heading_errors.push_back(scale * WrapAngle(yaw - last_yaw));  // odometry heading stays 0
    last_odom = odom;
    last_true = robot.distance_travelled_m();
    last_yaw = yaw;
    ++next_metre;
  }
  EXPECT_EQ(robot.collision_count(), 0);
  auto stats = [](const std::vector<double>& v) {
    double s = 0, s2 = 0;
    for (double x : v) s += x, s2 += x * x;
    const double n = static_cast<double>(v.size()), mean = s / n;
    return std::pair{mean, std::sqrt(s2 / n - mean * mean)};
  };
  const auto [d_mean, d_sigma] = stats(distance_errors);
  const auto [h_mean, h_sigma] = stats(heading_errors);
  EXPECT_NEAR(d_sigma, 0.02, 0.15 * 0.02);
  EXPECT_NEAR(h_sigma, 1.0 * kDeg, 0.15 * kDeg);
  EXPECT_NEAR(d_mean, 0.0, 3 * 0.02 / std::sqrt(250.0));
  EXPECT_NEAR(h_mean, 0.0, 3 * kDeg / std::sqrt(250.0));
  // The odometry pose itself drives dead straight: the error is all in the truth.
  EXPECT_NEAR(robot.X_odom_base().yaw_rad, 0.0, 1e-12);
}

TEST(SimDiffDriveTest, SystematicScaleErrorIsDrawnPerRobot) {
  const World world = RoomWorld(20, 20, {2, 10});
  DiffDriveOptions options;
  options.odometry_noise = {0, 0, 0.02, 0};
  double s = 0, s2 = 0;
  const int n = 300;
  for (int seed = 0; seed < n; ++seed) {
    DiffDriveRobot robot(options, {{2, 10}, 0}, static_cast<uint64_t>(seed));
    robot.SetWheelVelocityCommand(10, 10);
    Drive(robot, world, 1.0);
    const double odom = options.wheel_radius_m * robot.wheels().left_angle_rad;
    const double ratio = robot.distance_travelled_m() / odom - 1.0;
    s += ratio;
    s2 += ratio * ratio;
  }
  const double mean = s / n, sigma = std::sqrt(s2 / n - mean * mean);
  EXPECT_NEAR(sigma, 0.02, 0.15 * 0.02);
  EXPECT_NEAR(mean, 0.0, 3 * 0.02 / std::sqrt(n));
}

TEST(SimDiffDriveTest, DeterministicGivenTheSeed) {
  const World world = RoomWorld(20, 20, {10, 10});
  auto drive = [&](uint64_t seed) {
    DiffDriveRobot robot(DiffDriveOptions{}, {{10, 10}, 0}, seed);
    robot.SetWheelVelocityCommand(6, 8);
    Drive(robot, world, 3.0);
    return robot.X_map_base();
  };
  const Pose2 a = drive(5), b = drive(5), c = drive(6);
  EXPECT_EQ(a.p, b.p);
  EXPECT_EQ(a.yaw_rad, b.yaw_rad);
  EXPECT_NE(a.p, c.p);
}

}  // namespace
}  // namespace avs::sim
