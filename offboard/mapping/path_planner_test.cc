#include "offboard/mapping/path_planner.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "offboard/mapping/cell_traversal.h"
#include "offboard/mapping/costmap.h"
#include "offboard/mapping/mapping_test_support.h"

namespace avs::offboard::mapping {
namespace {

using testing::CasFloor;
using ::testing::HasSubstr;
using testing::ToSim;

constexpr double kR = 0.05;

// A grid from a picture: '#' occupied, '.' free, ' ' unknown; row 0 is the top
// (largest y); cell (x, y) of the picture is grid cell (x, rows - 1 - y).
OccupancyGrid FromPicture(const std::vector<std::string>& rows) {
  OccupancyGrid g = *OccupancyGrid::Create(GridOptions{});
  const int h = static_cast<int>(rows.size());
  for (int r = 0; r < h; ++r) {
    for (int x = 0; x < static_cast<int>(rows[static_cast<size_t>(r)].size()); ++x) {
      const char c = rows[static_cast<size_t>(r)][static_cast<size_t>(x)];
      const CellIndex cell{x, h - 1 - r};
      if (c == '#') {
        EXPECT_TRUE(g.SetProbability(cell, 0.97).ok());
      } else if (c == '.') {
        EXPECT_TRUE(g.SetProbability(cell, 0.12).ok());
      }
    }
  }
  return g;
}

// A free rectangle [0, w) × [0, h) cells inside a one-cell wall, with optional
// extra walls: cells listed as occupied.
OccupancyGrid Room(int w, int h, const std::vector<CellIndex>& extra_walls = {}) {
  OccupancyGrid g = *OccupancyGrid::Create(GridOptions{});
  for (int y = -1; y <= h; ++y) {
    for (int x = -1; x <= w; ++x) {
      const bool wall = x < 0 || y < 0 || x >= w || y >= h;
      EXPECT_TRUE(g.SetProbability({x, y}, wall ? 0.97 : 0.12).ok());
    }
  }
  for (CellIndex c : extra_walls) EXPECT_TRUE(g.SetProbability(c, 0.97).ok());
  return g;
}

Vec2 At(int x, int y) { return {(x + 0.5) * kR, (y + 0.5) * kR}; }

// Every leg of `path` crosses only traversable cells.
void ExpectLegsTraversable(const Costmap& map, const Path& path) {
  for (size_t i = 1; i < path.waypoints.size(); ++i) {
    const Vec2 a = path.waypoints[i - 1], b = path.waypoints[i];
    TraverseCells((1.0 / kR) * a, (1.0 / kR) * b, [&](CellIndex c) {
      EXPECT_TRUE(map.Traversable(c)) << "leg " << i << " crosses lethal cell " << c.x << "," << c.y;
      return true;
    });
  }
}

TEST(CostmapTest, InflatesByTheRobotRadiusWithARamp) {
  const OccupancyGrid g = Room(60, 40);
  CostmapOptions o;  // radius 0.25, ramp to 0.6, max penalty 3
  const Costmap map = *Costmap::Build(g, o);
  EXPECT_FALSE(map.Traversable({-1, 10}));  // the wall
  EXPECT_FALSE(map.Traversable({3, 20}));   // 0.20 m from the wall's centre line
  EXPECT_TRUE(map.Traversable({5, 20}));    // 0.30 m
  // Factor at clearance d: 1 + 3·((0.6 − d)/0.35)².
  const double d = map.ClearanceM({5, 20});
  EXPECT_NEAR(d, 0.30, 1e-6);
  EXPECT_NEAR(map.Factor({5, 20}), 1.0 + 3.0 * std::pow((0.6 - d) / 0.35, 2), 1e-5);
  EXPECT_FLOAT_EQ(map.Factor({30, 20}), 1.0f);  // 1.55 m from every wall
  EXPECT_GT(map.Factor({6, 20}), map.Factor({8, 20}));
  EXPECT_FALSE(map.Traversable({500, 500}));  // outside the grid

  // Unknown cells: untraversable by default, traversable with a penalty if asked.
  OccupancyGrid open = Room(60, 40);
  open.SetUnknown({30, 20});
  EXPECT_FALSE(Costmap::Build(open, o)->Traversable({30, 20}));
  o.unknown_traversable = true;
  o.unknown_penalty = 2.0;
  EXPECT_FLOAT_EQ(Costmap::Build(open, o)->Factor({30, 20}), 3.0f);

  o = {};
  o.inflation_radius_m = 0.1;  // below the robot radius
  EXPECT_THAT(Costmap::Build(g, o).status().message(), HasSubstr("inflation_radius_m"));
}

// The same derived maps (states, factors, clearances), cell by cell.
void ExpectSameCostmap(const Costmap& a, const Costmap& b) {
  ASSERT_EQ(a.bounds().min, b.bounds().min);
  ASSERT_EQ(a.bounds().max, b.bounds().max);
  EXPECT_EQ(a.states(), b.states());
  EXPECT_EQ(a.factors(), b.factors());
  for (int y = a.bounds().min.y; y < a.bounds().max.y; ++y) {
    for (int x = a.bounds().min.x; x < a.bounds().max.x; ++x) ASSERT_EQ(a.ClearanceM({x, y}), b.ClearanceM({x, y}));
  }
}

TEST(CostmapTest, ReusingThePreviousCostmapGivesTheCostmapBuiltFromScratch) {
  OccupancyGrid g = Room(30, 20, {{10, 5}, {10, 6}, {10, 7}});
  const Costmap first = *Costmap::Build(g, CostmapOptions{});
  // Evidence that changes log-odds but no state: a free cell freer, a wall cell surer.
  ASSERT_TRUE(g.SetProbability({3, 3}, 0.13).ok());
  ASSERT_TRUE(g.SetProbability({10, 6}, 0.96).ok());
  ASSERT_NE(g.revision(), first.grid_revision());
  const Costmap reused = *Costmap::Build(g, CostmapOptions{}, &first);
  ExpectSameCostmap(reused, *Costmap::Build(g, CostmapOptions{}));
  EXPECT_EQ(reused.grid_revision(), g.revision());
  // A state that changed (a new obstacle) is not taken from the previous costmap.
  ASSERT_TRUE(g.SetProbability({20, 10}, 0.97).ok());
  const Costmap changed = *Costmap::Build(g, CostmapOptions{}, &reused);
  ExpectSameCostmap(changed, *Costmap::Build(g, CostmapOptions{}));
  EXPECT_FALSE(changed.Traversable({20, 10}));
  EXPECT_TRUE(reused.Traversable({20, 10}));
  // Nor are other options' maps, nor another extent's.
  CostmapOptions wide;
  wide.robot_radius_m = 0.4;
  wide.inflation_radius_m = 0.8;
  ExpectSameCostmap(*Costmap::Build(g, wide, &changed), *Costmap::Build(g, wide));
  ASSERT_TRUE(g.SetProbability({200, 10}, 0.12).ok());  // grows the grid
  ExpectSameCostmap(*Costmap::Build(g, CostmapOptions{}, &changed), *Costmap::Build(g, CostmapOptions{}));
}

// Extra obstacles (a table top the laser does not see) are inflated as walls are and
// lethal, while the states stay the grid's; a previous costmap with other extras is not
// reused; extras outside the grid are left out.
TEST(CostmapTest, ExtraObstaclesAreInflatedLikeOccupiedCellsButLeaveTheStates) {
  const OccupancyGrid g = Room(60, 40);
  const OccupancyGrid walled = Room(60, 40, {{30, 20}, {31, 20}});
  const std::vector<CellIndex> table = {{30, 20}, {31, 20}, {31, 20}, {500, 500}};
  const Costmap plain = *Costmap::Build(g, CostmapOptions{});
  const Costmap with = *Costmap::Build(g, CostmapOptions{}, nullptr, table);
  EXPECT_EQ(with.states(), plain.states());
  EXPECT_EQ(with.State({30, 20}), CellState::kFree);
  EXPECT_EQ(with.extra_obstacles(), (std::vector<int>{with.Index({30, 20}), with.Index({31, 20})}));
  EXPECT_TRUE(plain.Traversable({30, 20}));
  EXPECT_FALSE(with.Traversable({30, 20}));
  EXPECT_FALSE(with.Traversable({30, 24}));  // 0.2 m from it
  EXPECT_TRUE(with.Traversable({30, 26}));   // 0.3 m
  // The same factors and clearances as with those cells occupied in the grid.
  const Costmap occupied = *Costmap::Build(walled, CostmapOptions{});
  EXPECT_EQ(with.factors(), occupied.factors());
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 60; ++x) ASSERT_EQ(with.ClearanceM({x, y}), occupied.ClearanceM({x, y})) << x << "," << y;
  }
  // Reuse: only with the same extras.
  ExpectSameCostmap(*Costmap::Build(g, CostmapOptions{}, &plain, table), with);
  EXPECT_EQ(Costmap::Build(g, CostmapOptions{}, &plain, table)->extra_obstacles(), with.extra_obstacles());
  ExpectSameCostmap(*Costmap::Build(g, CostmapOptions{}, &with), plain);
  EXPECT_TRUE(Costmap::Build(g, CostmapOptions{}, &with)->Traversable({30, 20}));
}

TEST(PathPlannerTest, StraightLineInOpenSpaceCostsLengthOverSpeed) {
  const OccupancyGrid g = Room(80, 40);
  const Costmap map = *Costmap::Build(g, CostmapOptions{});
  PlannerOptions o;
  absl::StatusOr<Path> path = PlanPath(map, At(15, 20), std::nullopt, At(65, 20), o);
  ASSERT_TRUE(path.ok()) << path.status();
  ASSERT_EQ(path->waypoints.size(), 2u);
  EXPECT_NEAR(path->length_m, 2.5, 1e-9);
  EXPECT_NEAR(path->turning_rad, 0.0, 1e-12);
  EXPECT_NEAR(path->time_s, 2.5 / o.max_speed_mps, 1e-9);
  EXPECT_NEAR(path->search_cost_s, 2.5 / o.max_speed_mps, 1e-6);  // penalty-free cells
  EXPECT_EQ(path->cells.front(), (CellIndex{15, 20}));
  EXPECT_EQ(path->cells.back(), (CellIndex{65, 20}));
  // Facing the other way first costs a half turn.
  path = PlanPath(map, At(15, 20), M_PI, At(65, 20), o);
  ASSERT_TRUE(path.ok());
  EXPECT_NEAR(path->turning_rad, M_PI, 1e-9);
  EXPECT_NEAR(path->time_s, 2.5 / o.max_speed_mps + M_PI / o.max_turn_rate_radps, 1e-9);
}

TEST(PathPlannerTest, GoesAroundAWallAndKeepsClearOfIt) {
  // A wall from the bottom up to y = 30 at x = 40, in an 80 × 40 room.
  std::vector<CellIndex> wall;
  for (int y = 0; y < 30; ++y) wall.push_back({40, y});
  const OccupancyGrid g = Room(80, 40, wall);
  const Costmap map = *Costmap::Build(g, CostmapOptions{});
  const absl::StatusOr<Path> path = PlanPath(map, At(20, 10), 0.0, At(60, 10), PlannerOptions{});
  ASSERT_TRUE(path.ok()) << path.status();
  EXPECT_GE(path->waypoints.size(), 3u);
  ExpectLegsTraversable(map, *path);
  for (CellIndex c : path->cells) EXPECT_TRUE(map.Traversable(c));
  // Over the wall's end, not through it: some waypoint a robot radius above the
  // centre of the wall's top cell (29).
  double top = 0.0;
  for (const Vec2& w : path->waypoints) top = std::max(top, w.y);
  EXPECT_GE(top, 29.5 * kR + 0.25 - 1e-9);
  // Longer than the straight line, shorter than a detour along the room's walls.
  EXPECT_GT(path->length_m, 2.0);
  EXPECT_LT(path->length_m, 1.5 * (2 * std::hypot(1.0, 1.15)));
  EXPECT_NEAR(path->time_s, path->length_m / 0.5 + path->turning_rad / 1.0, 1e-9);
  EXPECT_GT(path->turning_rad, 0.5);
}

TEST(CostmapTest, TheBandTheRobotKeepsClearCostsNarrowPenaltyMore) {
  const OccupancyGrid g = Room(60, 40);
  CostmapOptions o;
  o.keep_clear_m = 0.35;  // radius 0.25 + a 0.1 m margin
  const Costmap map = *Costmap::Build(g, o);
  const Costmap plain = *Costmap::Build(g, CostmapOptions{});
  // 0.30 m from the wall: inside the band, traversable, 20 more than without it.
  EXPECT_TRUE(map.Traversable({5, 20}));
  EXPECT_NEAR(map.Factor({5, 20}), plain.Factor({5, 20}) + 20.0, 1e-4);
  EXPECT_FLOAT_EQ(map.Factor({7, 20}), plain.Factor({7, 20}));  // 0.40 m: beyond it
  EXPECT_FALSE(map.Traversable({3, 20}));                        // lethal stays lethal

  o.keep_clear_m = 0.2;  // inside the lethal radius
  EXPECT_THAT(Costmap::Build(g, o).status().message(), HasSubstr("keep_clear_m"));
  o.keep_clear_m = 0.7;  // beyond the inflation radius: the clearance is not known there
  EXPECT_THAT(Costmap::Build(g, o).status().message(), HasSubstr("keep_clear_m"));
}

// The row (y cell) at which `path` crosses column x = 40.
double CrossingY(const Path& path) {
  for (const CellIndex& c : path.cells) {
    if (c.x == 40) return c.y;
  }
  return -1;
}

TEST(PathPlannerTest, AGapNarrowerThanTheRobotPassesIsTakenOnlyWithoutAWayAround) {
  // An 80 × 70 room split at x = 40 by a wall with two openings: 0.6 m at y = 4..15 (the
  // robot's centre would be 0.33 m from either side, inside a 0.35 m keep-clear band) on the
  // straight line from start to goal, and 1 m at y = 50..69, a 3.5 m detour away.
  std::vector<CellIndex> wall;
  for (int y = 0; y < 50; ++y) {
    if (y < 4 || y > 15) wall.push_back({40, y});
  }
  CostmapOptions band;
  band.keep_clear_m = 0.35;
  const PlannerOptions po;
  const OccupancyGrid two = Room(80, 70, wall);
  const absl::StatusOr<Path> plain = PlanPath(*Costmap::Build(two, CostmapOptions{}), At(10, 10), 0.0, At(70, 10), po);
  ASSERT_TRUE(plain.ok()) << plain.status();
  EXPECT_LE(CrossingY(*plain), 15);  // through the narrow gap
  const absl::StatusOr<Path> around = PlanPath(*Costmap::Build(two, band), At(10, 10), 0.0, At(70, 10), po);
  ASSERT_TRUE(around.ok()) << around.status();
  EXPECT_GE(CrossingY(*around), 50);  // through the wide one

  // With the wide opening walled up, the narrow gap is the way.
  for (int y = 50; y < 70; ++y) wall.push_back({40, y});
  const absl::StatusOr<Path> only =
      PlanPath(*Costmap::Build(Room(80, 70, wall), band), At(10, 10), 0.0, At(70, 10), po);
  ASSERT_TRUE(only.ok()) << only.status();
  EXPECT_GE(CrossingY(*only), 4);
  EXPECT_LE(CrossingY(*only), 15);
}

TEST(PathPlannerTest, SaysWhyItCannotPlan) {
  // Two rooms, the right one closed off.
  std::vector<CellIndex> wall;
  for (int y = 0; y < 40; ++y) wall.push_back({40, y});
  const OccupancyGrid g = Room(80, 40, wall);
  const Costmap map = *Costmap::Build(g, CostmapOptions{});
  const PlannerOptions o;
  absl::StatusOr<Path> p = PlanPath(map, At(20, 20), std::nullopt, At(60, 20), o);
  EXPECT_EQ(p.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(p.status().message(), HasSubstr("no path"));
  p = PlanPath(map, At(40, 20), std::nullopt, At(20, 20), o);
  EXPECT_EQ(p.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(p.status().message(), HasSubstr("start (2.025, 1.025) is inside an obstacle"));
  p = PlanPath(map, At(20, 20), std::nullopt, At(40, 20), o);
  EXPECT_THAT(p.status().message(), HasSubstr("goal (2.025, 1.025) is inside an obstacle"));
  p = PlanPath(map, At(20, 20), std::nullopt, {50.0, 1.0}, o);
  EXPECT_EQ(p.status().code(), absl::StatusCode::kOutOfRange);
  p = PlanPath(map, {NAN, 1.0}, std::nullopt, At(20, 20), o);
  EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  p = PlanPath(map, At(20, 20), INFINITY, At(25, 20), o);
  EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  // Within the robot radius of the wall: the start is moved out, the goal is not.
  p = PlanPath(map, At(37, 20), std::nullopt, At(20, 20), o);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_TRUE(map.Traversable(map.CellAt(p->waypoints.front())));
  p = PlanPath(map, At(20, 20), std::nullopt, At(37, 20), o);
  EXPECT_EQ(p.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(p.status().message(), HasSubstr("within the robot radius"));
  PlannerOptions lenient = o;
  lenient.goal_tolerance_m = 0.3;
  EXPECT_TRUE(PlanPath(map, At(20, 20), std::nullopt, At(37, 20), lenient).ok());
  PlannerOptions bad = o;
  bad.max_speed_mps = 0.0;
  EXPECT_THAT(PlanPath(map, At(20, 20), std::nullopt, At(25, 20), bad).status().message(), HasSubstr("max_speed_mps"));
}

TEST(PathPlannerTest, UnknownSpaceIsAnOptionWithAPenalty) {
  // Two free areas joined only through unknown cells.
  std::vector<std::string> picture(30, std::string(80, '.'));
  for (std::string& row : picture) {
    row.front() = row.back() = '#';
    for (int x = 35; x < 45; ++x) row[static_cast<size_t>(x)] = ' ';
  }
  picture.front() = picture.back() = std::string(80, '#');
  const OccupancyGrid g = FromPicture(picture);
  CostmapOptions co;
  EXPECT_EQ(PlanPath(*Costmap::Build(g, co), At(15, 15), std::nullopt, At(65, 15), PlannerOptions{}).status().code(),
            absl::StatusCode::kNotFound);
  co.unknown_traversable = true;
  co.unknown_penalty = 1.0;
  const Costmap map = *Costmap::Build(g, co);
  const absl::StatusOr<Path> p = PlanPath(map, At(15, 15), std::nullopt, At(65, 15), PlannerOptions{});
  ASSERT_TRUE(p.ok()) << p.status();
  // 2.5 m, of which 0.5 m through unknown at twice the time.
  EXPECT_NEAR(p->search_cost_s, (2.0 + 2 * 0.5) / 0.5, 0.05);
  EXPECT_NEAR(p->time_s, 2.5 / 0.5, 1e-6);
}

TEST(TravelCostMapTest, AgreesWithAStarAndGivesPathsToManyGoals) {
  std::vector<CellIndex> wall;
  for (int y = 0; y < 30; ++y) wall.push_back({40, y});
  for (int x = 10; x < 30; ++x) wall.push_back({x, 25});
  const OccupancyGrid g = Room(80, 40, wall);
  const Costmap map = *Costmap::Build(g, CostmapOptions{});
  const PlannerOptions o;
  const TravelCostMap costs = *TravelCostMap::Compute(map, At(20, 10), 0.0, o);
  for (const Vec2 goal : {At(60, 10), At(20, 35), At(75, 35), At(6, 6), At(45, 8)}) {
    const absl::StatusOr<Path> a_star = PlanPath(map, At(20, 10), 0.0, goal, o);
    ASSERT_TRUE(a_star.ok()) << a_star.status();
    EXPECT_NEAR(costs.CostS(goal), a_star->search_cost_s, 1e-6) << ToString(goal);
    const absl::StatusOr<Path> from_map = costs.PathTo(goal);
    ASSERT_TRUE(from_map.ok());
    EXPECT_NEAR(from_map->search_cost_s, a_star->search_cost_s, 1e-6);
    EXPECT_NEAR(from_map->time_s, a_star->time_s, 0.05 * a_star->time_s);
    ExpectLegsTraversable(map, *from_map);
  }
  EXPECT_FALSE(costs.Reachable({40, 10}));  // the wall
  EXPECT_EQ(costs.CostS(Vec2{100.0, 100.0}), std::numeric_limits<double>::infinity());
  EXPECT_EQ(costs.PathTo(At(40, 10)).status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(costs.CostS(At(20, 10)), 0.0);
  // A cost limit stops the search early.
  const TravelCostMap near = *TravelCostMap::Compute(map, At(20, 10), 0.0, o, 2.0);
  EXPECT_LT(near.reached_cells(), costs.reached_cells());
  EXPECT_EQ(near.CostS(At(75, 35)), std::numeric_limits<double>::infinity());
  EXPECT_NEAR(near.CostS(At(25, 10)), costs.CostS(At(25, 10)), 1e-9);
}

// ReachableCells answers what TravelCostMap::Reachable answers, cell for cell: on the
// mapped paper floor, and on a scatter of single-cell obstacles with no inflation,
// where free cells often touch only diagonally past an obstacle's corner (a move the
// searches do not make).
TEST(ReachableCellsTest, AreTheCellsTheTravelCostMapReaches) {
  auto expect_same = [](const Costmap& map, Vec2 start, const std::string& what, bool some_out_of_reach) {
    const PlannerOptions o;
    const TravelCostMap costs = *TravelCostMap::Compute(map, start, std::nullopt, o);
    const absl::StatusOr<ReachableCells> reach = ReachableCells::Compute(map, start, o);
    ASSERT_TRUE(reach.ok()) << reach.status();
    EXPECT_EQ(reach->reached_cells(), costs.reached_cells()) << what;
    int traversable = 0, differ = 0;
    const CellBox box = map.bounds();
    for (int y = box.min.y; y < box.max.y; ++y) {
      for (int x = box.min.x; x < box.max.x; ++x) {
        traversable += map.Traversable({x, y}) ? 1 : 0;
        differ += reach->Reachable(CellIndex{x, y}) != costs.Reachable({x, y}) ? 1 : 0;
      }
    }
    EXPECT_EQ(differ, 0) << what;
    if (some_out_of_reach) {
      EXPECT_LT(reach->reached_cells(), traversable) << what;
    }
    EXPECT_FALSE(reach->Reachable(CellIndex{box.max.x + 3, box.min.y}));
  };
  const OccupancyGrid floor = testing::RasterizeWorld(CasFloor(), GridOptions{});
  expect_same(*Costmap::Build(floor, CostmapOptions{}), {1.0, 6.0}, "cas_floor", false);  // every door open

  std::vector<CellIndex> scatter;
  std::mt19937 rng(7);
  std::bernoulli_distribution blocked(0.3);
  for (int y = 0; y < 60; ++y) {
    for (int x = 0; x < 60; ++x) {
      if ((x > 2 || y > 2) && blocked(rng)) scatter.push_back({x, y});
    }
  }
  CostmapOptions bare;
  bare.robot_radius_m = 0.0;
  bare.inflation_radius_m = 0.0;
  const OccupancyGrid room = Room(60, 60, scatter);
  const Costmap map = *Costmap::Build(room, bare);
  int diagonal_only = 0;  // free cells whose only free neighbours across a corner are diagonal
  for (int y = 1; y < 59; ++y) {
    for (int x = 1; x < 59; ++x) {
      for (int dx : {-1, 1}) {
        for (int dy : {-1, 1}) {
          diagonal_only += map.Traversable({x, y}) && map.Traversable({x + dx, y + dy}) &&
                           !map.Traversable({x + dx, y}) && !map.Traversable({x, y + dy});
        }
      }
    }
  }
  ASSERT_GT(diagonal_only, 50) << "the scatter must test the corner rule";
  expect_same(map, At(1, 1), "scatter", true);

  // The start as the searches resolve it.
  EXPECT_EQ(ReachableCells::Compute(map, {100.0, 100.0}, PlannerOptions{}).status().code(),
            absl::StatusCode::kOutOfRange);
  EXPECT_EQ(ReachableCells::Compute(map, At(-1, 5), PlannerOptions{}).status().code(),
            absl::StatusCode::kFailedPrecondition);  // inside the wall
  PlannerOptions bad;
  bad.max_speed_mps = 0;
  EXPECT_EQ(ReachableCells::Compute(map, At(1, 1), bad).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(PathPlannerTest, CrossesCasFloorWithoutTouchingAnything) {
  const sim::World& world = CasFloor();
  const OccupancyGrid g = testing::RasterizeWorld(world, GridOptions{});
  const Costmap map = *Costmap::Build(g, CostmapOptions{});
  // From the corridor's west end to the kitchen's far corner, and into an office.
  for (const Vec2 goal : {Vec2{31.3, 10.7}, Vec2{21.6, 2.4}, Vec2{1.8, 9.8}}) {
    const absl::StatusOr<Path> path = PlanPath(map, {1.0, 6.0}, 0.0, goal, PlannerOptions{});
    ASSERT_TRUE(path.ok()) << path.status();
    for (size_t i = 1; i < path->waypoints.size(); ++i) {
      // The body (radius 0.25 m) stays clear of the real geometry, up to the grid.
      EXPECT_FALSE(world.obstacles().CapsuleCollision(ToSim(path->waypoints[i - 1]), ToSim(path->waypoints[i]),
                                                      0.25 - 0.05, {0.0, 1.5}))
          << "leg " << i << " to " << ToString(goal);
    }
    EXPECT_GE(path->length_m, Norm(goal - Vec2{1.0, 6.0}));
    EXPECT_NEAR(path->time_s, path->length_m / 0.5 + path->turning_rad / 1.0, 1e-9);
  }
}

}  // namespace
}  // namespace avs::offboard::mapping
