// Replanning on cas_floor-sized tasks (DESIGN.md §9: p50 <= 50 ms, p99 <= 200 ms; figures
// replan_p50_ms and replan_p99_ms of `tools/avs bench`).
//
// BM_Replan: random floors the size of the paper's (§VIII: 15 rooms — a corridor and 14 rooms
// on its sides — 60 places, 10 placeholders, 7 categories; random beliefs, searched
// fractions, target and robot place). Per instance the planner starts, the robot executes the
// first action (its place moves to the MOVE's destination; a finished CALCULATEVIEWS marks the
// views), and the timed call is OnActionEnded: grounding, A*, and the re-scoring of the old
// plan's rest for the hysteresis — a complete replan. The percentiles are over instances.
//
// BM_ContingentDecide: one PROCESSVIEW decision of the contingent session for rooms with 10,
// 25 and 49 candidate views (the 50-state cap) at random positions.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "offboard/planner/planner_test_worlds.h"
#include "offboard/planner/switching_planner.h"
#include "offboard/planner/view_search.h"

namespace avs::offboard::planner {
namespace {

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(std::ceil(q * static_cast<double>(v.size())) - 1));
  return v[i];
}

// The world after the plan's first action succeeded.
ObjectSearchWorld AfterFirstAction(ObjectSearchWorld w, const SearchPlan& plan) {
  if (plan.give_up || plan.actions.empty()) return w;
  const SearchAction& a = plan.actions.front();
  if (a.type == SearchActionType::kMove) w.robot_place = a.to_place;
  if (a.type == SearchActionType::kCalculateViews) {
    for (SearchRoom& r : w.rooms) {
      if (r.id == a.room_id) r.views_calculated = true;
    }
  }
  return w;
}

void BM_Replan(benchmark::State& state) {
  const int instances = static_cast<int>(state.range(0));
  std::mt19937 rng(2013);
  std::vector<ObjectSearchWorld> worlds;
  for (int i = 0; i < instances; ++i) worlds.push_back(testing_worlds::RandomFloor(rng, 15, 60, 10));
  std::vector<double> ms;
  double expansions = 0.0, give_ups = 0.0, suboptimal = 0.0, plan_changes = 0.0;
  for (auto _ : state) {
    ms.clear();
    expansions = give_ups = suboptimal = plan_changes = 0.0;
    for (const ObjectSearchWorld& w : worlds) {
      SwitchingPlanner planner;
      const absl::StatusOr<ReplanResult> start = planner.Start(w);
      if (!start.ok()) {
        state.SkipWithError(std::string(start.status().message()).c_str());
        return;
      }
      const ObjectSearchWorld after = AfterFirstAction(w, start->plan);
      const auto t0 = std::chrono::steady_clock::now();
      const absl::StatusOr<ReplanResult> r = planner.OnActionEnded(after, true);
      const auto t1 = std::chrono::steady_clock::now();
      if (!r.ok()) {
        state.SkipWithError(std::string(r.status().message()).c_str());
        return;
      }
      benchmark::DoNotOptimize(r->plan.objective);
      ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      expansions += static_cast<double>(r->plan.stats.expanded);
      give_ups += r->plan.give_up ? 1.0 : 0.0;
      suboptimal += r->plan.stats.budget_exhausted ? 1.0 : 0.0;
      plan_changes += r->plan_changed ? 1.0 : 0.0;
    }
  }
  state.counters["replan_p50_ms"] = Percentile(ms, 0.50);
  state.counters["replan_p99_ms"] = Percentile(ms, 0.99);
  state.counters["replan_max_ms"] = Percentile(ms, 1.0);
  state.counters["replan_instances"] = static_cast<double>(instances);
  state.counters["replan_mean_expansions"] = expansions / instances;
  state.counters["replan_give_up_fraction"] = give_ups / instances;
  state.counters["replan_budget_exhausted"] = suboptimal;
  state.counters["replan_plan_changed_fraction"] = plan_changes / instances;
}
BENCHMARK(BM_Replan)->Arg(500)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ContingentDecide(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::mt19937 rng(static_cast<unsigned>(n));
  std::vector<ViewSearchProblem> problems;
  for (int k = 0; k < 10; ++k) problems.push_back(testing_worlds::RandomRoomViews(rng, n, 0.8, 1500.0));
  std::vector<double> ms, ms_incumbent;
  double optimal = 0.0, nodes = 0.0, gain = 0.0;
  ViewSearchOptions incumbent_only;  // no A*: the greedy + local-search incumbent alone
  incumbent_only.max_belief_nodes = 1;
  ViewSearchOptions greedy_only = incumbent_only;  // no local search either
  greedy_only.local_search_window = 0;
  ViewSearchOptions thorough;  // a long A* and an unrestricted local search, for reference
  thorough.max_belief_nodes = 200000;
  thorough.local_search_window = 1000;
  double gain_greedy = 0.0, gain_thorough = 0.0;
  for (auto _ : state) {
    for (const ViewSearchProblem& p : problems) {
      const auto t0 = std::chrono::steady_clock::now();
      absl::StatusOr<ContingentSession> s = ContingentSession::Create(p);
      absl::StatusOr<ViewDecision> d = s.ok() ? s->Decide() : absl::StatusOr<ViewDecision>(s.status());
      const auto t1 = std::chrono::steady_clock::now();
      absl::StatusOr<ContingentSession> q = ContingentSession::Create(p, incumbent_only);
      absl::StatusOr<ViewDecision> e = q.ok() ? q->Decide() : absl::StatusOr<ViewDecision>(q.status());
      const auto t2 = std::chrono::steady_clock::now();
      if (!d.ok() || !e.ok()) {
        state.SkipWithError(std::string((d.ok() ? e : d).status().message()).c_str());
        return;
      }
      const double greedy = ContingentSession::Create(p, greedy_only)->Decide()->expected_cost_s;
      const double best = ContingentSession::Create(p, thorough)->Decide()->expected_cost_s;
      gain_greedy += (greedy - d->expected_cost_s) / greedy;
      gain_thorough += (d->expected_cost_s - best) / d->expected_cost_s;
      ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      ms_incumbent.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
      optimal += d->optimal ? 1.0 : 0.0;
      nodes += static_cast<double>(d->belief_nodes);
      gain += (e->expected_cost_s - d->expected_cost_s) / e->expected_cost_s;
    }
  }
  const double decisions = static_cast<double>(ms.size());
  state.counters["decide_p50_ms"] = Percentile(ms, 0.50);
  state.counters["decide_p99_ms"] = Percentile(ms, 0.99);
  state.counters["decide_optimal_fraction"] = optimal / decisions;
  state.counters["decide_mean_belief_nodes"] = nodes / decisions;
  state.counters["incumbent_only_p50_ms"] = Percentile(ms_incumbent, 0.50);
  // How much lower A* gets the expected cost than the incumbent alone (relative, mean).
  state.counters["astar_gain_over_incumbent"] = gain / decisions;
  // Relative expected-cost gain of the default decision over the index policy alone, and what
  // the default leaves to a 200k-node A* with unrestricted local search.
  state.counters["gain_over_greedy"] = gain_greedy / decisions;
  state.counters["gap_to_thorough"] = gain_thorough / decisions;
}
BENCHMARK(BM_ContingentDecide)->Arg(10)->Arg(25)->Arg(49)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace avs::offboard::planner

BENCHMARK_MAIN();
