// Known maps for avs-bench's known-map trials (DESIGN.md §8; paper §VIII-B: after a
// run, the next search in the same building starts with the map of that run — "the
// case when the robot has a known map"; room categories are still inferred from
// observations, the beliefs start from the priors).
//
// Per world, one MAPPING RUN builds the archive before the world's known trials: the
// bench robot in the world without a target, the server's world model and the
// executive's FRONTIER method (nearest-frontier exploration, looking around at four
// headings at every stop) searching for a label that no object in the world has, so it
// explores until no frontier is left (EXHAUSTED; or its time limit). Its world model is
// then saved with WorldModel::SaveKnownMap (offboard/world_model/known_map.h) into
// OUT/maps/WORLD/. Why this and not a drive through the ground-truth rooms: it is a map
// an earlier run of this robot really makes — the stack's own mapping, places, doors and
// rooms, with the gaps and errors a run leaves (the paper's Fig. 10 (c) misses rooms) —
// the frontier search reaches every room it can find through its doors without knowing
// the floor, and its look-arounds show the depth camera the furniture of every room it
// enters (the 3-D map views are planned on). It reuses the trial code unchanged.
//
// Frame: the mapping run's mapper starts with map→odom = the world's robot.start (where
// its odometry starts), so the archive's map frame IS THE WORLD FRAME: a known trial's
// start pose in the map (KnownMapStart::X_map_base) is its start pose in the world, and
// what it reports is in world coordinates (trial.h).
//
// Reuse: OUT/maps/WORLD/bench_map.yaml records what made the archive (format version,
// the world's geometry fingerprint, method, label, seed, time limit, the 3-D map's
// resolution) and the mapping run's figures. An archive whose record matches the world
// and the options and that loads (LoadKnownMap) is reused; any other is rebuilt (a new
// archive is built aside and moved into place). Pure but for the files and the run.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "tools/bench/search/experiment.h"
#include "tools/bench/search/trial.h"

namespace avs::bench {

inline constexpr int kBenchKnownMapVersion = 1;
inline constexpr char kBenchKnownMapRecord[] = "bench_map.yaml";

struct MappingRunOptions {
  uint64_t seed = 1;           // the simulator's noise in the mapping run
  double time_limit_s = 3600;  // simulated
  // The mapping run's event observer for a world (may be empty, or return an empty one).
  std::function<SimSearchEnvironment::Observer(const std::string& world)> observer_for;
};

// The mapping run of a world's archive, as recorded in bench_map.yaml.
struct MappingRun {
  std::string method = "frontier";
  std::string label;  // the label searched for, absent from the world
  uint64_t seed = 1;
  double time_limit_s = 0;
  std::string outcome, reason;
  double trajectory_m = 0, time_s = 0, wall_s = 0;
  int views = 0;
  int places = 0, rooms = 0, doors = 0;
  uint64_t octomap_leaves = 0;
};

struct KnownMapInfo {
  std::string world;
  std::string dir;  // the archive: OUT/maps/WORLD
  bool reused = false;
  std::string rebuilt_because;  // when built: why no archive there could be reused
  MappingRun run;
  double wall_s = 0;  // wall time spent now: checking, and building if it was built
};

// A geometry fingerprint of the world: rooms, walls, doors, furniture, objects and the
// robot's start (16 hex digits).
std::string WorldFingerprint(const sim::World& world);

// The label the mapping run searches for: the first of the detector's labels (targets
// first) that no object of `world` has. NotFound if every one is in the world.
absl::StatusOr<std::string> MappingLabel(const sim::World& world, const TrialResources& resources);

// Whether `dir` holds an archive built for this world and these options that loads with
// the resources' world-model options: its record on success; else why not (NotFound:
// none there; FailedPrecondition: made for something else; InvalidArgument: a file that
// does not read, naming it).
absl::StatusOr<MappingRun> CheckKnownMap(const std::string& dir, const WorldEntry& world,
                                         const TrialResources& resources, const MappingRunOptions& options);

// The world's archive in `dir`: reused if CheckKnownMap accepts it, else built by a
// mapping run (which must map at least one room). Errors: the mapping run could not run
// or mapped no room, the archive could not be written.
absl::StatusOr<KnownMapInfo> EnsureKnownMap(const WorldEntry& world, const std::string& dir,
                                            const TrialResources& resources, const MappingRunOptions& options);

// For every known-map trial, its world's archive under `maps_dir`/WORLD (EnsureKnownMap
// once per world, worlds in parallel on up to `jobs` threads), set as the trial's
// known_map_dir. `log` (may be empty) hears about each world's map when it is ready.
absl::StatusOr<std::vector<KnownMapInfo>> PrepareKnownMaps(std::vector<TrialSpec>* trials,
                                                           const std::vector<WorldEntry>& worlds,
                                                           const std::string& maps_dir,
                                                           const TrialResources& resources,
                                                           const MappingRunOptions& options, int jobs,
                                                           const std::function<void(const KnownMapInfo&)>& log);

// The known maps for the summary: a markdown section and a JSON array.
std::string KnownMapsMarkdown(const std::vector<KnownMapInfo>& maps);
std::string KnownMapsJson(const std::vector<KnownMapInfo>& maps);

}  // namespace avs::bench
