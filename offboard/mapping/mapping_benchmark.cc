// Timings of the mapping core on the paper's floor (cas_floor): inserting a
// scan into the grid, matching a scan (µs per scan), the whole mapper per scan,
// building the costmap, A* across the floor, a Dijkstra cost map and the
// reachable cells (ms), and finding frontiers. Run from the repo root: build/bin/mapping_benchmark
#include <cmath>
#include <random>
#include <vector>

#include "benchmark/benchmark.h"
#include "offboard/mapping/costmap.h"
#include "offboard/mapping/frontiers.h"
#include "offboard/mapping/mapper.h"
#include "offboard/mapping/mapping_test_support.h"
#include "offboard/mapping/path_planner.h"
#include "offboard/mapping/scan_matcher.h"

namespace avs::offboard::mapping {
namespace {

using testing::CasFloor;
using testing::FromSim;
using testing::ToSim;

struct Shot {
  Pose2 X_map_base;
  LaserScanSample scan;
  ScanPoints points;
};

// Scans every 5 cm along the corridor (the robot at 0.5 m/s, 10 Hz), then into
// and out of office_02.
const std::vector<Shot>& CorridorShots() {
  static const std::vector<Shot>* shots = [] {
    auto* out = new std::vector<Shot>;
    sim::LaserSim laser(sim::LaserOptions{}, 17);
    double t = 0.0;
    auto add = [&](const Pose2& X) {
      Shot s{X, FromSim(laser.Scan(CasFloor(), {ToSim(X.p), X.yaw_rad}, t)), {}};
      s.points = ScanToPoints(s.scan, 4.0);
      out->push_back(std::move(s));
      t += 0.1;
    };
    for (double x = 1.0; x < 31.0; x += 0.05) add({{x, 6.0}, 0.0});
    return out;
  }();
  return *shots;
}

// The map the mapper builds with perfect poses along the corridor.
const OccupancyGrid& CorridorMap() {
  static const OccupancyGrid* map = [] {
    auto* grid = new OccupancyGrid(*OccupancyGrid::Create(GridOptions{}));
    for (const Shot& s : CorridorShots()) (void)InsertScan(s.X_map_base, s.scan.X_base_laser.p, s.points, grid);
    return grid;
  }();
  return *map;
}

const OccupancyGrid& FloorRaster() {
  static const OccupancyGrid* map = new OccupancyGrid(testing::RasterizeWorld(CasFloor(), GridOptions{}));
  return *map;
}

void BM_InsertScan(benchmark::State& state) {
  OccupancyGrid grid = CorridorMap();
  const std::vector<Shot>& shots = CorridorShots();
  size_t i = 0;
  for (auto _ : state) {
    const Shot& s = shots[i++ % shots.size()];
    benchmark::DoNotOptimize(InsertScan(s.X_map_base, s.scan.X_base_laser.p, s.points, &grid));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_InsertScan)->Unit(benchmark::kMicrosecond);

// Matching against the corridor map; range(0) = prediction error in mm (and
// as many hundredths of a degree), range(1) = 1 for the prior, range(2) = the
// stride through the scans: 1 is driving (consecutive scans 5 cm apart reuse
// the likelihood fields), 7 jumps 35 cm and rebuilds them every time.
void BM_MatchScan(benchmark::State& state) {
  ScanMatcherOptions o;
  if (state.range(1) == 0) o.translation_prior_weight = o.rotation_prior_weight = 0.0;
  ScanMatcher matcher = *ScanMatcher::Create(o);
  const std::vector<Shot>& shots = CorridorShots();
  const double offset = state.range(0) * 1e-3, turn = state.range(0) * 0.01 * M_PI / 180;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  size_t i = 0;
  int matched = 0;
  int64_t iterations = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const Shot& s = shots[(i++ * static_cast<size_t>(state.range(2))) % shots.size()];
    const Pose2 predicted{s.X_map_base.p + Vec2{offset * u(rng), offset * u(rng)},
                          s.X_map_base.yaw_rad + turn * u(rng)};
    state.ResumeTiming();
    const MatchResult m = matcher.Match(CorridorMap(), predicted, s.points.hits_base);
    matched += m.outcome == MatchOutcome::kMatched;
    iterations += m.iterations;
  }
  state.counters["gn_iterations_per_scan"] = static_cast<double>(iterations) / static_cast<double>(state.iterations());
  state.counters["matched_fraction"] = static_cast<double>(matched) / static_cast<double>(state.iterations());
  state.counters["field_builds_per_scan"] =
      static_cast<double>(matcher.fields_built()) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_MatchScan)->Args({10, 1, 1})->Args({10, 1, 7})->Args({150, 0, 7})->Unit(benchmark::kMicrosecond);

// The whole mapper per scan (interpolation, matching, motion filter, insertion)
// along the corridor from an empty map.
void BM_MapperAddScan(benchmark::State& state) {
  const std::vector<Shot>& shots = CorridorShots();
  MapperOptions o;
  o.initial_X_map_odom = shots.front().X_map_base;
  std::optional<Mapper> mapper;
  size_t i = shots.size();
  for (auto _ : state) {
    if (i == shots.size()) {
      state.PauseTiming();
      mapper.emplace(*Mapper::Create(o));
      i = 0;
      state.ResumeTiming();
    }
    const Shot& s = shots[i++];
    (void)mapper->AddOdometry({s.scan.stamp_s, o.initial_X_map_odom.Inverse() * s.X_map_base});
    benchmark::DoNotOptimize(mapper->AddScan(s.scan));
  }
}
BENCHMARK(BM_MapperAddScan)->Unit(benchmark::kMicrosecond);

void BM_BuildCostmap(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(Costmap::Build(FloorRaster(), CostmapOptions{}));
  state.counters["cells"] = static_cast<double>(FloorRaster().bounds().width()) * FloorRaster().bounds().height();
}
BENCHMARK(BM_BuildCostmap)->Unit(benchmark::kMillisecond);

// From the corridor's west end to the kitchen's far corner (~40 m of path).
void BM_AStarAcrossCasFloor(benchmark::State& state) {
  const Costmap map = *Costmap::Build(FloorRaster(), CostmapOptions{});
  double length = 0.0;
  for (auto _ : state) {
    absl::StatusOr<Path> path = PlanPath(map, {1.0, 6.0}, 0.0, {31.3, 10.7}, PlannerOptions{});
    length = path.ok() ? path->length_m : -1.0;
    benchmark::DoNotOptimize(path);
  }
  state.counters["path_m"] = length;
}
BENCHMARK(BM_AStarAcrossCasFloor)->Unit(benchmark::kMillisecond);

void BM_DijkstraCostMap(benchmark::State& state) {
  const Costmap map = *Costmap::Build(FloorRaster(), CostmapOptions{});
  int reached = 0;
  for (auto _ : state) {
    absl::StatusOr<TravelCostMap> costs = TravelCostMap::Compute(map, {1.0, 6.0}, 0.0, PlannerOptions{});
    reached = costs.ok() ? costs->reached_cells() : -1;
    benchmark::DoNotOptimize(costs);
  }
  state.counters["cells_reached"] = reached;
}
BENCHMARK(BM_DijkstraCostMap)->Unit(benchmark::kMillisecond);

// The same floor's reachable cells, as the world model computes them for its placeholders.
void BM_ReachableCells(benchmark::State& state) {
  const Costmap map = *Costmap::Build(FloorRaster(), CostmapOptions{});
  int reached = 0;
  for (auto _ : state) {
    absl::StatusOr<ReachableCells> cells = ReachableCells::Compute(map, {1.0, 6.0}, PlannerOptions{});
    reached = cells.ok() ? cells->reached_cells() : -1;
    benchmark::DoNotOptimize(cells);
  }
  state.counters["cells_reached"] = reached;
}
BENCHMARK(BM_ReachableCells)->Unit(benchmark::kMillisecond);

void BM_FindFrontiers(benchmark::State& state) {
  const Costmap map = *Costmap::Build(CorridorMap(), CostmapOptions{});
  size_t found = 0;
  for (auto _ : state) {
    absl::StatusOr<std::vector<Frontier>> f = FindFrontiers(CorridorMap(), map, nullptr, FrontierOptions{});
    found = f.ok() ? f->size() : 0;
    benchmark::DoNotOptimize(f);
  }
  state.counters["frontiers"] = static_cast<double>(found);
}
BENCHMARK(BM_FindFrontiers)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace avs::offboard::mapping

BENCHMARK_MAIN();
