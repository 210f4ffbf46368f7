// How long generating a floor takes, end to end (plan, furnishing, YAML, and the
// validating ParseWorld of the result), for the paper's size and for the
// 200-room building of DESIGN.md §9.
#include <benchmark/benchmark.h>

#include "tools/sim/worldgen/worldgen.h"

namespace avs::sim::worldgen {
namespace {

void BM_GenerateWorld(benchmark::State& state) {
  WorldGenOptions o;
  o.layout = static_cast<Layout>(state.range(0));
  o.rooms = static_cast<int>(state.range(1));
  o.closed_door_fraction = 0.1;
  uint64_t seed = 1;
  size_t bytes = 0;
  for (auto _ : state) {
    o.seed = seed++;
    auto g = GenerateWorld(o);
    if (!g.ok()) {
      state.SkipWithError(std::string(g.status().message()).c_str());
      return;
    }
    bytes = g->yaml.size();
    benchmark::DoNotOptimize(g->world.rooms().size());
  }
  state.counters["yaml_bytes"] = static_cast<double>(bytes);
  state.SetLabel(std::string(LayoutName(o.layout)));
}
BENCHMARK(BM_GenerateWorld)
    ->ArgsProduct({{0, 1, 2}, {14, 200}})
    ->ArgNames({"layout", "rooms"})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace avs::sim::worldgen

BENCHMARK_MAIN();
