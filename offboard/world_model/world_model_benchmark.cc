// Cost of the 3-D mapping in the world model, on telemetry of the simulated robot
// (tools/sim SimRobot, three_rooms, depth camera 80 x 60 points at 10 Hz) driving
// corridor → kitchen:
//   BM_AddDepthPoints          one WorldModel::Add of a DepthPoints frame (decode, place
//                              with map→odom, integrate with free space) into a map that
//                              already holds the drive; the motion filter is off so every
//                              frame is integrated.
//   BM_RoomRegions             the rooms' regions from the grid and the place map (per
//                              place-map refresh).
//   BM_CropRoomOcTree          a room's tree cropped from the whole map (RoomOcTree after a
//                              change).
//   BM_ExportOctoMap           GetOctoMap's work for a room after a change: crop + writeBinary.
//   BM_SaveKnownMap            WorldModel::SaveKnownMap of the drive's map (grid, place map,
//                              3-D map; known_map.h) into a directory.
//   BM_LoadKnownMap            what starting a known-map session costs: LoadKnownMap of that
//                              archive and WorldModel::CreateWithKnownMap from it.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <unistd.h>

#include "offboard/world_model/map_export.h"
#include "offboard/world_model/sim_telemetry.h"
#include "offboard/world_model/world_model.h"

namespace avs::offboard::world_model {
namespace {

struct Drive {
  std::unique_ptr<WorldModel> model;
  std::vector<avs::v1::Telemetry> depth_frames;
  int64_t kitchen = 0;
  double last_stamp_s = 0;
};

WorldModelOptions NoMotionFilter() {
  WorldModelOptions o;
  o.depth.min_travel_m = 0;
  o.depth.min_turn_rad = 0;
  return o;
}

// The drive of world_model_test, once per process.
Drive& KitchenDrive() {
  static Drive* drive = [] {
    auto* d = new Drive;
    testing::SimDriveOptions options;
    options.cameras = true;
    auto sim = testing::SimDrive::Create(options);
    auto knowledge = knowledge::LoadKnowledge();
    if (!sim.ok() || !knowledge.ok()) {
      std::fprintf(stderr, "world_model_benchmark: setup failed (run from the repo root)\n");
      std::exit(1);
    }
    d->model = std::make_unique<WorldModel>(*WorldModel::Create(NoMotionFilter(), std::move(*knowledge)));
    auto sink = [&](const avs::v1::Telemetry& t) {
      if (t.has_depth_points()) d->depth_frames.push_back(t);
      (void)d->model->Add(t);
    };
    (*sim)->DriveTo(7.5, 5.0, sink);
    (*sim)->DriveTo(7.5, 2.8, sink);
    (*sim)->DriveTo(8.2, 1.5, sink);
    d->last_stamp_s = (*sim)->stamp_s();
    const mapping::Vec2 in_kitchen{7.2, -3.5};  // world (8.2, 1.5)
    d->kitchen = d->model->room_regions().RoomAt(in_kitchen).value_or(0);
    return d;
  }();
  return *drive;
}

void BM_AddDepthPoints(benchmark::State& state) {
  Drive& drive = KitchenDrive();
  // The mapped model, fed the drive's frames again with fresh stamps.
  WorldModel& model = *drive.model;
  double& stamp = drive.last_stamp_s;
  size_t i = 0, points = 0;
  for (auto _ : state) {
    state.PauseTiming();
    avs::v1::Telemetry t = drive.depth_frames[i++ % drive.depth_frames.size()];
    stamp += 0.1;
    t.mutable_depth_points()->mutable_header()->mutable_stamp()->set_seconds(static_cast<int64_t>(stamp));
    t.mutable_depth_points()->mutable_header()->mutable_stamp()->set_nanos(
        static_cast<int32_t>((stamp - std::floor(stamp)) * 1e9));
    points += t.depth_points().point_count();
    state.ResumeTiming();
    auto r = model.Add(t);
    if (!r.ok()) state.SkipWithError(std::string(r.status().message()).c_str());
  }
  state.counters["points_per_frame"] = static_cast<double>(points) / static_cast<double>(state.iterations());
  state.counters["map_leaves"] = static_cast<double>(model.octree()->getNumLeafNodes());
}
BENCHMARK(BM_AddDepthPoints)->Unit(benchmark::kMillisecond)->Iterations(300);

void BM_RoomRegions(benchmark::State& state) {
  const Drive& drive = KitchenDrive();
  for (auto _ : state) {
    auto regions = RoomRegions::Compute(drive.model->mapper().grid(), drive.model->places());
    benchmark::DoNotOptimize(regions);
  }
  const mapping::CellBox& b = drive.model->mapper().grid().bounds();
  state.counters["grid_cells"] = static_cast<double>(b.width()) * b.height();
}
BENCHMARK(BM_RoomRegions)->Unit(benchmark::kMillisecond);

void BM_CropRoomOcTree(benchmark::State& state) {
  const Drive& drive = KitchenDrive();
  for (auto _ : state) {
    auto tree = drive.model->depth_map().CropRoom(drive.model->room_regions(), drive.kitchen, -0.1, 2.6);
    benchmark::DoNotOptimize(tree);
  }
}
BENCHMARK(BM_CropRoomOcTree)->Unit(benchmark::kMillisecond);

void BM_ExportOctoMap(benchmark::State& state) {
  const Drive& drive = KitchenDrive();
  size_t bytes = 0;
  for (auto _ : state) {
    auto tree = drive.model->depth_map().CropRoom(drive.model->room_regions(), drive.kitchen, -0.1, 2.6);
    if (tree == nullptr) {
      state.SkipWithError("no kitchen tree");
      break;
    }
    auto out = OcTreeToBinary(*tree);
    bytes = out.ok() ? out->size() : 0;
  }
  state.counters["bt_bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_ExportOctoMap)->Unit(benchmark::kMillisecond);

std::string ArchiveDir() {
  static const std::string dir =
      (std::filesystem::temp_directory_path() / ("avs_known_map_benchmark_" + std::to_string(getpid()))).string();
  return dir;
}

void BM_SaveKnownMap(benchmark::State& state) {
  const Drive& drive = KitchenDrive();
  for (auto _ : state) {
    if (absl::Status s = drive.model->SaveKnownMap(ArchiveDir()); !s.ok()) {
      state.SkipWithError(std::string(s.message()).c_str());
      break;
    }
  }
  uintmax_t bytes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(ArchiveDir())) bytes += entry.file_size();
  state.counters["archive_bytes"] = static_cast<double>(bytes);
  std::filesystem::remove_all(ArchiveDir());
}
BENCHMARK(BM_SaveKnownMap)->Unit(benchmark::kMillisecond);

void BM_LoadKnownMap(benchmark::State& state) {
  const Drive& drive = KitchenDrive();
  if (!drive.model->SaveKnownMap(ArchiveDir()).ok()) {
    state.SkipWithError("save failed");
    return;
  }
  auto knowledge = knowledge::LoadKnowledge();
  KnownMapStart start;
  start.X_map_base = {{7.2, -3.5}, 0.0};
  for (auto _ : state) {
    auto model = WorldModel::CreateWithKnownMap(NoMotionFilter(), *knowledge, std::nullopt, ArchiveDir(), start);
    if (!model.ok()) {
      state.SkipWithError(std::string(model.status().message()).c_str());
      break;
    }
    benchmark::DoNotOptimize(model);
  }
  std::filesystem::remove_all(ArchiveDir());
}
BENCHMARK(BM_LoadKnownMap)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace avs::offboard::world_model

BENCHMARK_MAIN();
