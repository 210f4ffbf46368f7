// Timings of the world model on the paper's floor: laser scans (rays per
// second), single ray casts, robot motion steps, clearance queries and loading.
// Run from the repo root: build/bin/sim_world_benchmark
#include <cstdlib>
#include <random>

#include "benchmark/benchmark.h"
#include "tools/sim/world/diff_drive.h"
#include "tools/sim/world/laser.h"
#include "tools/sim/world/world_file.h"

namespace avs::sim {
namespace {

const World& CasFloor() {
  static const World* world = [] {
    auto w = LoadWorld("tools/sim/worlds/cas_floor.yaml");
    if (!w.ok()) {
      std::fprintf(stderr, "%s\n", std::string(w.status().message()).c_str());
      std::abort();
    }
    return new World(*std::move(w));
  }();
  return *world;
}

// Collision-free robot poses spread over the floor.
std::vector<Pose2> FreePoses(const World& world, int n) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> x(world.bounds().min.x, world.bounds().max.x);
  std::uniform_real_distribution<double> y(world.bounds().min.y, world.bounds().max.y);
  std::uniform_real_distribution<double> yaw(-3.14159, 3.14159);
  std::vector<Pose2> poses;
  while (static_cast<int>(poses.size()) < n) {
    const Vec2 p{x(rng), y(rng)};
    if (world.RoomAt(p) < 0 || world.obstacles().CircleCollision(p, 0.25, {0.0, 1.5})) continue;
    poses.push_back({p, yaw(rng)});
  }
  return poses;
}

void BM_LaserScanCasFloor(benchmark::State& state) {
  const World& world = CasFloor();
  const std::vector<Pose2> poses = FreePoses(world, 256);
  LaserSim laser(LaserOptions{}, 1);
  LaserScan scan;
  size_t i = 0;
  for (auto _ : state) {
    laser.ScanInto(world, poses[i++ % poses.size()], 0.0, &scan);
    benchmark::DoNotOptimize(scan.ranges_m.data());
  }
  const double rays = static_cast<double>(state.iterations()) * laser.num_rays();
  state.counters["rays_per_s"] = benchmark::Counter(rays, benchmark::Counter::kIsRate);
  state.counters["scans_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LaserScanCasFloor);

void BM_CastRayCasFloor(benchmark::State& state) {
  const World& world = CasFloor();
  const std::vector<Pose2> poses = FreePoses(world, 1024);
  size_t i = 0;
  for (auto _ : state) {
    const Pose2& p = poses[i++ % poses.size()];
    benchmark::DoNotOptimize(
        world.obstacles().CastRay(p.p, Rotate({1, 0}, p.yaw_rad), 5.6, HeightBand::At(0.3)));
  }
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CastRayCasFloor);

void BM_DiffDriveStepCasFloor(benchmark::State& state) {
  const World& world = CasFloor();
  DiffDriveRobot robot(DiffDriveOptions{}, world.robot_start(), 1);
  int64_t k = 0;
  for (auto _ : state) {
    // Drive up and down the corridor, weaving a little.
    const int phase = static_cast<int>((k++ / 3000) % 2);
    robot.SetWheelVelocityCommand(phase == 0 ? 9.0 : -9.0, phase == 0 ? 9.3 : -9.3);
    benchmark::DoNotOptimize(robot.Step(world, 0.01));
  }
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["collisions"] = robot.collision_count();
}
BENCHMARK(BM_DiffDriveStepCasFloor);

void BM_DistanceToNearestCasFloor(benchmark::State& state) {
  const World& world = CasFloor();
  const std::vector<Pose2> poses = FreePoses(world, 1024);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(world.obstacles().DistanceToNearest(poses[i++ % poses.size()].p, {0.0, 1.5}, 2.0));
  }
}
BENCHMARK(BM_DistanceToNearestCasFloor);

void BM_LoadCasFloor(benchmark::State& state) {
  for (auto _ : state) {
    auto w = LoadWorld("tools/sim/worlds/cas_floor.yaml");
    benchmark::DoNotOptimize(w.ok());
  }
}
BENCHMARK(BM_LoadCasFloor)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace avs::sim

BENCHMARK_MAIN();
