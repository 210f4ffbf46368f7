// Belief update cost of the semantic model (DESIGN.md §9: cas_floor model <= 1 ms,
// 200-room building <= 20 ms). A "full update" hands the model a description in which the
// evidence of every room and placeholder has changed (same structure): every room's unary
// factor is recomputed, BP runs warm-started, and all outputs are recomputed. The figure for
// the report is the counter `bp_cas_floor_update_us` (microseconds per full update).
//
// Run from the repository root (the default knowledge is read from offboard/knowledge/), or
// from anywhere inside a build tree that lives in the repository.
#include <filesystem>
#include <string>

#include "benchmark/benchmark.h"
#include "offboard/knowledge/knowledge.h"
#include "offboard/semantics/chain_graph_model.h"
#include "offboard/semantics/exact_inference.h"
#include "offboard/semantics/synthetic_floor.h"

namespace avs::offboard::semantics {
namespace {

using knowledge::Knowledge;

// The default knowledge, found from the working directory or above the executable.
const Knowledge* DefaultKnowledge() {
  static const Knowledge* k = [] () -> const Knowledge* {
    std::vector<std::filesystem::path> roots = {std::filesystem::current_path()};
    std::error_code ec;
    for (auto p = std::filesystem::read_symlink("/proc/self/exe", ec).parent_path(); !p.empty() && p != p.root_path();
         p = p.parent_path()) {
      roots.push_back(p);
    }
    for (const auto& root : roots) {
      const auto c = root / knowledge::kDefaultCommonsensePath, l = root / knowledge::kDefaultLearnedPath;
      if (!std::filesystem::exists(c)) continue;
      absl::StatusOr<Knowledge> loaded = knowledge::LoadKnowledge(c.string(), l.string());
      if (loaded.ok()) return new Knowledge(*std::move(loaded));
    }
    return nullptr;
  }();
  return k;
}

void SetMicrosecondsCounter(benchmark::State& state, const char* name) {
  state.counters[name] = benchmark::Counter(static_cast<double>(state.iterations()) * 1e-6,
                                            benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// Alternates between two descriptions of the same floor with different evidence.
void FullUpdate(benchmark::State& state, SyntheticFloorOptions floor, InferenceMethod method, const char* counter) {
  const Knowledge* k = DefaultKnowledge();
  if (!k) return state.SkipWithError("default knowledge not found (run from the repository root)");
  floor.seed = 1;
  const SyntheticFloor a = MakeSyntheticFloor(*k, floor);
  floor.seed = 2;
  const SyntheticFloor b = MakeSyntheticFloor(*k, floor);
  ModelOptions options;
  options.method = method;
  ChainGraphModel model = ChainGraphModel::Create(*k, options).value();
  if (!model.Update(a.description).ok()) return state.SkipWithError("update failed");
  bool flip = false;
  int iterations = 0;
  UpdateReport last;
  for (auto _ : state) {
    absl::StatusOr<UpdateReport> r = model.Update(flip ? a.description : b.description);
    if (!r.ok()) return state.SkipWithError(std::string(r.status().message()).c_str());
    iterations += r->iterations;
    last = *r;
    flip = !flip;
    benchmark::DoNotOptimize(model.beliefs());
  }
  SetMicrosecondsCounter(state, counter);
  state.counters["bp_sweeps"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.counters["variables"] = last.variables;
  state.counters["factors"] = last.factors;
  state.counters["rooms"] = static_cast<double>(a.description.rooms.size());
  state.counters["converged"] = last.converged;
}

void BM_bp_cas_floor_update(benchmark::State& state) {
  FullUpdate(state, {.rooms = 15}, InferenceMethod::kBeliefPropagation, "bp_cas_floor_update_us");
}
BENCHMARK(BM_bp_cas_floor_update)->Unit(benchmark::kMicrosecond);

void BM_bp_cas_floor_loopy_update(benchmark::State& state) {
  FullUpdate(state, {.rooms = 15, .internal_doors = true}, InferenceMethod::kBeliefPropagation,
             "bp_cas_floor_loopy_update_us");
}
BENCHMARK(BM_bp_cas_floor_loopy_update)->Unit(benchmark::kMicrosecond);

void BM_exact_cas_floor_loopy_update(benchmark::State& state) {
  FullUpdate(state, {.rooms = 15, .internal_doors = true}, InferenceMethod::kExact, "exact_cas_floor_loopy_update_us");
}
BENCHMARK(BM_exact_cas_floor_loopy_update)->Unit(benchmark::kMicrosecond);

void BM_bp_building_200_rooms_update(benchmark::State& state) {
  FullUpdate(state, {.rooms = 200}, InferenceMethod::kBeliefPropagation, "bp_building_200_rooms_update_us");
}
BENCHMARK(BM_bp_building_200_rooms_update)->Unit(benchmark::kMillisecond);

void BM_bp_building_200_rooms_loopy_update(benchmark::State& state) {
  FullUpdate(state, {.rooms = 200, .internal_doors = true}, InferenceMethod::kBeliefPropagation,
             "bp_building_200_rooms_loopy_update_us");
}
BENCHMARK(BM_bp_building_200_rooms_loopy_update)->Unit(benchmark::kMillisecond);

// The usual case on a live robot: new evidence in the room the robot is in.
void BM_bp_cas_floor_one_room_update(benchmark::State& state) {
  const Knowledge* k = DefaultKnowledge();
  if (!k) return state.SkipWithError("default knowledge not found (run from the repository root)");
  SyntheticFloor floor = MakeSyntheticFloor(*k, {.rooms = 15});
  ChainGraphModel model = ChainGraphModel::Create(*k).value();
  if (!model.Update(floor.description).ok()) return state.SkipWithError("update failed");
  int detections = 0;
  for (auto _ : state) {
    floor.description.rooms[3].objects[0].detections = 1 + (++detections % 2);
    benchmark::DoNotOptimize(model.Update(floor.description));
  }
  SetMicrosecondsCounter(state, "bp_cas_floor_one_room_update_us");
}
BENCHMARK(BM_bp_cas_floor_one_room_update)->Unit(benchmark::kMicrosecond);

// Building the model from nothing (first update of a session, or a resumed one).
void BM_cas_floor_cold_build(benchmark::State& state) {
  const Knowledge* k = DefaultKnowledge();
  if (!k) return state.SkipWithError("default knowledge not found (run from the repository root)");
  const SyntheticFloor floor = MakeSyntheticFloor(*k, {.rooms = 15});
  for (auto _ : state) {
    ChainGraphModel model = ChainGraphModel::Create(*k).value();
    benchmark::DoNotOptimize(model.Update(floor.description));
  }
  SetMicrosecondsCounter(state, "cas_floor_cold_build_us");
}
BENCHMARK(BM_cas_floor_cold_build)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace avs::offboard::semantics

BENCHMARK_MAIN();
