// Cost of one control cycle of the drive master (Read + Write) for N axes,
// with every drive answering heartbeat, statusword/velocity and position
// (injecting those frames into the fake bus is included; it is a few ns each).
#include <benchmark/benchmark.h>

#include "onboard/drivers/canopen/drive_system.h"
#include "onboard/hal/can/fake_can_bus.h"

namespace avs::onboard::drivers::canopen {
namespace {

void BM_DriveSystemCycle(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  DrivesConfig config;
  for (int i = 1; i <= n; ++i) {
    config.axes.push_back({"axis" + std::to_string(i), static_cast<uint32_t>(i), 4096, 24.0, false, 10.0,
                           DefaultPdoLayout(static_cast<uint32_t>(i))});
  }
  hal::FakeCanBus bus(1024);
  (void)bus.Configure();
  (void)bus.Activate();
  DriveSystem system(config, &bus);
  (void)system.Configure();
  std::chrono::nanoseconds now{0};
  (void)system.Activate(now);
  system.Enable();
  std::vector<double> w(static_cast<size_t>(n), 1.0);
  int64_t cycle = 0;
  for (auto _ : state) {
    bus.ClearSent();
    for (int i = 1; i <= n; ++i) {
      const auto node = static_cast<uint8_t>(i);
      bus.Inject(MakeHeartbeat(node, NmtState::kOperational));
      bus.Inject(
          PackTpdo(DefaultPdoLayout(node).tpdos[0],
                   {StatuswordFor(cycle < 3 ? Cia402State::kSwitchedOn : Cia402State::kOperationEnabled), 5, 0}));
      bus.Inject(PackTpdo(DefaultPdoLayout(node).tpdos[1], {0, 0, static_cast<int32_t>(cycle)}));
    }
    now += std::chrono::milliseconds(10);
    system.Read(now);
    system.SetWheelVelocities(w);
    system.Write(now, std::chrono::milliseconds(10));
    ++cycle;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["frames_per_cycle"] = benchmark::Counter(static_cast<double>(bus.sent().size() + 3 * n));
}
BENCHMARK(BM_DriveSystemCycle)->Arg(2)->Arg(4)->Arg(16);

void BM_StatuswordDecode(benchmark::State& state) {
  uint16_t sw = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(DecodeStatusword(sw));
    sw = static_cast<uint16_t>(sw + 0x11);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_StatuswordDecode);

}  // namespace
}  // namespace avs::onboard::drivers::canopen

BENCHMARK_MAIN();
