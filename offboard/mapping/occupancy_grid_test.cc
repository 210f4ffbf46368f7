#include "offboard/mapping/occupancy_grid.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "offboard/mapping/cell_traversal.h"
#include "offboard/mapping/distance_transform.h"
#include "offboard/mapping/laser_scan.h"

namespace avs::offboard::mapping {
namespace {

using ::testing::HasSubstr;

OccupancyGrid Grid(const GridOptions& o = {}) { return *OccupancyGrid::Create(o); }

// Centre of cell (x, y) at the default 5 cm resolution.
Vec2 C(int x, int y) { return {(x + 0.5) * 0.05, (y + 0.5) * 0.05}; }

TEST(OccupancyGridTest, LogOddsAccumulateAndClamp) {
  const GridOptions o;
  OccupancyGrid g = Grid(o);
  // One ray from cell (0, 0) ending in cell (4, 0), ten times.
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(g.InsertRays(C(0, 0), {C(4, 0)}, {}).ok());
  EXPECT_NEAR(g.CellProbability({4, 0}), o.max_probability, 1e-6);
  EXPECT_NEAR(g.CellProbability({2, 0}), o.min_probability, 1e-6);
  EXPECT_EQ(g.State({4, 0}), CellState::kOccupied);
  EXPECT_EQ(g.State({2, 0}), CellState::kFree);

  // A single observation moves the log-odds by exactly the sensor model.
  OccupancyGrid h = Grid(o);
  ASSERT_TRUE(h.InsertRays(C(0, 0), {C(4, 0)}, {}).ok());
  EXPECT_NEAR(h.LogOdds({4, 0}), Logit(o.hit_probability), 1e-6);
  EXPECT_NEAR(h.LogOdds({1, 0}), Logit(o.miss_probability), 1e-6);
  EXPECT_EQ(h.State({4, 0}), CellState::kOccupied);  // p = 0.7
  EXPECT_EQ(h.State({1, 0}), CellState::kFree);      // p = 0.4
  // A hit then two misses: l = 0.85 - 0.81 ≈ 0.04, p ≈ 0.51: uncertain.
  ASSERT_TRUE(h.InsertRays(C(0, 0), {C(8, 0)}, {}).ok());
  ASSERT_TRUE(h.InsertRays(C(0, 0), {C(8, 0)}, {}).ok());
  EXPECT_NEAR(h.LogOdds({4, 0}), Logit(0.7) + 2 * Logit(0.4), 1e-5);
  EXPECT_EQ(h.State({4, 0}), CellState::kUnknown);
  EXPECT_TRUE(h.Observed({4, 0}));
}

TEST(OccupancyGridTest, RaysClearTheCellsTheyCrossAndMarkTheirEnd) {
  OccupancyGrid g = Grid();
  const Vec2 origin{0.01, 0.02}, end{0.93, 0.41};
  ASSERT_TRUE(g.InsertRays(origin, {end}, {}).ok());
  const CellIndex e = g.CellAt(end);
  int crossed = 0;
  TraverseCells(g.ToCellUnits(origin), g.ToCellUnits(end), [&](CellIndex c) {
    EXPECT_EQ(g.State(c), c == e ? CellState::kOccupied : CellState::kFree) << c.x << "," << c.y;
    ++crossed;
    return true;
  });
  EXPECT_EQ(crossed, std::abs(e.x) + std::abs(e.y) + 1);  // 4-connected walk
  const OccupancyGrid::Counts n = g.CountStates();
  EXPECT_EQ(n.occupied, 1);
  EXPECT_EQ(n.free, crossed - 1);
  EXPECT_FALSE(g.Observed({0, 5}));          // off the ray
  EXPECT_FALSE(g.Observed({e.x + 1, e.y}));  // beyond the end
}

TEST(OccupancyGridTest, HitsWinOverMissesWithinOneScanAndEachCellUpdatesOnce) {
  const GridOptions o;
  OccupancyGrid g = Grid(o);
  // Ray 1 ends in (5, 0); ray 2 passes through (5, 0) to (10, 0); ray 3 too.
  ASSERT_TRUE(g.InsertRays(C(0, 0), {C(5, 0), C(10, 0), C(12, 0)}, {}).ok());
  EXPECT_NEAR(g.LogOdds({5, 0}), Logit(o.hit_probability), 1e-6);
  // Three rays cross (2, 0): still one miss.
  EXPECT_NEAR(g.LogOdds({2, 0}), Logit(o.miss_probability), 1e-6);
}

TEST(OccupancyGridTest, RaysWithoutReturnClearUpToTheLimitAndMarkNothing) {
  LaserScanSample scan;
  scan.angle_min_rad = 0.0;
  scan.angle_increment_rad = 0.01;
  scan.angle_max_rad = 0.02;
  scan.range_min_m = 0.05;
  scan.range_max_m = 5.6;
  const float inf = std::numeric_limits<float>::infinity();
  scan.ranges_m = {inf, 7.0f, -inf};  // no return, beyond range_max, too close
  ASSERT_TRUE(ValidateScan(scan).ok());
  const ScanPoints points = ScanToPoints(scan, 2.0);
  EXPECT_TRUE(points.hits_base.empty());
  ASSERT_EQ(points.no_return_base.size(), 2u);
  EXPECT_NEAR(Norm(points.no_return_base[0]), 2.0, 1e-9);
  EXPECT_NEAR(Norm(points.no_return_base[1]), 2.0, 1e-9);
  // The clearing limit never exceeds range_max.
  EXPECT_NEAR(Norm(ScanToPoints(scan, 9.0).no_return_base[0]), 5.6, 1e-9);

  OccupancyGrid g = Grid();
  ASSERT_TRUE(g.InsertRays({0.01, 0.01}, points.hits_base, points.no_return_base).ok());
  const OccupancyGrid::Counts n = g.CountStates();
  EXPECT_EQ(n.occupied, 0);
  EXPECT_GE(n.free, 40);  // 2 m of 5 cm cells
  EXPECT_EQ(g.State(g.CellAt({1.99, 0.01})), CellState::kFree);
  EXPECT_FALSE(g.Observed(g.CellAt({2.1, 0.01})));
}

TEST(OccupancyGridTest, GrowsAsTheRobotExploresAndKeepsWhatItKnew) {
  OccupancyGrid g = Grid();
  EXPECT_TRUE(g.bounds().empty());
  ASSERT_TRUE(g.InsertRays({0.0, 0.0}, {{1.0, 0.0}}, {}).ok());
  const CellBox first = g.bounds();
  const float before = g.LogOdds(g.CellAt({1.0, 0.0}));
  ASSERT_TRUE(g.InsertRays({-20.0, -7.0}, {{-25.0, -9.0}}, {}).ok());
  ASSERT_TRUE(g.InsertRays({30.0, 12.0}, {{31.0, 12.0}}, {}).ok());
  EXPECT_LT(g.bounds().min.x, first.min.x);
  EXPECT_GT(g.bounds().max.x, first.max.x);
  EXPECT_TRUE(g.bounds().Contains(g.CellAt({-25.0, -9.0})));
  EXPECT_TRUE(g.bounds().Contains(g.CellAt({31.0, 12.0})));
  EXPECT_EQ(g.LogOdds(g.CellAt({1.0, 0.0})), before);
  EXPECT_EQ(g.State(g.CellAt({1.0, 0.0})), CellState::kOccupied);
  EXPECT_EQ(g.State(g.CellAt({-25.0, -9.0})), CellState::kOccupied);
  EXPECT_EQ(g.State(g.CellAt({30.5, 12.0})), CellState::kFree);
}

TEST(OccupancyGridTest, RefusesToGrowBeyondItsExtentAndChangesNothing) {
  GridOptions o;
  o.max_extent_m = 10.0;
  OccupancyGrid g = Grid(o);
  ASSERT_TRUE(g.InsertRays({0.0, 0.0}, {{4.0, 0.0}}, {}).ok());
  const CellBox bounds = g.bounds();
  const uint64_t revision = g.revision();
  const absl::Status s = g.InsertRays({0.0, 0.0}, {{12.0, 0.0}}, {});
  EXPECT_EQ(s.code(), absl::StatusCode::kOutOfRange);
  EXPECT_THAT(s.message(), HasSubstr("max_extent_m = 10"));
  EXPECT_EQ(g.revision(), revision);
  EXPECT_EQ(g.bounds().min, bounds.min);
  EXPECT_EQ(g.bounds().max, bounds.max);
  EXPECT_FALSE(g.Observed(g.CellAt({6.0, 0.0})));
  // Absurd coordinates fail the same way rather than overflowing.
  EXPECT_EQ(g.InsertRays({0.0, 0.0}, {{1e12, 0.0}}, {}).code(), absl::StatusCode::kOutOfRange);
}

TEST(OccupancyGridTest, RejectsNonFiniteInput) {
  OccupancyGrid g = Grid();
  EXPECT_EQ(g.InsertRays({NAN, 0.0}, {{1.0, 0.0}}, {}).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(g.InsertRays({0.0, 0.0}, {{1.0, INFINITY}}, {}).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(g.InsertRays({0.0, 0.0}, {}, {{NAN, 1.0}}).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(g.SetProbability({0, 0}, NAN).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(g.bounds().empty());
}

TEST(OccupancyGridTest, KeepsTheMeanPositionOfHits) {
  OccupancyGrid g = Grid();
  // Three returns in cell (10, 10) = [0.50, 0.55) × [0.50, 0.55).
  for (const Vec2 p : {Vec2{0.51, 0.541}, Vec2{0.52, 0.542}, Vec2{0.54, 0.543}}) {
    ASSERT_TRUE(g.InsertRays({0.0, 0.0}, {p}, {}).ok());
  }
  const Vec2 mean = g.HitMean({10, 10});
  EXPECT_NEAR(mean.x, (0.51 + 0.52 + 0.54) / 3, 1e-4);
  EXPECT_NEAR(mean.y, 0.542, 1e-4);
  EXPECT_EQ(g.HitMean({3, 3}), g.CellCenter({3, 3}));  // never hit
}

TEST(OccupancyGridTest, LatticeOriginShiftsTheCells) {
  OccupancyGrid g = *OccupancyGrid::Create(GridOptions{}, {0.02, -0.01});
  EXPECT_EQ(g.CellAt({0.02, -0.01}), (CellIndex{0, 0}));
  EXPECT_EQ(g.CellAt({0.0199, -0.01}), (CellIndex{-1, 0}));
  EXPECT_NEAR(g.CellCenter({0, 0}).x, 0.045, 1e-12);
}

TEST(OccupancyGridTest, OptionsAreValidated) {
  GridOptions o;
  o.resolution_m = 0.0;
  EXPECT_THAT(OccupancyGrid::Create(o).status().message(), HasSubstr("resolution_m"));
  o = {};
  o.hit_probability = 0.4;
  EXPECT_THAT(OccupancyGrid::Create(o).status().message(), HasSubstr("hit_probability"));
  o = {};
  o.free_probability = 0.7;
  EXPECT_FALSE(OccupancyGrid::Create(o).ok());
  o = {};
  o.max_extent_m = NAN;
  EXPECT_FALSE(OccupancyGrid::Create(o).ok());
  EXPECT_FALSE(OccupancyGrid::Create(GridOptions{}, {INFINITY, 0}).ok());
}

TEST(DistanceTransformTest, MatchesBruteForceAndFindsTheNearestSource) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const int w = 5 + static_cast<int>(rng() % 40), h = 5 + static_cast<int>(rng() % 40);
    std::vector<uint8_t> source(static_cast<size_t>(w * h));
    for (auto& s : source) s = rng() % 23 == 0;
    std::vector<float> d;
    std::vector<int> nearest;
    DistanceTransform().Compute(w, h, source, 1e9f, &d, &nearest);
    for (int i = 0; i < w * h; ++i) {
      double best = DistanceTransform::kNoSource;
      for (int j = 0; j < w * h; ++j) {
        if (!source[static_cast<size_t>(j)]) continue;
        const double dx = i % w - j % w, dy = i / w - j / w;
        best = std::min(best, dx * dx + dy * dy);
      }
      ASSERT_NEAR(d[static_cast<size_t>(i)], std::min(best, 1e9), 1e-3) << "trial " << trial << " cell " << i;
      const int k = nearest[static_cast<size_t>(i)];
      if (best >= DistanceTransform::kNoSource) {
        EXPECT_EQ(k, -1);
        continue;
      }
      ASSERT_GE(k, 0);
      EXPECT_TRUE(source[static_cast<size_t>(k)]);
      const double dx = i % w - k % w, dy = i / w - k / w;
      EXPECT_NEAR(dx * dx + dy * dy, best, 1e-6);
    }
  }
}

}  // namespace
}  // namespace avs::offboard::mapping
