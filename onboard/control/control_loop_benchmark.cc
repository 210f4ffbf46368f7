// Control-loop timing (DESIGN.md §9: jitter at 100 Hz on a stock kernel under
// load, p99 ≤ 1 ms; figure loop_jitter_p99_us in `tools/avs bench`).
//
// BM_LoopJitterUnderLoad runs the real loop thread (ControlLoop::Start: SCHED_FIFO
// and mlockall where permitted) at 100 Hz for AVS_JITTER_SECONDS (default 60)
// while a competing thread streams through 64 MiB of memory and computes, and
// reports how late each cycle woke (p50, p99, max) and whether SCHED_FIFO was
// granted. BM_ControlStep is the CPU cost of one cycle with fake hardware.
#include <benchmark/benchmark.h>
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <thread>
#include <vector>

#include "onboard/control/control_loop.h"
#include "onboard/control/fake_hardware.h"

namespace avs::onboard::control {
namespace {

struct Rig {
  FakeBase base;
  FakeLaser laser;
  LinkHealth health;
  common::SpscQueue<ControlCommand> commands{8};
  common::SpscQueue<CommandDone> done{64};
  common::SpscQueue<StatusSample> status{1 << 16};
};

ControlCommand LongPath() {
  ControlCommand c{};
  c.id = 1;
  c.kind = CommandKind::kFollowPath;
  c.waypoint_count = 2;
  c.waypoints_odom[0] = {50.0, 0.0, 0.0};
  c.waypoints_odom[1] = {50.0, 50.0, 0.0};
  c.max_speed_mps = 0.5;
  return c;
}

void BM_LoopJitterUnderLoad(benchmark::State& state) {
  const char* env = std::getenv("AVS_JITTER_SECONDS");
  const double seconds = env != nullptr ? std::max(1.0, std::atof(env)) : 60.0;
  for (auto _ : state) {
    Rig rig;
    rig.laser.SetWallAhead(4.0);
    ControlConfig config;
    config.link_timeout_s = 1e9;  // nobody feeds the link here
    ControlLoop loop(config, &rig.base, &rig.laser, &rig.health, &rig.commands, &rig.done, &rig.status);
    rig.commands.TryPush(LongPath());
    std::atomic<bool> stop{false};
    std::thread load([&] {
      std::vector<uint8_t> buffer(64 << 20);
      double x = 1.0;
      while (!stop.load(std::memory_order_relaxed)) {
        std::memset(buffer.data(), static_cast<int>(x) & 0xff, buffer.size());
        for (int i = 0; i < 100000; ++i) x = std::sqrt(x + i);
        benchmark::DoNotOptimize(x);
      }
    });
    loop.Start();
    StatusSample s;
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
      while (rig.status.TryPop(&s)) {
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    loop.Stop();
    stop = true;
    load.join();
    const LatencyHistogram::Summary j = loop.wake_latency();
    state.counters["loop_jitter_p50_us"] = j.p50_us;
    state.counters["loop_jitter_p99_us"] = j.p99_us;
    state.counters["loop_jitter_max_us"] = j.max_us;
    state.counters["loop_cycles"] = static_cast<double>(j.samples);
    state.counters["loop_overruns"] = static_cast<double>(loop.overruns());
    // Whether the kernel granted SCHED_FIFO to this process (the loop asks for it).
    sched_param p{};
    p.sched_priority = 1;
    const bool fifo = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
    if (fifo) {
      p.sched_priority = 0;
      pthread_setschedparam(pthread_self(), SCHED_OTHER, &p);
    }
    state.counters["loop_sched_fifo"] = fifo ? 1 : 0;
  }
}
BENCHMARK(BM_LoopJitterUnderLoad)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

void BM_ControlStep(benchmark::State& state) {
  Rig rig;
  rig.laser.SetWallAhead(2.0);
  ControlConfig config;
  ControlLoop loop(config, &rig.base, &rig.laser, &rig.health, &rig.commands, &rig.done, &rig.status);
  rig.commands.TryPush(LongPath());
  double t = 0;
  StatusSample s;
  const auto start = std::chrono::steady_clock::now();
  for (auto _ : state) {
    t += 0.01;
    rig.health.last_server_message_s.store(t, std::memory_order_relaxed);
    loop.Step(t);
    while (rig.status.TryPop(&s)) {
    }
  }
  const double elapsed_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  state.counters["control_step_us"] = elapsed_us / static_cast<double>(state.iterations());
}
BENCHMARK(BM_ControlStep);

}  // namespace
}  // namespace avs::onboard::control

BENCHMARK_MAIN();
