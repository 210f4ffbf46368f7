#include "offboard/mapping/frontiers.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "offboard/mapping/laser_scan.h"
#include "offboard/mapping/mapper.h"
#include "offboard/mapping/mapping_test_support.h"

namespace avs::offboard::mapping {
namespace {

using testing::CasFloor;
using testing::FromSim;
using testing::ToSim;

constexpr double kR = 0.05;

// A 3 m × 2 m free room (cells [0, 60) × [0, 40)) walled in, except for gaps in
// its right wall (x = 60) over rows [gap_lo, gap_hi); unknown beyond.
OccupancyGrid RoomWithGaps(const std::vector<std::pair<int, int>>& gaps) {
  OccupancyGrid g = *OccupancyGrid::Create(GridOptions{});
  for (int y = -1; y <= 40; ++y) {
    for (int x = -1; x <= 60; ++x) {
      bool wall = x < 0 || y < 0 || x >= 60 || y >= 40;
      for (auto [lo, hi] : gaps) {
        if (x == 60 && y >= lo && y < hi) wall = false;
      }
      EXPECT_TRUE(g.SetProbability({x, y}, wall ? 0.97 : 0.12).ok());
    }
  }
  return g;
}

TEST(FrontiersTest, FindsTheOpeningAndAPlaceToLookThroughIt) {
  // A 1 m opening (rows 10..29) and a 0.15 m crack (rows 34..36).
  OccupancyGrid g = RoomWithGaps({{10, 30}, {34, 37}});
  const Costmap map = *Costmap::Build(g, CostmapOptions{});
  const ReachableCells reach = *ReachableCells::Compute(map, {0.5, 0.5}, PlannerOptions{});
  const std::vector<Frontier> frontiers = *FindFrontiers(g, map, &reach, FrontierOptions{});
  ASSERT_EQ(frontiers.size(), 1u);  // the crack is narrower than min_width_m
  const Frontier& f = frontiers[0];
  // The opening's cells in the wall (x = 60) are free with unknown to their right.
  EXPECT_EQ(f.cell_count, 20);
  EXPECT_NEAR(f.width_m, 1.0, 1e-9);
  EXPECT_NEAR(f.centroid.x, 60.5 * kR, 1e-9);
  EXPECT_NEAR(f.centroid.y, 20.0 * kR, 1e-9);
  ASSERT_TRUE(f.has_approach);
  EXPECT_TRUE(map.Traversable(map.CellAt(f.approach_point)));
  EXPECT_EQ(g.State(g.CellAt(f.approach_point)), CellState::kFree);
  EXPECT_LE(f.approach_point.x, f.centroid.x + 1e-9);  // on the room's side of the opening
  EXPECT_LT(Norm(f.approach_point - f.centroid), 0.5);
  EXPECT_TRUE(reach.Reachable(f.approach_point));

  // Smaller min_width_m keeps the crack too.
  FrontierOptions o;
  o.min_width_m = 0.1;
  EXPECT_EQ(FindFrontiers(g, map, &reach, o)->size(), 2u);
}

TEST(FrontiersTest, ReportsFrontiersTheRobotCannotReach) {
  // The robot is shut in a cupboard: cells [0, 10) × [0, 10) walled off.
  OccupancyGrid g = RoomWithGaps({{10, 30}});
  for (int i = 0; i <= 10; ++i) {
    ASSERT_TRUE(g.SetProbability({10, i}, 0.97).ok());
    ASSERT_TRUE(g.SetProbability({i, 10}, 0.97).ok());
  }
  const Costmap map = *Costmap::Build(g, CostmapOptions{});
  CostmapOptions small;
  small.robot_radius_m = 0.1;
  small.inflation_radius_m = 0.1;
  const Costmap cupboard_map = *Costmap::Build(g, small);
  const ReachableCells reach = *ReachableCells::Compute(cupboard_map, {0.25, 0.25}, PlannerOptions{});
  const std::vector<Frontier> frontiers = *FindFrontiers(g, cupboard_map, &reach, FrontierOptions{});
  ASSERT_EQ(frontiers.size(), 1u);
  EXPECT_FALSE(frontiers[0].has_approach);
  EXPECT_EQ(Norm(frontiers[0].approach_point - frontiers[0].centroid), 0.0);  // the centroid, as documented
  // Without the reachable cells reachability is not asked.
  EXPECT_TRUE((*FindFrontiers(g, map, nullptr, FrontierOptions{}))[0].has_approach);
  // A costmap from another grid revision is refused.
  ASSERT_TRUE(g.SetProbability({30, 30}, 0.97).ok());
  EXPECT_EQ(FindFrontiers(g, map, nullptr, FrontierOptions{}).status().code(), absl::StatusCode::kFailedPrecondition);
}

// RoomWithGaps' 1 m opening (rows 10..29) leads into an alcove `depth` cells deep
// (x = 61 .. 60 + depth) that the laser never saw, walled in one cell thick; with
// `leak`, its far wall has a one-cell gap at row 20 onto the grid's edge.
OccupancyGrid RoomWithAnUnseenAlcove(int depth, bool leak = false) {
  OccupancyGrid g = RoomWithGaps({{10, 30}});
  for (int y = 9; y <= 30; ++y) {
    for (int x = 61; x <= 61 + depth; ++x) {
      const bool inside = y >= 10 && y < 30 && x <= 60 + depth;
      const bool gap = leak && y == 20 && x == 61 + depth;
      if (!inside && !gap) {
        EXPECT_TRUE(g.SetProbability({x, y}, 0.97).ok());
      }
    }
  }
  return g;
}

TEST(FrontiersTest, ASmallUnseenPocketBehindAnOpeningIsNoFrontier) {
  // 12 × 20 cells = 0.6 m² unseen behind the opening: no room fits there.
  {
    const OccupancyGrid g = RoomWithAnUnseenAlcove(12);
    const Costmap map = *Costmap::Build(g, CostmapOptions{});
    EXPECT_THAT(*FindFrontiers(g, map, nullptr, FrontierOptions{}), ::testing::IsEmpty());
    FrontierOptions keep_all;
    keep_all.min_unseen_area_m2 = 0;
    EXPECT_EQ(FindFrontiers(g, map, nullptr, keep_all)->size(), 1u);
    FrontierOptions smaller;
    smaller.min_unseen_area_m2 = 0.5;
    EXPECT_EQ(FindFrontiers(g, map, nullptr, smaller)->size(), 1u) << "0.6 m² is not below 0.5 m²";
  }
  // 30 × 20 cells = 1.5 m²: kept.
  {
    const OccupancyGrid g = RoomWithAnUnseenAlcove(30);
    const Costmap map = *Costmap::Build(g, CostmapOptions{});
    EXPECT_EQ(FindFrontiers(g, map, nullptr, FrontierOptions{})->size(), 1u);
  }
  // The 0.6 m² alcove with a gap in its far wall leaks out of the grid: kept.
  {
    const OccupancyGrid g = RoomWithAnUnseenAlcove(12, /*leak=*/true);
    const Costmap map = *Costmap::Build(g, CostmapOptions{});
    EXPECT_EQ(FindFrontiers(g, map, nullptr, FrontierOptions{})->size(), 1u);
  }
  FrontierOptions bad;
  bad.min_unseen_area_m2 = -1;
  EXPECT_THAT(ValidateFrontierOptions(bad).message(), ::testing::HasSubstr("min_unseen_area_m2"));
}

// Map the corridor only, with true poses: every room seen through its open door
// has a frontier.
TEST(FrontiersTest, OpenDoorsOffTheMappedCorridorAreFrontiers) {
  const sim::World& world = CasFloor();
  OccupancyGrid g = *OccupancyGrid::Create(GridOptions{});
  sim::LaserSim laser(sim::LaserOptions{}, 5);
  for (double x = 1.0; x <= 32.0; x += 0.25) {
    for (double yaw : {0.0, M_PI}) {
      const Pose2 X{{x, 6.0}, yaw};
      const LaserScanSample scan = FromSim(laser.Scan(world, {ToSim(X.p), yaw}, 0.0));
      ASSERT_TRUE(InsertScan(X, scan.X_base_laser.p, ScanToPoints(scan, 4.0), &g).ok());
    }
  }
  const Costmap map = *Costmap::Build(g, CostmapOptions{});
  const ReachableCells reach = *ReachableCells::Compute(map, {1.0, 6.0}, PlannerOptions{});
  const std::vector<Frontier> frontiers = *FindFrontiers(g, map, &reach, FrontierOptions{});
  // Every room off the corridor has a reachable frontier into it.
  const int corridor = world.FindRoom("corridor");
  for (int room = 0; room < static_cast<int>(world.rooms().size()); ++room) {
    if (room == corridor) continue;
    bool found = false;
    for (const Frontier& f : frontiers) {
      found = found || (f.has_approach && world.RoomAt(ToSim(f.centroid)) == room);
    }
    EXPECT_TRUE(found) << world.rooms()[static_cast<size_t>(room)].id;
  }
  for (const Frontier& f : frontiers) {
    EXPECT_GE(f.width_m, FrontierOptions{}.min_width_m);
    if (f.has_approach) {
      EXPECT_TRUE(reach.Reachable(f.approach_point));
    }
  }
}

}  // namespace
}  // namespace avs::offboard::mapping
