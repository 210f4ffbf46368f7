#include "tools/sim/world/laser.h"

#include <cmath>
#include <numbers>

#include "gtest/gtest.h"

namespace avs::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

WorldSpec Rectangle(double sx, double sy) {
  WorldSpec spec;
  spec.name = "box";
  spec.rooms = {{"room", RoomCategory::kOffice, {{0, 0}, {sx, 0}, {sx, sy}, {0, sy}}, {}, {}, {}}};
  spec.robot_start = {{1, 1}, 0};
  return spec;
}

// Distance from p along direction angle a to the boundary of [0,sx]×[0,sy] (p inside).
double AnalyticRange(Vec2 p, double a, double sx, double sy) {
  const double c = std::cos(a), s = std::sin(a);
  double t = INFINITY;
  if (c > 1e-12) t = std::fmin(t, (sx - p.x) / c);
  if (c < -1e-12) t = std::fmin(t, -p.x / c);
  if (s > 1e-12) t = std::fmin(t, (sy - p.y) / s);
  if (s < -1e-12) t = std::fmin(t, -p.y / s);
  return t;
}

TEST(SimLaserTest, HokuyoGeometryByDefault) {
  LaserSim laser(LaserOptions{}, 1);
  EXPECT_EQ(laser.num_rays(), 667);
  EXPECT_NEAR(laser.period_s(), 0.1, 1e-12);
  auto world = BuildWorld(Rectangle(4, 3));
  ASSERT_TRUE(world.ok());
  const LaserScan scan = laser.Scan(*world, world->robot_start(), 12.5);
  EXPECT_EQ(scan.ranges_m.size(), 667u);
  EXPECT_DOUBLE_EQ(scan.stamp_s, 12.5);
  EXPECT_NEAR(scan.angle_min_rad, -333 * 0.36 * kDeg, 1e-12);
  EXPECT_NEAR(scan.AngleRad(666), 333 * 0.36 * kDeg, 1e-12);
  EXPECT_NEAR(scan.angle_increment_rad, 0.36 * kDeg, 1e-15);
  EXPECT_EQ(scan.range_max_m, 5.6);
  EXPECT_NEAR(scan.mount.z_m, 0.30, 1e-12);
}

TEST(SimLaserTest, RangesMatchAnalyticRectangleWithoutNoise) {
  const double sx = 6.0, sy = 4.0;
  auto world = BuildWorld(Rectangle(sx, sy));
  ASSERT_TRUE(world.ok());
  LaserOptions options;
  options.range_noise_stddev_m = 0.0;
  LaserSim laser(options, 1);
  for (const Pose2& X_map_base : {Pose2{{2.0, 1.5}, 0.3}, Pose2{{5.0, 3.0}, -2.5}, Pose2{{0.5, 0.5}, 3.1}}) {
    const LaserScan scan = laser.Scan(*world, X_map_base, 0);
    const Pose2 X_map_laser = X_map_base * options.mount.X_base_laser;
    int finite = 0;
    for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
      const double expected = AnalyticRange(X_map_laser.p, X_map_laser.yaw_rad + scan.AngleRad(i), sx, sy);
      if (expected > options.range_max_m) {
        EXPECT_TRUE(std::isinf(scan.ranges_m[i]) && scan.ranges_m[i] > 0) << "ray " << i;
      } else {
        EXPECT_NEAR(scan.ranges_m[i], expected, 2e-6) << "ray " << i;  // float precision
        ++finite;
      }
    }
    EXPECT_GT(finite, 300);
  }
}

TEST(SimLaserTest, ClosedDoorBlocksOpenDoorLetsThrough) {
  WorldSpec spec;
  spec.name = "door";
  spec.rooms = {{"a", RoomCategory::kOffice, {{0, 0}, {4, 0}, {4, 4}, {0, 4}}, {}, {}, {}},
                {"b", RoomCategory::kOffice, {{4, 0}, {7, 0}, {7, 4}, {4, 4}}, {}, {}, {}}};
  spec.doors = {{"d", {"a", "b"}, {4, 2}, 0.9, true}};
  spec.robot_start = {{1.87, 2}, 0};  // laser 2 m in front of the door
  auto world = BuildWorld(spec);
  ASSERT_TRUE(world.ok()) << world.status();
  LaserOptions options;
  options.range_noise_stddev_m = 0.0;
  LaserSim laser(options, 1);
  const size_t ahead = 333;  // the ray along the laser's x axis
  LaserScan scan = laser.Scan(*world, world->robot_start(), 0);
  EXPECT_NEAR(scan.ranges_m[ahead], 5.0, 1e-5);  // through the door to b's far wall
  world->SetDoorOpen(0, false);
  laser.ScanInto(*world, world->robot_start(), 0.1, &scan);
  EXPECT_NEAR(scan.ranges_m[ahead], 2.0, 1e-5);
}

TEST(SimLaserTest, OutOfRangeIsPlusInfAndTooCloseIsMinusInf) {
  auto world = BuildWorld(Rectangle(30, 3));
  ASSERT_TRUE(world.ok());
  LaserOptions options;
  options.range_noise_stddev_m = 0.0;
  LaserSim laser(options, 1);
  // Facing down a 30 m room: nothing within 5.6 m straight ahead.
  LaserScan scan = laser.Scan(*world, {{1, 1.5}, 0}, 0);
  EXPECT_TRUE(std::isinf(scan.ranges_m[333]) && scan.ranges_m[333] > 0);
  // The laser 1 cm from the wall it faces.
  scan = laser.Scan(*world, {{30 - 0.13 - 0.01, 1.5}, 0}, 0);
  EXPECT_TRUE(std::isinf(scan.ranges_m[333]) && scan.ranges_m[333] < 0);
}

TEST(SimLaserTest, NoiseIsGaussianWithConfiguredSigmaAndSeeded) {
  auto world = BuildWorld(Rectangle(6, 4));
  ASSERT_TRUE(world.ok());
  LaserOptions options;
  options.range_noise_stddev_m = 0.03;
  LaserOptions exact = options;
  exact.range_noise_stddev_m = 0.0;
  LaserSim truth(exact, 0);
  const Pose2 pose{{3, 2}, 0.2};
  const LaserScan reference = truth.Scan(*world, pose, 0);
  LaserSim laser(options, 42);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int k = 0; k < 30; ++k) {
    const LaserScan scan = laser.Scan(*world, pose, 0.1 * k);
    for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
      const double e = static_cast<double>(scan.ranges_m[i]) - reference.ranges_m[i];
      sum += e;
      sum2 += e * e;
      ++n;
    }
  }
  const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.002);
  EXPECT_NEAR(sigma, 0.03, 0.0015);

  LaserSim a(options, 7), b(options, 7), c(options, 8);
  const LaserScan sa = a.Scan(*world, pose, 0), sb = b.Scan(*world, pose, 0), sc = c.Scan(*world, pose, 0);
  EXPECT_EQ(sa.ranges_m, sb.ranges_m);
  EXPECT_NE(sa.ranges_m, sc.ranges_m);
}

}  // namespace
}  // namespace avs::sim
