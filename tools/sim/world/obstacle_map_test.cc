#include "tools/sim/world/obstacle_map.h"

#include <cmath>
#include <numbers>
#include <random>

#include "gtest/gtest.h"

namespace avs::sim {
namespace {

constexpr HeightBand kLaser = {0.3, 0.3};

// Brute-force references over all obstacles.
double BruteRay(const ObstacleMap& map, Vec2 o, Vec2 d, double max_range, HeightBand band) {
  // Sample-free reference: reuse the map's own single-obstacle logic through a
  // one-obstacle map per obstacle.
  double best = INFINITY;
  for (const Obstacle& ob : map.obstacles()) {
    if (ob.z_min_m > band.z_max_m || ob.z_max_m < band.z_min_m) continue;
    if (ob.kind == ObstacleKind::kDoor && map.door_open(ob.source)) continue;
    ObstacleMap single({ob}, ob.kind == ObstacleKind::kDoor ? ob.source + 1 : 0, {.cell_size_m = 100.0});
    if (ob.kind == ObstacleKind::kDoor) single.SetDoorOpen(ob.source, false);
    if (auto hit = single.CastRay(o, d, max_range, band)) best = std::fmin(best, hit->range_m);
  }
  return best;
}

std::vector<Obstacle> RandomObstacles(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> pos(0.0, 20.0), len(0.05, 3.0), ang(-3.2, 3.2), z(0.0, 1.0);
  std::vector<Obstacle> out;
  for (int i = 0; i < n; ++i) {
    const Vec2 a{pos(rng), pos(rng)};
    const double z0 = z(rng), z1 = z0 + z(rng);
    if (i % 2 == 0) {
      out.push_back(Obstacle::Segment(ObstacleKind::kWall, i, a, a + Rotate({len(rng), 0}, ang(rng)), z0, z1));
    } else {
      out.push_back(Obstacle::Box(ObstacleKind::kFurniture, i, {a, ang(rng)}, len(rng), len(rng), z0, z1));
    }
  }
  return out;
}

TEST(SimObstacleMapTest, RayHitsSegmentAndBoxAtAnalyticRange) {
  ObstacleMap map({Obstacle::Segment(ObstacleKind::kWall, 0, {5, -1}, {5, 1}, 0, 2.5),
                   Obstacle::Box(ObstacleKind::kFurniture, 0, {{0, 3}, std::numbers::pi / 4}, std::sqrt(2.0),
                                 std::sqrt(2.0), 0, 1)},
                  0);
  auto hit = map.CastRay({0, 0}, {1, 0}, 10, kLaser);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range_m, 5, 1e-12);
  // The diamond (square rotated 45°) has its lower corner at (0, 2).
  hit = map.CastRay({0, 0}, {0, 1}, 10, kLaser);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range_m, 2, 1e-9);
  EXPECT_FALSE(map.CastRay({0, 0}, {0, 1}, 1.9, kLaser));
  EXPECT_FALSE(map.CastRay({0, 0}, {-1, 0}, 10, kLaser));
  // A ray above the box's top does not see it.
  EXPECT_FALSE(map.CastRay({0, 0}, {0, 1}, 10, HeightBand::At(1.2)));
  // From inside a box the range is 0.
  hit = map.CastRay({0, 3}, {1, 0}, 10, kLaser);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->range_m, 0);
}

TEST(SimObstacleMapTest, GridRayCastMatchesBruteForce) {
  std::mt19937_64 rng(7);
  ObstacleMap map(RandomObstacles(rng, 200), 0, {.cell_size_m = 0.5});
  std::uniform_real_distribution<double> pos(-2.0, 22.0), ang(-3.2, 3.2), z(0.0, 1.5);
  for (int i = 0; i < 3000; ++i) {
    const Vec2 o{pos(rng), pos(rng)};
    const Vec2 d = Rotate({1, 0}, ang(rng));
    const HeightBand band = HeightBand::At(z(rng));
    const double expected = BruteRay(map, o, d, 8.0, band);
    const auto hit = map.CastRay(o, d, 8.0, band);
    if (std::isinf(expected)) {
      EXPECT_FALSE(hit) << "ray " << i;
    } else {
      ASSERT_TRUE(hit) << "ray " << i;
      EXPECT_NEAR(hit->range_m, expected, 1e-9) << "ray " << i;
    }
  }
}

TEST(SimObstacleMapTest, AxisAlignedRaysAlongCellBoundaries) {
  // Rays exactly on grid lines and parallel to walls must not slip through.
  ObstacleMap map({Obstacle::Segment(ObstacleKind::kWall, 0, {0, 0}, {10, 0}, 0, 2.5),
                   Obstacle::Segment(ObstacleKind::kWall, 1, {10, 0}, {10, 10}, 0, 2.5),
                   Obstacle::Segment(ObstacleKind::kWall, 2, {10, 10}, {0, 10}, 0, 2.5),
                   Obstacle::Segment(ObstacleKind::kWall, 3, {0, 10}, {0, 0}, 0, 2.5)},
                  0);
  for (double y = 0.5; y < 10; y += 0.5) {
    auto hit = map.CastRay({5, y}, {1, 0}, 20, kLaser);
    ASSERT_TRUE(hit) << y;
    EXPECT_NEAR(hit->range_m, 5, 1e-9);
    hit = map.CastRay({y, 5}, {0, -1}, 20, kLaser);
    ASSERT_TRUE(hit) << y;
    EXPECT_NEAR(hit->range_m, 5, 1e-9);
  }
  // Towards a corner.
  auto hit = map.CastRay({5, 5}, Rotate({1, 0}, std::numbers::pi / 4), 20, kLaser);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range_m, 5 * std::sqrt(2.0), 1e-9);
}

TEST(SimObstacleMapTest, DistanceAndCollisionsMatchBruteForce) {
  std::mt19937_64 rng(11);
  ObstacleMap map(RandomObstacles(rng, 120), 0, {.cell_size_m = 0.5});
  std::uniform_real_distribution<double> pos(-1.0, 21.0), r(0.05, 0.6);
  const HeightBand body{0.0, 1.5};
  for (int i = 0; i < 2000; ++i) {
    const Vec2 p{pos(rng), pos(rng)};
    double expected = 3.0;
    for (const Obstacle& o : map.obstacles()) {
      ObstacleMap single({o}, 0, {.cell_size_m = 100.0});
      expected = std::fmin(expected, single.DistanceToNearest(p, body, 3.0));
    }
    EXPECT_NEAR(map.DistanceToNearest(p, body, 3.0), expected, 1e-9);
    const double radius = r(rng);
    EXPECT_EQ(map.CircleCollision(p, radius, body).has_value(), expected < radius);
  }
}

TEST(SimObstacleMapTest, CapsuleCatchesThinWallsBetweenEndpoints) {
  ObstacleMap map({Obstacle::Segment(ObstacleKind::kWall, 0, {1, -1}, {1, 1}, 0, 2.5)}, 0);
  const HeightBand body{0.0, 1.5};
  EXPECT_FALSE(map.CircleCollision({0, 0}, 0.25, body));
  EXPECT_FALSE(map.CircleCollision({2, 0}, 0.25, body));
  EXPECT_TRUE(map.CapsuleCollision({0, 0}, {2, 0}, 0.25, body));
  EXPECT_FALSE(map.CapsuleCollision({0, 0}, {0.7, 0}, 0.25, body));
  EXPECT_TRUE(map.SegmentBlocked({0, 0}, {2, 0}, kLaser));
  EXPECT_FALSE(map.SegmentBlocked({0, 0}, {0.9, 0}, kLaser));
}

TEST(SimObstacleMapTest, DoorLeafOnlyWhileClosed) {
  ObstacleMap map({Obstacle::Segment(ObstacleKind::kDoor, 0, {1, -0.45}, {1, 0.45}, 0, 2.0)}, 1);
  EXPECT_FALSE(map.CastRay({0, 0}, {1, 0}, 5, kLaser));
  map.SetDoorOpen(0, false);
  auto hit = map.CastRay({0, 0}, {1, 0}, 5, kLaser);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range_m, 1, 1e-12);
  EXPECT_TRUE(map.CapsuleCollision({0, 0}, {2, 0}, 0.25, {0, 1.5}));
  map.SetDoorOpen(0, true);
  EXPECT_FALSE(map.CapsuleCollision({0, 0}, {2, 0}, 0.25, {0, 1.5}));
}

TEST(SimObstacleMapTest, EmptyMapAnswersNothing) {
  ObstacleMap map({}, 0);
  EXPECT_FALSE(map.CastRay({0, 0}, {1, 0}, 5, kLaser));
  EXPECT_EQ(map.DistanceToNearest({0, 0}, kLaser, 2.0), 2.0);
  EXPECT_FALSE(map.CircleCollision({0, 0}, 1, kLaser));
}

}  // namespace
}  // namespace avs::sim
