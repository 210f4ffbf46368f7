// Simulation speed (DESIGN.md §9: cas_floor with all sensors ≥ 100× real time
// on one core). The robot drives a lap of cas_floor's corridor, its drives
// commanded over the in-process CAN bus by the onboard DriveBase (the CiA 402
// master), 100 Hz steps of simulated time, the laser at 10 Hz.
//
// Counters: simulated seconds per wall second with the body, the drives, the
// CAN master and the laser (sim_laser_realtime_factor), and with all sensors —
// the depth camera at 10 Hz (80 × 60 points) and the 640 × 480 RGB camera at
// its 1 Hz stream rate on top (sim_realtime_factor). Building the renderer's
// scene (once per world) is outside the timed loop.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "onboard/app/drive_base.h"
#include "onboard/app/robot_config.h"
#include "onboard/app/sim_hardware.h"
#include "onboard/hal/can/in_process_bus.h"
#include "tools/sim/engine/sim_robot.h"
#include "tools/sim/world/world_file.h"

namespace avs::sim {
namespace {

// state.range(0): 0 = laser only, 1 = all sensors (laser 10 Hz, depth 10 Hz, RGB 1 Hz).
void BM_SimStepCasFloor(benchmark::State& state) {
  const bool cameras = state.range(0) == 1;
  auto config = onboard::app::LoadRobotConfig("firmware_config/robot.yaml");
  auto world = LoadWorld("tools/sim/worlds/cas_floor.yaml");
  if (!config.ok() || !world.ok()) {
    state.SkipWithError("run from the repo root (firmware_config/robot.yaml, tools/sim/worlds/cas_floor.yaml)");
    return;
  }
  onboard::hal::InProcessBus bus;
  auto drives_side = bus.CreateEndpoint({.name = "drives"});
  auto master_side = bus.CreateEndpoint({.name = "master"});
  if (!drives_side->Configure().ok() || !drives_side->Activate().ok()) {
    state.SkipWithError("bus");
    return;
  }
  SimRobotOptions options = onboard::app::SimRobotOptionsFromConfig(*config, *world);
  options.laser.rate_hz = 10;  // this robot's laser is stepped here
  options.cameras = cameras;
  auto robot = SimRobot::Create(&*world, options, drives_side.get());
  onboard::app::DriveBase master(config->drives, master_side.get());
  if (!robot.ok() || !master.Configure().ok() || !master.Activate().ok()) {
    state.SkipWithError("cannot set up the robot");
    return;
  }
  const double t0 = onboard::control::ControlLoop::Now();
  double t = 0;
  int64_t scans = 0;
  bool turning = false;
  const auto wall0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    // One simulated second: 100 steps. Drive forward, turning away from what the
    // laser sees close ahead (a wall-following lap, enough to keep moving).
    for (int i = 0; i < 100; ++i) {
      t += 0.01;
      (*robot)->StepTo(t);
      onboard::control::WheelFeedback feedback;
      master.Read(t0 + t, 0.01, &feedback);
      if ((*robot)->depth_ready()) benchmark::DoNotOptimize((*robot)->TakeDepth().size());
      if ((*robot)->rgb_ready()) benchmark::DoNotOptimize((*robot)->TakeRgb().data);
      if ((*robot)->scan_ready()) {
        const LaserScan& scan = (*robot)->TakeScan();
        ++scans;
        float ahead = scan.range_max_m;  // nearest return within ±20° ahead
        const size_t mid = scan.ranges_m.size() / 2, half = 55;
        for (size_t k = mid - half; k <= mid + half; ++k) ahead = std::min(ahead, std::abs(scan.ranges_m[k]));
        turning = ahead < 1.2;
      }
      master.Write(t0 + t, 0.01, turning ? -3.0 : 4.0, turning ? 3.0 : 4.0, false);
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  state.counters[cameras ? "sim_realtime_factor" : "sim_laser_realtime_factor"] = t / wall;
  state.counters["scans"] = static_cast<double>(scans);
  state.counters["collisions"] = (*robot)->collisions();
}
BENCHMARK(BM_SimStepCasFloor)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace avs::sim

BENCHMARK_MAIN();
