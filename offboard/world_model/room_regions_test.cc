#include "offboard/world_model/room_regions.h"

#include <gtest/gtest.h>

#include <cmath>

#include "offboard/mapping/costmap.h"
#include "offboard/mapping/mapper.h"
#include "offboard/views/view_geometry.h"
#include "tools/sim/world/laser.h"
#include "tools/sim/world/world_file.h"

namespace avs::offboard::world_model {
namespace {

using mapping::Vec2;

views::RoomBounds Bounds(const RoomRegion& region) {
  views::RoomBounds b;
  for (const Vec2& v : region.outline) b.polygon.push_back({v.x, v.y});
  return b;
}

bool ProperlyIntersect(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  auto cross = [](Vec2 o, Vec2 p, Vec2 q) { return (p.x - o.x) * (q.y - o.y) - (p.y - o.y) * (q.x - o.x); };
  auto on = [&](Vec2 p, Vec2 q, Vec2 r) {  // r on segment pq, given collinear
    return std::min(p.x, q.x) - 1e-12 <= r.x && r.x <= std::max(p.x, q.x) + 1e-12 &&
           std::min(p.y, q.y) - 1e-12 <= r.y && r.y <= std::max(p.y, q.y) + 1e-12;
  };
  const double d1 = cross(c, d, a), d2 = cross(c, d, b), d3 = cross(a, b, c), d4 = cross(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  return (d1 == 0 && on(c, d, a)) || (d2 == 0 && on(c, d, b)) || (d3 == 0 && on(a, b, c)) ||
         (d4 == 0 && on(a, b, d));
}

// No two non-adjacent edges touch, no vertex repeats.
bool IsSimple(const std::vector<Vec2>& p) {
  const size_t n = p.size();
  if (n < 3) return false;
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      if (j == i + 1 || (i == 0 && j == n - 1)) continue;
      if (ProperlyIntersect(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n])) return false;
    }
  }
  return true;
}

double SignedArea(const std::vector<Vec2>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) a += p[i].x * p[(i + 1) % p.size()].y - p[(i + 1) % p.size()].x * p[i].y;
  return 0.5 * a;
}

// The occupancy grid and place map of a drive through three_rooms on ground-truth
// poses (laser only, no pose correction): the map frame is the world frame.
class ThreeRoomsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto world = sim::LoadWorld("tools/sim/worlds/three_rooms.yaml");
    ASSERT_TRUE(world.ok()) << world.status();
    world_ = std::make_unique<sim::World>(std::move(*world));
    auto grid = mapping::OccupancyGrid::Create({});
    auto map = place_map::PlaceMap::Create({});
    ASSERT_TRUE(grid.ok() && map.ok());
    grid_ = std::make_unique<mapping::OccupancyGrid>(std::move(*grid));
    map_ = std::make_unique<place_map::PlaceMap>(std::move(*map));
  }

  void Step(const mapping::Pose2& pose) {
    sim::LaserOptions options;
    options.range_noise_stddev_m = 0.0;
    sim::LaserSim laser(options, 1);
    const sim::LaserScan scan = laser.Scan(*world_, sim::Pose2{{pose.p.x, pose.p.y}, pose.yaw_rad}, t_);
    mapping::LaserScanSample sample;
    sample.X_base_laser = {{scan.mount.X_base_laser.p.x, scan.mount.X_base_laser.p.y}, scan.mount.X_base_laser.yaw_rad};
    sample.angle_min_rad = scan.angle_min_rad;
    sample.angle_increment_rad = scan.angle_increment_rad;
    sample.angle_max_rad = scan.AngleRad(scan.ranges_m.size() - 1);
    sample.range_min_m = scan.range_min_m;
    sample.range_max_m = scan.range_max_m;
    sample.ranges_m = scan.ranges_m;
    ASSERT_TRUE(mapping::InsertScan(pose, sample.X_base_laser.p, mapping::ScanToPoints(sample, 5.0), grid_.get()).ok());
    auto costmap = mapping::Costmap::Build(*grid_, {});
    ASSERT_TRUE(costmap.ok());
    ASSERT_TRUE(map_->Update(pose, *grid_, *costmap, nullptr).ok());
    t_ += 0.5;
  }

  void Tour(const std::vector<Vec2>& waypoints) {
    for (size_t k = 0; k + 1 < waypoints.size(); ++k) {
      const Vec2 a = waypoints[k], b = waypoints[k + 1];
      const double len = mapping::Norm(b - a), yaw = std::atan2(b.y - a.y, b.x - a.x);
      for (double s = 0; s < len; s += 0.25) Step({a + (s / len) * (b - a), yaw});
    }
    Step({waypoints.back(), 0.0});
  }

  std::unique_ptr<sim::World> world_;
  std::unique_ptr<mapping::OccupancyGrid> grid_;
  std::unique_ptr<place_map::PlaceMap> map_;
  double t_ = 0;
};

TEST_F(ThreeRoomsTest, KitchenAndCorridorRegionsStopAtTheKitchenDoor) {
  Tour({{1.0, 5.0}, {7.5, 5.0}, {7.5, 3.0}, {8.2, 1.5}});
  ASSERT_EQ(map_->rooms().size(), 2u);
  auto regions = RoomRegions::Compute(*grid_, *map_);
  ASSERT_TRUE(regions.ok()) << regions.status();
  ASSERT_EQ(regions->regions().size(), 2u);
  const std::optional<int64_t> corridor = regions->RoomAt({3.0, 5.0}), kitchen = regions->RoomAt({8.0, 2.0});
  ASSERT_TRUE(corridor && kitchen);
  ASSERT_NE(*corridor, *kitchen);
  // The kitchen's interior, including the counter top against the south wall (the laser
  // sees only its front face at y = 0.61) and the cabinet against the west wall.
  for (const Vec2 p : {Vec2{8.0, 2.0}, Vec2{6.5, 1.2}, Vec2{8.5, 3.5}, Vec2{7.0, 3.6}, Vec2{7.0, 0.3},
                       Vec2{6.0, 0.3}, Vec2{5.5, 1.0}, Vec2{4.3, 2.3}}) {
    EXPECT_TRUE(regions->Contains(*kitchen, p)) << p.x << ", " << p.y;
  }
  for (const Vec2 p : {Vec2{3.0, 5.0}, Vec2{7.5, 5.0}, Vec2{7.5, 4.4}, Vec2{10.0, 5.0}, Vec2{1.0, 4.5}}) {
    EXPECT_FALSE(regions->Contains(*kitchen, p)) << p.x << ", " << p.y;
    EXPECT_TRUE(regions->Contains(*corridor, p)) << p.x << ", " << p.y;
  }
  EXPECT_FALSE(regions->RoomAt({7.5, 4.0}).has_value()) << "the door itself is cut";
  // The outlines are simple polygons that agree with the cell sets.
  for (const RoomRegion& region : regions->regions()) {
    ASSERT_TRUE(IsSimple(region.outline)) << "room " << region.room_id;
    EXPECT_GT(SignedArea(region.outline), 0) << "counter-clockwise";
    EXPECT_NEAR(SignedArea(region.outline), region.area_m2, 0.01 * region.area_m2);
    const views::RoomBounds bounds = Bounds(region);
    ASSERT_TRUE(views::ValidateRoomBounds(bounds).ok());
    int samples = 0, disagree = 0;
    for (double x = region.min_m.x + 0.013; x < region.max_m.x; x += 0.1) {
      for (double y = region.min_m.y + 0.017; y < region.max_m.y; y += 0.1) {
        ++samples;
        disagree += bounds.ContainsXY(x, y) != regions->Contains(region.room_id, {x, y});
      }
    }
    EXPECT_GT(samples, 100);
    EXPECT_EQ(disagree, 0) << "room " << region.room_id << ": " << disagree << " of " << samples;
  }
  // Office1 and office2 were seen through their doors, never entered: their space is the
  // placeholders' (hypothesised rooms), not the corridor's.
  for (const Vec2 p : {Vec2{2.5, 8.0}, Vec2{1.0, 7.5}, Vec2{14.0, 5.0}}) {
    EXPECT_FALSE(regions->RoomAt(p).has_value()) << p.x << ", " << p.y;
  }
  const views::RoomBounds kitchen_bounds = Bounds(*regions->Find(*kitchen));
  EXPECT_TRUE(kitchen_bounds.ContainsXY(7.0, 0.3));
  EXPECT_FALSE(kitchen_bounds.ContainsXY(7.5, 5.0));
  // Not much more than the kitchen (5 m x 4 m): walls, their margin, and what the drive saw.
  EXPECT_GT(regions->Find(*kitchen)->area_m2, 12.0);
  EXPECT_LT(regions->Find(*kitchen)->area_m2, 32.0);
}

// An L-shaped room: two 2 m wide arms of 6 m, walls one cell thick, unknown outside.
TEST(RoomRegionsTest, LShapedRoomHasAnLShapedOutline) {
  auto grid = mapping::OccupancyGrid::Create({});
  ASSERT_TRUE(grid.ok());
  auto inside = [](Vec2 p) { return p.x >= 0 && p.y >= 0 && ((p.x < 6 && p.y < 2) || (p.x < 2 && p.y < 6)); };
  for (int y = -2; y < 122; ++y) {
    for (int x = -2; x < 122; ++x) {
      const Vec2 c = grid->CellCenter({x, y});
      if (inside(c)) {
        ASSERT_TRUE(grid->SetProbability({x, y}, 0.1).ok());
        continue;
      }
      bool wall = false;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) wall |= inside(grid->CellCenter({x + dx, y + dy}));
      }
      if (wall) {
        ASSERT_TRUE(grid->SetProbability({x, y}, 0.95).ok());
      }
    }
  }
  auto map = place_map::PlaceMap::Create({});
  ASSERT_TRUE(map.ok());
  auto costmap = mapping::Costmap::Build(*grid, {});
  ASSERT_TRUE(costmap.ok());
  for (double s = 1.0; s <= 5.0; s += 0.25) ASSERT_TRUE(map->Update({{s, 1.0}, 0.0}, *grid, *costmap, nullptr).ok());
  for (double s = 1.0; s <= 5.0; s += 0.25) ASSERT_TRUE(map->Update({{1.0, s}, 1.57}, *grid, *costmap, nullptr).ok());
  ASSERT_EQ(map->rooms().size(), 1u);
  RoomRegionOptions options;
  options.surface_margin_m = 0.5;
  auto regions = RoomRegions::Compute(*grid, *map, options);
  ASSERT_TRUE(regions.ok());
  const RoomRegion& region = regions->regions()[0];
  for (const Vec2 p : {Vec2{5.5, 1.0}, Vec2{1.0, 5.5}, Vec2{0.1, 0.1}, Vec2{1.9, 1.9}, Vec2{-0.3, 3.0}}) {
    EXPECT_TRUE(regions->Contains(region.room_id, p)) << p.x << ", " << p.y;
  }
  const views::RoomBounds bounds = Bounds(region);
  // The notch is outside, though the bounding box holds it.
  for (const Vec2 p : {Vec2{4.0, 4.0}, Vec2{3.0, 3.0}, Vec2{5.0, 2.8}}) {
    EXPECT_FALSE(regions->Contains(region.room_id, p)) << p.x << ", " << p.y;
    EXPECT_FALSE(bounds.ContainsXY(p.x, p.y)) << p.x << ", " << p.y;
    EXPECT_TRUE(p.x > region.min_m.x && p.x < region.max_m.x && p.y > region.min_m.y && p.y < region.max_m.y);
  }
  EXPECT_TRUE(bounds.ContainsXY(5.5, 1.0));
  EXPECT_TRUE(bounds.ContainsXY(1.0, 5.5));
  ASSERT_TRUE(IsSimple(region.outline));
  // Six corners of an L (the margin keeps its shape): 20 m² of floor, a 0.5 m band around it.
  EXPECT_EQ(region.outline.size(), 6u);
  EXPECT_NEAR(region.area_m2, (7.0 * 3.0 + 3.0 * 4.0), 0.5);
  EXPECT_NEAR(SignedArea(region.outline), region.area_m2, 1e-6);
}

TEST(RoomRegionsTest, NoRoomsNoRegionsAndBadOptions) {
  auto grid = mapping::OccupancyGrid::Create({});
  auto map = place_map::PlaceMap::Create({});
  ASSERT_TRUE(grid.ok() && map.ok());
  auto regions = RoomRegions::Compute(*grid, *map);
  ASSERT_TRUE(regions.ok());
  EXPECT_TRUE(regions->regions().empty());
  EXPECT_FALSE(regions->RoomAt({0, 0}).has_value());
  EXPECT_FALSE(regions->RoomAt({std::nan(""), 0}).has_value());
  EXPECT_EQ(regions->Find(1), nullptr);
  RoomRegionOptions bad;
  bad.surface_margin_m = -1;
  EXPECT_EQ(RoomRegions::Compute(*grid, *map, bad).status().code(), absl::StatusCode::kInvalidArgument);
  bad = {};
  bad.seed_search_m = std::nan("");
  EXPECT_FALSE(ValidateRoomRegionOptions(bad).ok());
}

}  // namespace
}  // namespace avs::offboard::world_model
