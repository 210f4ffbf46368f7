// Scoring 1000 candidate views in a furnished cas_floor office (DESIGN.md §9: <= 1 s, and >= 10x
// faster than one castRay per target). The room is cas_floor's office_01 (4.5 m x 5 m, two desks,
// two chairs, a bookcase, a shelf), mapped from simulated depth scans into a 10 cm OcTree; the
// distribution includes 10 % unknown-space mass. The candidates are 50 reachable positions x 10
// pans x 2 tilts = 1000 views.
//
// Counters: views_1000_candidates_ms (kDenseGrid, the fast scorer), views_1000_candidates_naive_ms
// (kNaiveCastRay), views_speedup_x (naive / fast), measured in the same benchmark on the same
// candidates; how far the two disagree (differing_pairs, max_weight_difference); the problem's size.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <string>
#include <vector>

#include "benchmark/benchmark.h"
#include "offboard/views/candidates.h"
#include "offboard/views/coverage.h"
#include "offboard/views/greedy_selection.h"
#include "offboard/views/synthetic_room.h"
#include "offboard/views/target_distribution.h"

namespace avs::offboard::views {
namespace {

struct Problem {
  SyntheticRoom room;
  std::unique_ptr<octomap::OcTree> tree;
  TargetDistribution distribution;
  std::vector<View> candidates;
};

const Problem* OfficeProblem() {
  static const Problem* problem = []() -> const Problem* {
    auto* p = new Problem{MakeCasOffice(), nullptr, {}, {}};
    const std::vector<Point2> survey = CasOfficeSurvey();
    auto tree = MapSyntheticRoom(p->room, survey);
    if (!tree.ok()) return nullptr;
    p->tree = *std::move(tree);
    DistributionOptions o;
    o.unknown_mass_fraction = 0.1;
    auto d = SpreadObjectProbability(*p->tree, p->room.bounds, 0.5, o);
    if (!d.ok()) return nullptr;
    p->distribution = *std::move(d);
    CandidateOptions c;
    c.num_positions = 50;
    c.num_pans = 10;
    c.tilts_rad = {-0.55, -0.15};
    const ReachableFn reachable = p->room.Reachability();
    auto views = SampleCandidateViews(p->room.bounds, reachable, c);
    if (!views.ok() || views->size() != 1000) return nullptr;
    p->candidates = *std::move(views);
    return p;
  }();
  return problem;
}

// Scores the candidates with `method`; returns the milliseconds it took.
double ScoreMs(const Problem& p, CoverageMethod method, CoverageStats* stats, std::vector<ViewCoverage>* out) {
  const auto t0 = std::chrono::steady_clock::now();
  auto c = ScoreViews(*p.tree, p.distribution, p.candidates, CameraModel{}, method, stats);
  const auto t1 = std::chrono::steady_clock::now();
  benchmark::DoNotOptimize(c);
  *out = c.ok() ? *std::move(c) : std::vector<ViewCoverage>{};
  return std::chrono::duration<double, std::milli>(t1 - t0).count();
}

// Both scorers on the same 1000 candidates, each iteration.
void BM_views_score_1000_candidates(benchmark::State& state) {
  const Problem* p = OfficeProblem();
  if (p == nullptr) return state.SkipWithError("could not build the office problem");
  double fast_ms = 0.0, naive_ms = 0.0;
  CoverageStats fast_stats, naive_stats;
  std::vector<ViewCoverage> fast, naive;
  int n = 0;
  for (auto _ : state) {
    fast_stats = naive_stats = {};
    fast_ms += ScoreMs(*p, CoverageMethod::kDenseGrid, &fast_stats, &fast);
    naive_ms += ScoreMs(*p, CoverageMethod::kNaiveCastRay, &naive_stats, &naive);
    ++n;
  }
  if (fast.size() != p->candidates.size() || naive.size() != p->candidates.size()) {
    return state.SkipWithError("scoring failed");
  }
  state.counters["views_1000_candidates_ms"] = fast_ms / n;
  state.counters["views_1000_candidates_naive_ms"] = naive_ms / n;
  state.counters["views_speedup_x"] = naive_ms / fast_ms;
  state.counters["targets"] = static_cast<double>(p->distribution.cells().size());
  state.counters["candidates"] = static_cast<double>(p->candidates.size());
  state.counters["frustum_pairs"] = static_cast<double>(naive_stats.frustum_targets);
  state.counters["rays_naive"] = static_cast<double>(naive_stats.rays_cast);
  state.counters["rays_fast"] = static_cast<double>(fast_stats.rays_cast);
  state.counters["grid_cells"] = static_cast<double>(fast_stats.grid_cells);
  state.counters["cells_per_ray_fast"] = static_cast<double>(fast_stats.cells_visited) / fast_stats.rays_cast;
  // The two must agree: (view, target) pairs covered by one and not the other, and the largest
  // difference in a view's covered weight.
  int64_t covered_pairs = 0, differing_pairs = 0;
  double max_weight_difference = 0.0;
  for (size_t v = 0; v < fast.size(); ++v) {
    std::vector<uint32_t> diff;
    std::set_symmetric_difference(fast[v].targets.begin(), fast[v].targets.end(), naive[v].targets.begin(),
                                  naive[v].targets.end(), std::back_inserter(diff));
    covered_pairs += static_cast<int64_t>(naive[v].targets.size());
    differing_pairs += static_cast<int64_t>(diff.size());
    max_weight_difference = std::max(max_weight_difference, std::abs(fast[v].weight - naive[v].weight));
  }
  state.counters["covered_pairs"] = static_cast<double>(covered_pairs);
  state.counters["differing_pairs"] = static_cast<double>(differing_pairs);
  state.counters["max_weight_difference"] = max_weight_difference;
}
BENCHMARK(BM_views_score_1000_candidates)->Unit(benchmark::kMillisecond)->Iterations(3);

// The fast scorer alone, timed by Google Benchmark.
void BM_views_score_1000_candidates_fast(benchmark::State& state) {
  const Problem* p = OfficeProblem();
  if (p == nullptr) return state.SkipWithError("could not build the office problem");
  for (auto _ : state) {
    auto c = ScoreViews(*p->tree, p->distribution, p->candidates, CameraModel{}, CoverageMethod::kDenseGrid);
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_views_score_1000_candidates_fast)->Unit(benchmark::kMillisecond);

// Greedy selection over the 1000 scored candidates (straight-line travel at 0.5 m/s).
void BM_views_greedy_1000_candidates(benchmark::State& state) {
  const Problem* p = OfficeProblem();
  if (p == nullptr) return state.SkipWithError("could not build the office problem");
  const auto coverage = ScoreViews(*p->tree, p->distribution, p->candidates, CameraModel{}).value();
  const auto drive = [](const Pose2& a, const Pose2& b) { return std::hypot(b.x_m - a.x_m, b.y_m - a.y_m) / 0.5; };
  ViewPlan plan;
  for (auto _ : state) {
    plan = SelectViewsGreedy(p->candidates, coverage, p->distribution, Pose2{0.8, 7.4, kPi / 2}, drive).value();
    benchmark::DoNotOptimize(plan);
  }
  state.counters["views_selected"] = static_cast<double>(plan.views.size());
  state.counters["covered_fraction"] = plan.covered_fraction;
}
BENCHMARK(BM_views_greedy_1000_candidates)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace avs::offboard::views

BENCHMARK_MAIN();
