#include "tools/bench/search/experiment.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <map>
#include <mutex>
#include <random>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace avs::bench {
namespace {

// FNV-1a over the bytes, then SplitMix64 (a well-mixed 64-bit seed from a few fields).
uint64_t Mix(uint64_t h, const std::string& bytes) {
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  return h;
}

uint64_t SplitMix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

bool IsCorridor(const sim::Room& r) { return r.category == sim::RoomCategory::kCorridor; }

}  // namespace

uint64_t EpisodeSeed(uint64_t base_seed, const std::string& world, const std::string& target, int start_index,
                     int placement_index) {
  uint64_t h = 1469598103934665603ULL;
  h = Mix(h, world);
  h = Mix(h, "/" + target);
  h = Mix(h, absl::StrCat("/", start_index, "/", placement_index));
  return SplitMix(h ^ SplitMix(base_seed));
}

absl::StatusOr<sim::Pose2> StartPose(const sim::World& world, uint64_t base_seed, int index) {
  if (index == 0) return world.robot_start();
  std::vector<int> rooms;
  for (size_t i = 0; i < world.rooms().size(); ++i) {
    if (IsCorridor(world.rooms()[i])) rooms.push_back(static_cast<int>(i));
  }
  if (rooms.empty()) {
    for (size_t i = 0; i < world.rooms().size(); ++i) rooms.push_back(static_cast<int>(i));
  }
  double total_area = 0;
  for (int r : rooms) total_area += world.rooms()[static_cast<size_t>(r)].area_m2;
  std::mt19937_64 rng(EpisodeSeed(base_seed, world.name(), "start", index, 0));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const sim::HeightBand body{0.0, 1.5};
  for (int attempt = 0; attempt < 2000; ++attempt) {
    // A room by area, then a uniform point in its bounding box, kept if inside it.
    double pick = unit(rng) * total_area;
    int room = rooms.back();
    for (int r : rooms) {
      pick -= world.rooms()[static_cast<size_t>(r)].area_m2;
      if (pick <= 0) {
        room = r;
        break;
      }
    }
    const sim::Box2& b = world.rooms()[static_cast<size_t>(room)].bounds;
    const sim::Vec2 p{b.min.x + unit(rng) * (b.max.x - b.min.x), b.min.y + unit(rng) * (b.max.y - b.min.y)};
    const double yaw = (2 * unit(rng) - 1) * M_PI;
    if (world.RoomAt(p) != room) continue;
    if (world.obstacles().DistanceToNearest(p, body, kStartClearanceM) < kStartClearanceM) continue;
    return sim::Pose2{p, yaw};
  }
  return absl::NotFoundError(absl::StrCat("world '", world.name(), "': no start pose with ", kStartClearanceM,
                                          " m clearance found"));
}

absl::StatusOr<std::vector<TrialSpec>> PlanTrials(const ExperimentSpec& spec, std::vector<SkippedEpisodes>* skipped) {
  if (spec.methods.empty() || spec.worlds.empty() || spec.targets.empty() || spec.map_modes.empty()) {
    return absl::InvalidArgumentError("an experiment needs at least one method, world, target and map mode");
  }
  if (spec.starts < 1 || spec.placements < 1) {
    return absl::InvalidArgumentError("starts and placements must be >= 1");
  }
  if (spec.max_placement_draws < 1) return absl::InvalidArgumentError("max_placement_draws must be >= 1");
  if (!(spec.time_limit_s > 0) || !std::isfinite(spec.time_limit_s)) {
    return absl::InvalidArgumentError("the time limit must be a positive number of seconds");
  }
  std::vector<TrialSpec> trials;
  for (const WorldEntry& w : spec.worlds) {
    if (w.world == nullptr) return absl::InvalidArgumentError(absl::StrCat("world '", w.name, "' is not loaded"));
    for (const std::string& target : spec.targets) {
      const std::optional<sim::ObjectLabel> label = sim::ParseObjectLabel(target);
      if (!label || !sim::Info(*label).is_target) {
        return absl::InvalidArgumentError(absl::StrCat("'", target, "' is not a search target"));
      }
      for (int s = 0; s < spec.starts; ++s) {
        absl::StatusOr<sim::Pose2> start = StartPose(*w.world, spec.seed, s);
        if (!start.ok()) return start.status();
        for (int k = 0; k < spec.placements; ++k) {
          const uint64_t seed = EpisodeSeed(spec.seed, w.name, target, s, k);
          std::mt19937_64 rng(seed);
          absl::StatusOr<sim::ObjectSpec> placement =
              sim::SampleObjectPlacement(*w.world, *label, "target", sim::PaperTargetRooms(*label), rng);
          // Draws the check refuses are drawn again from the same stream.
          for (int draw = 1; placement.ok() && spec.placement_check; ++draw) {
            const absl::Status refused = spec.placement_check(w, *start, *placement);
            if (refused.ok()) break;
            if (draw >= spec.max_placement_draws) {
              placement = absl::NotFoundError(absl::StrCat("none of ", draw, " placements drawn passed the check (the last on ",
                                                           placement->on.value_or("a given position"), ": ", refused.message(), ")"));
              break;
            }
            placement = sim::SampleObjectPlacement(*w.world, *label, "target", sim::PaperTargetRooms(*label), rng);
          }
          if (!placement.ok()) {
            if (skipped == nullptr) {
              return absl::NotFoundError(absl::StrCat("world '", w.name, "': cannot place the ", target,
                                                      " by the paper's rules: ", placement.status().message()));
            }
            if (skipped->empty() || skipped->back().world != w.name || skipped->back().target != target) {
              skipped->push_back({w.name, target, 0, std::string(placement.status().message())});
            }
            ++skipped->back().episodes;
            continue;
          }
          for (MapMode mode : spec.map_modes) {
            for (Method method : spec.methods) {
              TrialSpec t;
              t.method = method;
              t.map_mode = mode;
              t.world = w.name;
              t.base_world = w.world;
              t.target = target;
              t.start_index = s;
              t.start = *start;
              t.placement_index = k;
              t.placement = *placement;
              t.seed = seed;
              t.time_limit_s = spec.time_limit_s;
              trials.push_back(std::move(t));
            }
          }
        }
      }
    }
  }
  return trials;
}

PlacementCheck SeeablePlacementCheck(const TrialResources& resources) {
  struct Cache {
    std::mutex mu;
    std::map<std::string, std::shared_ptr<const absl::StatusOr<offboard::mapping::Costmap>>> costmaps;
  };
  auto cache = std::make_shared<Cache>();
  const onboard::app::CameraConfig cameras = resources.robot.cameras;
  const OracleOptions options = resources.oracle;
  return [cache, cameras, options](const WorldEntry& w, const sim::Pose2& start,
                                   const sim::ObjectSpec& placement) -> absl::Status {
    if (w.world == nullptr) return absl::InvalidArgumentError(absl::StrCat("world '", w.name, "' is not loaded"));
    std::shared_ptr<const absl::StatusOr<offboard::mapping::Costmap>> costmap;
    {
      std::lock_guard<std::mutex> lock(cache->mu);
      auto& slot = cache->costmaps[w.name];
      // The target stands on furniture: the world without it has the same floor.
      if (slot == nullptr) {
        slot = std::make_shared<const absl::StatusOr<offboard::mapping::Costmap>>(GroundTruthCostmap(*w.world, options));
      }
      costmap = slot;
    }
    if (!costmap->ok()) return costmap->status();
    absl::StatusOr<sim::World> with = sim::WithObjects(*w.world, {placement});
    if (!with.ok()) return with.status();
    const int target = with->FindObject(placement.id);
    if (target < 0) return absl::InternalError("the placed target is not in the world");
    const std::vector<OracleView> views = ViewsOfTarget(*with, target, cameras, **costmap, options);
    if (views.empty()) {
      return absl::FailedPreconditionError(absl::StrFormat(
          "no pose within %.1f m lets the camera see one of its faces", options.camera.max_range_m));
    }
    absl::StatusOr<OraclePlan> plan = PlanNearestView(**costmap, views, start, {}, options);
    if (!plan.ok()) {
      return absl::FailedPreconditionError(
          absl::StrCat(views.size(), " poses see it, none reachable from the start: ", plan.status().message()));
    }
    return absl::OkStatus();
  };
}

absl::Status ValidateGeneratedWorldsOptions(const GeneratedWorldsOptions& o) {
  if (o.count < 0 || o.count > kMaxGeneratedWorlds) {
    return absl::InvalidArgumentError(
        absl::StrCat("count: must be in [0, ", kMaxGeneratedWorlds, "], got ", o.count));
  }
  if (o.min_rooms < kMinGeneratedRooms || o.max_rooms > sim::worldgen::kMaxRooms || o.min_rooms > o.max_rooms) {
    return absl::InvalidArgumentError(absl::StrCat("rooms: need ", kMinGeneratedRooms, " <= min <= max <= ",
                                                   sim::worldgen::kMaxRooms, ", got ", o.min_rooms, "..",
                                                   o.max_rooms));
  }
  if (o.layouts.empty()) return absl::InvalidArgumentError("layouts: at least one layout is needed");
  if (!(o.closed_door_fraction >= 0.0 && o.closed_door_fraction <= 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("closed_door_fraction: must be in [0, 1], got ", o.closed_door_fraction));
  }
  return absl::OkStatus();
}

sim::worldgen::WorldGenOptions GeneratedWorldOptions(const GeneratedWorldsOptions& o, int index) {
  // frac(i / phi) as a 64-bit fixed-point fraction: i * 2^64 / phi mod 2^64.
  const uint64_t frac = static_cast<uint64_t>(index) * 0x9E3779B97F4A7C15ULL;
  const uint64_t span = static_cast<uint64_t>(o.max_rooms - o.min_rooms + 1);  // <= 200
  sim::worldgen::WorldGenOptions w;
  w.seed = o.seed + static_cast<uint64_t>(index);
  w.layout = o.layouts[static_cast<size_t>(index) % o.layouts.size()];
  w.rooms = o.min_rooms + static_cast<int>(((frac >> 32) * span) >> 32);
  w.closed_door_fraction = o.closed_door_fraction;
  return w;
}

absl::StatusOr<std::vector<GeneratedWorldEntry>> GenerateWorlds(const GeneratedWorldsOptions& options) {
  if (absl::Status s = ValidateGeneratedWorldsOptions(options); !s.ok()) return s;
  std::vector<GeneratedWorldEntry> out;
  for (int i = 0; i < options.count; ++i) {
    GeneratedWorldEntry g;
    g.options = GeneratedWorldOptions(options, i);
    absl::StatusOr<sim::worldgen::GeneratedWorld> made = sim::worldgen::GenerateWorld(g.options);
    if (!made.ok()) {
      return absl::Status(made.status().code(), absl::StrCat("generated world ", i, " (seed ", g.options.seed,
                                                             "): ", made.status().message()));
    }
    g.counts = made->counts;
    g.regenerate = sim::worldgen::RegenerateCommand(g.options, g.counts);
    g.yaml = std::move(made->yaml);
    g.closed_doors = std::move(made->closed_doors);
    const std::vector<bool> reachable = sim::worldgen::RoomsReachableFromStart(made->world);
    for (size_t r = 0; r < reachable.size(); ++r) {
      if (!reachable[r]) g.unreachable_rooms.push_back(made->world.rooms()[r].id);
    }
    const std::string name = made->world.name();
    g.entry = {name, std::make_shared<const sim::World>(std::move(made->world)), g.regenerate};
    out.push_back(std::move(g));
  }
  return out;
}

std::vector<TrialResult> RunTrials(const std::vector<TrialSpec>& trials, const TrialResources& resources, int jobs,
                                   const TrialDone& on_done, const ObserverFor& observer_for) {
  std::vector<TrialResult> results(trials.size());
  std::atomic<size_t> next{0};
  std::mutex mu;
  size_t finished = 0;
  auto work = [&] {
    for (size_t i = next++; i < trials.size(); i = next++) {
      TrialResult r;
      try {
        r = RunTrial(trials[i], resources, observer_for ? observer_for(i) : nullptr);
      } catch (const std::exception& e) {  // e.g. cv::Exception: the batch goes on
        r = TrialResult{};
        r.spec = trials[i];
        r.outcome = "ERROR";
        r.reason = std::string("exception: ") + e.what();
      }
      std::lock_guard<std::mutex> lock(mu);
      results[i] = std::move(r);
      ++finished;
      if (on_done) on_done(results[i], finished, trials.size());
    }
  };
  const int n = std::clamp(jobs, 1, static_cast<int>(std::max<size_t>(1, trials.size())));
  std::vector<std::thread> threads;
  for (int j = 1; j < n; ++j) threads.emplace_back(work);
  work();
  for (std::thread& t : threads) t.join();
  return results;
}

}  // namespace avs::bench
