// Timings of the simulated cameras on the paper's floor (DESIGN.md §6, §9):
//   render_640x480_ms   one 640×480 RGB render of cas_floor (target ≤ 10 ms on one core),
//                       averaged over 64 camera views spread over the floor;
//   render_640x480_corridor_ms  the worst case: down the 33 m corridor, every office door open;
//   depth_frame_ms      one depth frame: 80×60 points (every 8th pixel) from the base mount;
//   depth_image_ms      a full 640×480 depth image;
//   scene_build_ms      building the renderer's scene of cas_floor (once per world).
// Run from the repo root: build/bin/sim_render_benchmark
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>

#include "benchmark/benchmark.h"
#include "tools/sim/render/depth_camera.h"
#include "tools/sim/render/rgb_camera.h"
#include "tools/sim/world/world_file.h"

namespace avs::sim::render {
namespace {

const sim::World& CasFloor() {
  static const sim::World* world = [] {
    auto w = sim::LoadWorld("tools/sim/worlds/cas_floor.yaml");
    if (!w.ok()) {
      std::fprintf(stderr, "%s\n", std::string(w.status().message()).c_str());
      std::abort();
    }
    return new sim::World(*std::move(w));
  }();
  return *world;
}

Renderer& CasFloorRenderer() {
  static Renderer* renderer = [] {
    auto r = Renderer::Create(CasFloor());
    if (!r.ok()) std::abort();
    return new Renderer(*std::move(r));
  }();
  return *renderer;
}

struct View {
  Pose2 X_map_base;
  double pan_rad;
  double tilt_rad;
};

// Collision-free robot poses spread over the floor, with the pan-tilt unit
// anywhere in front and between level and 35° down (what view planning asks).
std::vector<View> Views(const sim::World& world, int n) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> x(world.bounds().min.x, world.bounds().max.x);
  std::uniform_real_distribution<double> y(world.bounds().min.y, world.bounds().max.y);
  std::uniform_real_distribution<double> yaw(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> pan(-1.0, 1.0), tilt(0.0, 0.6);
  std::vector<View> views;
  while (static_cast<int>(views.size()) < n) {
    const Vec2 p{x(rng), y(rng)};
    if (world.RoomAt(p) < 0 || world.obstacles().CircleCollision(p, 0.25, {0.0, 1.5})) continue;
    const double a = yaw(rng), b = pan(rng), c = tilt(rng);
    views.push_back({{p, a}, b, c});
  }
  return views;
}

void SetMsPerIteration(benchmark::State& state, const char* name) {
  state.counters[name] = benchmark::Counter(static_cast<double>(state.iterations()) / 1000.0,
                                            benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// Renders the views in turn, one per iteration, and reports ms per render as `figure`.
void RenderViews(benchmark::State& state, const std::vector<View>& views, const char* figure) {
  Renderer& renderer = CasFloorRenderer();
  const RgbCamera camera = *RgbCamera::Create();
  cv::Mat image;
  size_t i = 0;
  for (auto _ : state) {
    const View& v = views[i++ % views.size()];
    if (!camera.Capture(renderer, CasFloor(), v.X_map_base, v.pan_rad, v.tilt_rad, &image).ok()) std::abort();
    benchmark::DoNotOptimize(image.data);
  }
  SetMsPerIteration(state, figure);
}

void BM_Render640x480CasFloor(benchmark::State& state) {
  RenderViews(state, Views(CasFloor(), 64), "render_640x480_ms");
}
BENCHMARK(BM_Render640x480CasFloor)->Unit(benchmark::kMillisecond);

void BM_Render640x480CasFloorCorridor(benchmark::State& state) {
  // From the west end down the corridor, level, and from the middle towards both ends.
  RenderViews(state,
              {{{{0.6, 6.0}, 0.0}, 0.0, 0.0},
               {{{16.5, 6.0}, 0.0}, 0.0, 0.1},
               {{{16.5, 6.0}, std::numbers::pi}, 0.0, 0.1},
               {{{32.4, 6.0}, std::numbers::pi}, 0.0, 0.0}},
              "render_640x480_corridor_ms");
}
BENCHMARK(BM_Render640x480CasFloorCorridor)->Unit(benchmark::kMillisecond);

void BM_DepthFrameCasFloor(benchmark::State& state) {
  Renderer& renderer = CasFloorRenderer();
  DepthCameraOptions options;
  options.noise_stddev_per_m2 = 0.0015;
  DepthCamera camera = *DepthCamera::Create(options, 1);
  const std::vector<View> views = Views(CasFloor(), 64);
  DepthPoints points;
  size_t i = 0;
  double total = 0;
  for (auto _ : state) {
    const Rigid3 X = *camera.PoseOnBase(views[i++ % views.size()].X_map_base);
    if (!camera.CapturePoints(renderer, CasFloor(), X, &points).ok()) std::abort();
    total += static_cast<double>(points.size());
    benchmark::DoNotOptimize(points.xyz_optical_m.data());
  }
  SetMsPerIteration(state, "depth_frame_ms");
  state.counters["points_per_frame"] = total / static_cast<double>(std::max<int64_t>(1, state.iterations()));
}
BENCHMARK(BM_DepthFrameCasFloor)->Unit(benchmark::kMicrosecond);

void BM_DepthImageCasFloor(benchmark::State& state) {
  Renderer& renderer = CasFloorRenderer();
  DepthCamera camera = *DepthCamera::Create(DepthCameraOptions{}, 1);
  const std::vector<View> views = Views(CasFloor(), 64);
  cv::Mat depth;
  size_t i = 0;
  for (auto _ : state) {
    const Rigid3 X = *camera.PoseOnBase(views[i++ % views.size()].X_map_base);
    if (!camera.CaptureImage(renderer, CasFloor(), X, &depth).ok()) std::abort();
    benchmark::DoNotOptimize(depth.data);
  }
  SetMsPerIteration(state, "depth_image_ms");
}
BENCHMARK(BM_DepthImageCasFloor)->Unit(benchmark::kMillisecond);

void BM_BuildSceneCasFloor(benchmark::State& state) {
  for (auto _ : state) {
    auto r = Renderer::Create(CasFloor());
    if (!r.ok()) std::abort();
    benchmark::DoNotOptimize(r->scene().polygons.data());
  }
  SetMsPerIteration(state, "scene_build_ms");
  state.counters["polygons"] = static_cast<double>(CasFloorRenderer().scene().polygons.size());
}
BENCHMARK(BM_BuildSceneCasFloor)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace avs::sim::render

BENCHMARK_MAIN();
