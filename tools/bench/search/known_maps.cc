#include "tools/bench/search/known_maps.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "onboard/common/config.h"
#include "tools/bench/search/json.h"
#include "tools/bench/search/profile.h"
#include "tools/sim/world/vocabulary.h"

namespace avs::bench {
namespace {

namespace fs = std::filesystem;

constexpr char kRecordFormat[] = "avs_bench_known_map";

uint64_t Fnv(uint64_t h, const std::string& bytes) {
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  return h;
}

std::string Num(double v) { return absl::StrFormat("%.6g,", v); }
std::string PoseText(const sim::Pose2& p) { return Num(p.p.x) + Num(p.p.y) + Num(p.yaw_rad); }

// What a reusable archive must have been made with (the rest of the record are figures).
struct RecordKey {
  std::string world, fingerprint, method, label;
  uint64_t seed = 0;
  double time_limit_s = 0, octree_resolution_m = 0;
};

RecordKey KeyFor(const WorldEntry& world, const std::string& label, const TrialResources& resources,
                 const MappingRunOptions& options) {
  return {world.name,   WorldFingerprint(*world.world), "frontier", label, options.seed, options.time_limit_s,
          resources.world_model.depth.octree.resolution_m};
}

std::string RecordText(const RecordKey& key, const MappingRun& run) {
  return absl::StrCat(
      "# avs-bench known map (tools/bench/search/known_maps.h): what made the archive in this folder.\n"
      "# An archive whose record does not match the bench's world and options is rebuilt.\n",
      "format: ", kRecordFormat, "\nversion: ", kBenchKnownMapVersion, "\nworld: ", JsonString(key.world),
      "\nworld_fingerprint: ", JsonString(key.fingerprint), "\noctree_resolution_m: ",
      absl::StrFormat("%.17g", key.octree_resolution_m), "\nmapping_run:\n  method: ", key.method,
      "\n  label: ", key.label, "\n  seed: ", key.seed, "\n  time_limit_s: ", absl::StrFormat("%.17g", key.time_limit_s),
      "\n  outcome: ", run.outcome, "\n  reason: ", JsonString(run.reason), "\n  trajectory_m: ",
      absl::StrFormat("%.3f", run.trajectory_m), "\n  time_s: ", absl::StrFormat("%.3f", run.time_s),
      "\n  wall_s: ", absl::StrFormat("%.3f", run.wall_s), "\n  views: ", run.views, "\n  places: ", run.places,
      "\n  rooms: ", run.rooms, "\n  doors: ", run.doors, "\n  octomap_leaves: ", run.octomap_leaves, "\n");
}

absl::StatusOr<std::pair<RecordKey, MappingRun>> ParseRecord(const std::string& path) {
  absl::StatusOr<common::ConfigDocument> doc = common::LoadConfigFile(path);
  if (!doc.ok()) return doc.status();
  common::ConfigReader r(*doc);
  std::string format;
  int version = 0;
  RecordKey key;
  MappingRun run;
  int64_t seed = 0, leaves = 0;
  r.Required("format", &format).Required("version", &version);
  if (r.ok() && format != kRecordFormat) r.Error("format", absl::StrCat("expected '", kRecordFormat, "'"));
  if (r.ok() && version != kBenchKnownMapVersion) {
    r.Error("version", absl::StrCat("record version ", version, "; this avs-bench writes ", kBenchKnownMapVersion));
  }
  r.Required("world", &key.world)
      .Required("world_fingerprint", &key.fingerprint)
      .Required("octree_resolution_m", &key.octree_resolution_m, common::Range::Positive());
  r.Section("mapping_run", true, [&](common::ConfigReader& m) {
    m.Required("method", &key.method)
        .Required("label", &key.label)
        .Required("seed", &seed, common::Range::AtLeast(0))
        .Required("time_limit_s", &key.time_limit_s, common::Range::Positive())
        .Required("outcome", &run.outcome)
        .Required("reason", &run.reason)
        .Required("trajectory_m", &run.trajectory_m, common::Range::AtLeast(0))
        .Required("time_s", &run.time_s, common::Range::AtLeast(0))
        .Required("wall_s", &run.wall_s, common::Range::AtLeast(0))
        .Required("views", &run.views, common::Range::AtLeast(0))
        .Required("places", &run.places, common::Range::AtLeast(0))
        .Required("rooms", &run.rooms, common::Range::AtLeast(0))
        .Required("doors", &run.doors, common::Range::AtLeast(0))
        .Required("octomap_leaves", &leaves, common::Range::AtLeast(0));
  });
  if (absl::Status s = r.Finish(); !s.ok()) return s;
  key.seed = static_cast<uint64_t>(seed);
  run.method = key.method;
  run.label = key.label;
  run.seed = key.seed;
  run.time_limit_s = key.time_limit_s;
  run.octomap_leaves = static_cast<uint64_t>(leaves);
  return std::pair{key, run};
}

absl::Status WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) return absl::InternalError(absl::StrCat(path, ": cannot write file"));
  return absl::OkStatus();
}

}  // namespace

std::string WorldFingerprint(const sim::World& world) {
  std::string text = world.name() + ";";
  for (const sim::Room& r : world.rooms()) {
    text += r.id + ":" + std::string(sim::Name(r.category)) + ":";
    for (const sim::Vec2& v : r.polygon) text += Num(v.x) + Num(v.y);
    text += ";";
  }
  for (const sim::Wall& w : world.walls()) text += Num(w.a.x) + Num(w.a.y) + Num(w.b.x) + Num(w.b.y) + ";";
  for (const sim::Door& d : world.doors()) text += d.id + ":" + Num(d.center.x) + Num(d.center.y) + Num(d.width_m) + ";";
  for (const sim::Furniture& f : world.furniture()) {
    text += f.id + ":" + std::string(sim::Name(f.type)) + ":" + PoseText(f.X_map_furniture) + Num(f.size_m[0]) +
            Num(f.size_m[1]) + Num(f.size_m[2]) + ";";
  }
  for (const sim::Object& o : world.objects()) {
    text += o.id + ":" + std::string(sim::Name(o.label)) + ":" + PoseText(o.X_map_object) + Num(o.z_m) + ";";
  }
  text += PoseText(world.robot_start());
  return absl::StrFormat("%016x", Fnv(1469598103934665603ULL, text));
}

absl::StatusOr<std::string> MappingLabel(const sim::World& world, const TrialResources& resources) {
  if (resources.detector == nullptr) return absl::FailedPreconditionError("no detector: no mapping run");
  std::vector<std::string> labels = resources.detector->labels();
  // Search targets first: a label the detector looks for at views in any search.
  std::stable_sort(labels.begin(), labels.end(), [](const std::string& a, const std::string& b) {
    const std::optional<sim::ObjectLabel> la = sim::ParseObjectLabel(a), lb = sim::ParseObjectLabel(b);
    return (la && sim::Info(*la).is_target) > (lb && sim::Info(*lb).is_target);
  });
  for (const std::string& label : labels) {
    const bool in_world = std::any_of(world.objects().begin(), world.objects().end(),
                                      [&](const sim::Object& o) { return sim::Name(o.label) == label; });
    if (!in_world) return label;
  }
  return absl::NotFoundError(absl::StrCat("world '", world.name(), "' has an object of every label the detector knows: "
                                          "no label to search for while mapping"));
}

absl::StatusOr<MappingRun> CheckKnownMap(const std::string& dir, const WorldEntry& world,
                                         const TrialResources& resources, const MappingRunOptions& options) {
  const std::string record_path = (fs::path(dir) / kBenchKnownMapRecord).string();
  std::error_code ec;
  if (!fs::exists(record_path, ec)) return absl::NotFoundError(absl::StrCat("no ", record_path));
  absl::StatusOr<std::pair<RecordKey, MappingRun>> record = ParseRecord(record_path);
  if (!record.ok()) return absl::InvalidArgumentError(record.status().message());
  absl::StatusOr<std::string> label = MappingLabel(*world.world, resources);
  if (!label.ok()) return label.status();
  const RecordKey want = KeyFor(world, *label, resources, options);
  const RecordKey& have = record->first;
  auto differs = [&](const std::string& what, const std::string& a, const std::string& b) {
    return absl::FailedPreconditionError(
        absl::StrCat(record_path, ": made for ", what, " ", a, ", the bench now wants ", b));
  };
  if (have.world != want.world) return differs("world", have.world, want.world);
  if (have.fingerprint != want.fingerprint) {
    return differs("a world of fingerprint", have.fingerprint, want.fingerprint + " (the world changed)");
  }
  if (have.method != want.method || have.label != want.label) {
    return differs("a mapping run", have.method + " for " + have.label, want.method + " for " + want.label);
  }
  if (have.seed != want.seed) return differs("seed", absl::StrCat(have.seed), absl::StrCat(want.seed));
  // A run that ended before its limit made the map a longer limit makes too.
  const MappingRun& run = record->second;
  const bool limit_mattered = run.outcome == "TIMED_OUT" || run.time_s > want.time_limit_s;
  if (have.time_limit_s != want.time_limit_s && limit_mattered) {
    return differs("time limit", absl::StrCat(have.time_limit_s, " s"), absl::StrCat(want.time_limit_s, " s"));
  }
  if (have.octree_resolution_m != want.octree_resolution_m) {
    return differs("3-D map cells of", absl::StrCat(have.octree_resolution_m, " m"),
                   absl::StrCat(want.octree_resolution_m, " m"));
  }
  absl::StatusOr<offboard::world_model::KnownMap> map = offboard::world_model::LoadKnownMap(
      dir, offboard::world_model::WorldModel::KnownMapOptionsFor(resources.world_model));
  if (!map.ok()) return absl::InvalidArgumentError(map.status().message());
  if (!map->places || map->places->rooms().empty()) {
    return absl::FailedPreconditionError(absl::StrCat(dir, ": the archive has no rooms"));
  }
  return record->second;
}

absl::StatusOr<KnownMapInfo> EnsureKnownMap(const WorldEntry& world, const std::string& dir,
                                            const TrialResources& resources, const MappingRunOptions& options) {
  const double wall0 = WallNowS();
  if (world.world == nullptr) return absl::InvalidArgumentError(absl::StrCat("world '", world.name, "' is not loaded"));
  KnownMapInfo info;
  info.world = world.name;
  info.dir = dir;
  absl::StatusOr<MappingRun> existing = CheckKnownMap(dir, world, resources, options);
  if (existing.ok()) {
    info.reused = true;
    info.run = *existing;
    info.wall_s = WallNowS() - wall0;
    return info;
  }
  info.rebuilt_because = std::string(existing.status().message());
  absl::StatusOr<std::string> label = MappingLabel(*world.world, resources);
  if (!label.ok()) return label.status();

  // The mapping run: frontier exploration of the world without a target, its map frame
  // the world frame (map→odom = the start, where the odometry starts).
  TrialSpec spec;
  spec.method = Method::kFrontier;
  spec.world = world.name;
  spec.base_world = world.world;
  spec.target = *label;
  spec.start = world.world->robot_start();
  spec.placement.id.clear();  // no target in the world
  spec.seed = options.seed;
  spec.time_limit_s = options.time_limit_s;
  TrialResources mapping = resources;
  const sim::Pose2& s = spec.start;
  mapping.world_model.mapper.initial_X_map_odom = {{s.p.x, s.p.y}, s.yaw_rad};
  const std::string temp = absl::StrCat(dir, ".building-", ::getpid());
  std::error_code ec;
  fs::remove_all(temp, ec);
  // Only a known map is ever replaced here (never another folder that happens to be there).
  if (fs::exists(dir, ec) && !fs::exists(fs::path(dir) / kBenchKnownMapRecord, ec) &&
      !fs::exists(fs::path(dir) / offboard::world_model::kKnownMapManifestName, ec) && !fs::is_empty(dir, ec)) {
    return absl::FailedPreconditionError(
        absl::StrCat(dir, " exists and is not a known map: refusing to replace it (choose another --maps-dir)"));
  }
  absl::Status saved = absl::UnknownError("the mapping run did not end");
  MappingRun run;
  const TrialResult r = RunTrial(spec, mapping, options.observer_for ? options.observer_for(world.name) : nullptr, [&](const offboard::world_model::WorldModel& model) {
    run.places = static_cast<int>(model.places().places().size());
    run.rooms = static_cast<int>(model.places().rooms().size());
    run.doors = static_cast<int>(model.places().doors().size());
    run.octomap_leaves = model.octree() != nullptr ? model.octree()->getNumLeafNodes() : 0;
    saved = model.SaveKnownMap(temp);
  });
  if (r.outcome == "ERROR") return absl::InternalError(absl::StrCat("mapping run of '", world.name, "': ", r.reason));
  if (!saved.ok()) return absl::InternalError(absl::StrCat("mapping run of '", world.name, "': ", saved.message()));
  if (run.rooms == 0) {
    fs::remove_all(temp, ec);
    return absl::InternalError(absl::StrCat("mapping run of '", world.name, "' mapped no room (", r.outcome, ": ",
                                            r.reason, ")"));
  }
  run.method = "frontier";
  run.label = *label;
  run.seed = options.seed;
  run.time_limit_s = options.time_limit_s;
  run.outcome = r.outcome;
  run.reason = r.reason;
  run.trajectory_m = r.trajectory_m;
  run.time_s = r.time_s;
  run.wall_s = r.profile.total_s;
  run.views = r.views;
  if (absl::Status w = WriteText((fs::path(temp) / kBenchKnownMapRecord).string(),
                                 RecordText(KeyFor(world, *label, resources, options), run));
      !w.ok()) {
    return w;
  }
  fs::remove_all(dir, ec);
  fs::create_directories(fs::path(dir).parent_path(), ec);
  fs::rename(temp, dir, ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot move the known map into ", dir, ": ", ec.message()));
  info.run = run;
  info.wall_s = WallNowS() - wall0;
  return info;
}

absl::StatusOr<std::vector<KnownMapInfo>> PrepareKnownMaps(std::vector<TrialSpec>* trials,
                                                           const std::vector<WorldEntry>& worlds,
                                                           const std::string& maps_dir,
                                                           const TrialResources& resources,
                                                           const MappingRunOptions& options, int jobs,
                                                           const std::function<void(const KnownMapInfo&)>& log) {
  std::vector<const WorldEntry*> needed;
  for (const WorldEntry& w : worlds) {
    const bool known = std::any_of(trials->begin(), trials->end(), [&](const TrialSpec& t) {
      return t.world == w.name && t.map_mode == MapMode::kKnown && t.method != Method::kOracle;
    });
    if (known) needed.push_back(&w);
  }
  std::vector<absl::StatusOr<KnownMapInfo>> maps(needed.size(), absl::UnknownError("not built"));
  std::atomic<size_t> next{0};
  std::mutex log_mu;
  auto work = [&] {
    for (size_t i = next++; i < needed.size(); i = next++) {
      maps[i] = EnsureKnownMap(*needed[i], (fs::path(maps_dir) / needed[i]->name).string(), resources, options);
      if (maps[i].ok() && log) {
        std::lock_guard<std::mutex> lock(log_mu);
        log(*maps[i]);
      }
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < std::min<int>(jobs, static_cast<int>(needed.size())); ++j) threads.emplace_back(work);
  work();
  for (std::thread& t : threads) t.join();
  std::vector<KnownMapInfo> out;
  for (absl::StatusOr<KnownMapInfo>& m : maps) {
    if (!m.ok()) return m.status();
    out.push_back(std::move(*m));
  }
  for (TrialSpec& t : *trials) {
    if (t.map_mode != MapMode::kKnown) continue;
    for (const KnownMapInfo& m : out) {
      if (m.world == t.world) t.known_map_dir = m.dir;
    }
  }
  return out;
}

std::string KnownMapsMarkdown(const std::vector<KnownMapInfo>& maps) {
  if (maps.empty()) return "";
  std::string md =
      "Known maps (one mapping run per world: the frontier method exploring the world without a target; "
      "known-map trials start from its saved map, tools/bench/search/known_maps.h):\n\n"
      "| world | archive | mapping run | trajectory m | time min | views | places | rooms | doors | mapping wall s | "
      "this run |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const KnownMapInfo& m : maps) {
    absl::StrAppendFormat(&md, "| %s | %s | %s (%s) | %.1f | %.1f | %d | %d | %d | %d | %.1f | %s |\n", m.world, m.dir,
                          m.run.outcome, m.run.label, m.run.trajectory_m, m.run.time_s / 60, m.run.views,
                          m.run.places, m.run.rooms, m.run.doors, m.run.wall_s,
                          m.reused ? absl::StrFormat("reused (%.1f s to check)", m.wall_s)
                                   : absl::StrFormat("built (%.1f s)", m.wall_s));
  }
  return md + "\n";
}

std::string KnownMapsJson(const std::vector<KnownMapInfo>& maps) {
  std::vector<std::string> items;
  for (const KnownMapInfo& m : maps) {
    JsonObject run;
    run.Str("method", m.run.method)
        .Str("label", m.run.label)
        .Str("outcome", m.run.outcome)
        .Str("reason", m.run.reason)
        .Num("trajectory_m", m.run.trajectory_m)
        .Num("time_s", m.run.time_s)
        .Num("wall_s", m.run.wall_s)
        .Int("views", m.run.views)
        .Int("places", m.run.places)
        .Int("rooms", m.run.rooms)
        .Int("doors", m.run.doors)
        .Int("octomap_leaves", static_cast<int64_t>(m.run.octomap_leaves));
    JsonObject o;
    o.Str("world", m.world).Str("dir", m.dir).Bool("reused", m.reused).Num("wall_s", m.wall_s).Raw("mapping_run",
                                                                                                  run.str());
    if (!m.reused) o.Str("rebuilt_because", m.rebuilt_because);
    items.push_back(o.str());
  }
  return JsonArray(items);
}

}  // namespace avs::bench
