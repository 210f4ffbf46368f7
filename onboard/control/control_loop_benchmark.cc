// Control-loop timing (DESIGN.md §9: jitter at 100 Hz on a stock kernel under
// load, p99 ≤ 1 ms; figure loop_jitter_p99_us in `tools/avs bench`).
//
// BM_LoopJitterUnderLoad runs the real loop thread (ControlLoop::Start: SCHED_FIFO
// and mlockall where permitted) at 100 Hz for AVS_JITTER_SECONDS (default 60)
// while a competing thread streams through 64 MiB of memory and computes, and
// reports how late each cycle woke (p50, p99, max) and whether SCHED_FIFO was
// granted. BM_ControlStep is the CPU cost of one cycle with fake hardware.
//
// Laser-to-command latency (issue 4 item 10): BM_LaserToCommand runs the real
// loop thread at 100 Hz for AVS_LATENCY_SECONDS (default 20) while a laser
// driver thread publishes a scan every 100-110 ms (its clock is not the loop's:
// arrivals fall at every phase of the cycle) into the loop's laser interface
// (an SPSC queue, as the sim and replay lasers do); for each scan it measures
// the time from its arrival in the interface to the wheel-velocity command the
// loop writes after reading it (waiting for the next cycle included: up to one
// period). laser_to_command_p50_us / _p99_us / _max_us (10 µs bins);
// laser_read_to_write_us is the mean of the part inside the cycle (read →
// odometry → path → avoidance → watchdogs → write). (BM_ControlStep's cycles
// each process a fresh scan too: its control_step_us is that part's CPU cost.)
#include <benchmark/benchmark.h>
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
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

// Steps a loop on `rig` (a long path to follow) once per iteration; µs per step.
double StepUs(benchmark::State& state, Rig* rig) {
  ControlConfig config;
  ControlLoop loop(config, &rig->base, &rig->laser, &rig->health, &rig->commands, &rig->done, &rig->status);
  rig->commands.TryPush(LongPath());
  double t = 0;
  StatusSample s;
  const auto start = std::chrono::steady_clock::now();
  for (auto _ : state) {
    t += 0.01;
    rig->health.last_server_message_s.store(t, std::memory_order_relaxed);
    loop.Step(t);
    while (rig->status.TryPop(&s)) {
    }
  }
  const double elapsed_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  return elapsed_us / static_cast<double>(state.iterations());
}

void BM_ControlStep(benchmark::State& state) {
  Rig rig;
  rig.laser.SetWallAhead(2.0);
  state.counters["control_step_us"] = StepUs(state, &rig);
}
BENCHMARK(BM_ControlStep);

// One cycle among furniture: a wall 2.5 m ahead and legs and pillars 0.6-1.6 m around the
// robot, so that the obstacle avoidance's arcs end short of its horizon (the cost of
// FreeArcLength per arc); the robot stands still at the scene's pose (the fake base does
// not move). control_step_cluttered_us.
void BM_ControlStepCluttered(benchmark::State& state) {
  Rig rig;
  rig.laser.SetScene({0.0, 0.0, 0.0}, 2.5,
                     {{0.9, 0.45, 0.03}, {0.9, -0.45, 0.03}, {1.6, 0.4, 0.2}, {0.6, 0.9, 0.1}, {0.3, -0.8, 0.15},
                      {-0.5, 0.7, 0.2}, {1.2, -1.0, 0.1}});
  state.counters["control_step_cluttered_us"] = StepUs(state, &rig);
}
BENCHMARK(BM_ControlStepCluttered);

// A laser whose scans arrive from a driver thread; each frame's stamp_s is
// its arrival time (CLOCK_MONOTONIC). Remembers, for the base, when the scan
// it handed out arrived and when it was read.
class ArrivingLaser : public LaserInterface {
 public:
  absl::Status Configure() override { return absl::OkStatus(); }
  absl::Status Activate() override { return absl::OkStatus(); }
  IoResult Read(double, LaserFrame* out) noexcept override {
    bool got = false;
    while (queue_.TryPop(out)) got = true;
    if (!got) return IoResult::kNoData;
    pending_arrival_s = out->stamp_s;
    pending_read_s = ControlLoop::Now();
    return IoResult::kOk;
  }
  void Deactivate() override {}
  // Driver side.
  void Arrive(LaserFrame frame) {
    frame.stamp_s = ControlLoop::Now();
    queue_.TryPush(frame);
  }

  double pending_arrival_s = -1;  // loop thread only
  double pending_read_s = -1;

 private:
  common::SpscQueue<LaserFrame> queue_{4};
};

// A base that, on each write after a fresh scan was read, records the latency.
class LatencyBase : public FakeBase {
 public:
  explicit LatencyBase(ArrivingLaser* laser) : laser_(laser) {}
  IoResult Write(double now_s, double period_s, double left, double right, bool stop) noexcept override {
    const IoResult r = FakeBase::Write(now_s, period_s, left, right, stop);
    if (laser_->pending_arrival_s >= 0) {
      const double written = ControlLoop::Now();
      arrival_to_write.Record(static_cast<int64_t>((written - laser_->pending_arrival_s) * 1e9));
      read_to_write_s += written - laser_->pending_read_s;
      ++scans;
      laser_->pending_arrival_s = -1;
    }
    return r;
  }
  LatencyHistogram arrival_to_write;
  double read_to_write_s = 0;
  int scans = 0;

 private:
  ArrivingLaser* laser_;
};

void BM_LaserToCommand(benchmark::State& state) {
  const char* env = std::getenv("AVS_LATENCY_SECONDS");
  const double seconds = env != nullptr ? std::max(1.0, std::atof(env)) : 20.0;
  for (auto _ : state) {
    ArrivingLaser laser;
    LatencyBase base(&laser);
    LinkHealth health;
    common::SpscQueue<ControlCommand> commands{8};
    common::SpscQueue<CommandDone> done{64};
    common::SpscQueue<StatusSample> status{1 << 16};
    ControlConfig config;
    config.link_timeout_s = 1e9;  // nobody feeds the link here
    ControlLoop loop(config, &base, &laser, &health, &commands, &done, &status);
    commands.TryPush(LongPath());
    FakeLaser scene;  // a wall 3 m ahead: the avoidance has work to do
    scene.SetWallAhead(3.0);
    std::atomic<bool> stop{false};
    loop.Start();
    std::thread driver([&] {
      std::mt19937 rng(7);
      std::uniform_int_distribution<int> jitter_us(0, 10000);
      auto next = std::chrono::steady_clock::now();
      while (!stop.load()) {
        laser.Arrive(scene.frame);
        next += std::chrono::microseconds(100000 + jitter_us(rng));
        std::this_thread::sleep_until(next);
      }
    });
    StatusSample s;
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
      while (status.TryPop(&s)) {
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    stop = true;
    driver.join();
    loop.Stop();
    const LatencyHistogram::Summary total = base.arrival_to_write.Summarize();
    state.counters["laser_to_command_p50_us"] = total.p50_us;
    state.counters["laser_to_command_p99_us"] = total.p99_us;
    state.counters["laser_to_command_max_us"] = total.max_us;
    state.counters["laser_read_to_write_us"] = base.scans > 0 ? 1e6 * base.read_to_write_s / base.scans : 0.0;
    state.counters["laser_scans"] = static_cast<double>(total.samples);
  }
}
BENCHMARK(BM_LaserToCommand)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
}  // namespace avs::onboard::control

BENCHMARK_MAIN();
