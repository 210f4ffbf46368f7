// Closed-loop cost on simulated time: one 10 ms cycle of the onboard master
// (Read + Write) and the simulated drives (Step) over the in-process bus, and
// a simulated drive step alone. Relevant to DESIGN.md §9 "simulation speed".
#include <benchmark/benchmark.h>

#include "onboard/drivers/canopen/drive_system.h"
#include "onboard/hal/can/in_process_bus.h"
#include "tools/sim/drives/sim_drive_group.h"

namespace avs::sim {
namespace {

canopen::DrivesConfig Axes(int n) {
  canopen::DrivesConfig c;
  for (int i = 1; i <= n; ++i) {
    c.axes.push_back({"axis" + std::to_string(i), static_cast<uint32_t>(i), 4096, 24.0, i % 2 == 0, 12.0,
                      canopen::DefaultPdoLayout(static_cast<uint32_t>(i))});
  }
  return c;
}

void BM_MasterAndSimDrivesCycle(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const canopen::DrivesConfig config = Axes(n);
  onboard::hal::InProcessBus bus;
  auto master_bus = bus.CreateEndpoint({.name = "master", .rx_capacity = 1024});
  auto sim_bus = bus.CreateEndpoint({.name = "sim", .rx_capacity = 1024});
  (void)master_bus->Configure();
  (void)sim_bus->Configure();
  (void)master_bus->Activate();
  (void)sim_bus->Activate();
  canopen::DriveSystem master(config, master_bus.get());
  (void)master.Configure();
  std::chrono::nanoseconds now{0};
  (void)master.Activate(now);
  auto sims = SimDriveGroup::Create(config, {}, sim_bus.get());
  master.Enable();
  std::vector<double> w(static_cast<size_t>(n), 1.0);
  master.SetWheelVelocities(w);
  const std::chrono::milliseconds dt(10);
  for (auto _ : state) {
    now += dt;
    master.Read(now);
    master.Write(now, dt);
    (*sims)->Step(now, dt);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["enabled"] = master.status().all_enabled ? 1 : 0;
  state.counters["drives_realtime_factor"] =  // drives and master only
      benchmark::Counter(0.01 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MasterAndSimDrivesCycle)->Arg(2)->Arg(4);

void BM_SimDriveStep(benchmark::State& state) {
  canopen::DrivesConfig config = Axes(1);
  SimCia402Drive drive(MakeSimDriveOptions(config, 0));
  CanFrameBuffer tx(16);
  std::chrono::nanoseconds now{0};
  const std::chrono::milliseconds dt(1);
  for (auto _ : state) {
    now += dt;
    tx.Clear();
    drive.Step(now, dt, &tx);
    benchmark::DoNotOptimize(tx.size());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SimDriveStep);

}  // namespace
}  // namespace avs::sim

BENCHMARK_MAIN();
