// An experiment (DESIGN.md §8; paper §VIII-B): methods × worlds × targets ×
// start poses × placements × map modes, with the same start poses and target
// placements for every method and map mode, run in parallel.
//
// Episodes: one per (world, target, start index, placement index). Its seed
// (EpisodeSeed) draws the target's placement by the paper's rules (footnote 4:
// the cereal box only in kitchens, the stapler in offices or meeting rooms, the
// mug in any room but a corridor) with sim::SampleObjectPlacement, and seeds
// the simulator's noise; every method and map mode runs the same episodes.
// Start pose 0 is the world's robot.start (the paper's runs all start there);
// further ones are drawn per (world, start index) from the free space of the
// world's corridors (of any room if it has none), clear of obstacles by
// kStartClearanceM, with a random heading.
//
// Generated worlds (GenerateWorlds): the issue "the same table on at least 20
// generated worlds, so we know the method is not tuned to one floor" — office
// floors from tools/sim/worldgen, in-process and reproducible, each with the
// avs-worldgen command that regenerates it byte for byte.
//
// RunTrials runs trials on `jobs` threads, each trial on one thread (so its
// planner CPU time is its own); results come back in plan order. A trial that
// throws (OpenCV does) comes back as ERROR with the exception's message.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "tools/bench/search/trial.h"
#include "tools/sim/world/world.h"
#include "tools/sim/worldgen/worldgen.h"

namespace avs::bench {

inline constexpr double kStartClearanceM = 0.6;

struct WorldEntry {
  std::string name;
  std::shared_ptr<const sim::World> world;
  // Where it came from, for the summary: the file it was loaded from, or for a
  // generated world the avs-worldgen command that regenerates it. May be empty.
  std::string source{};
};

// Whether a placement drawn for an episode counts: OK, or why not.
using PlacementCheck =
    std::function<absl::Status(const WorldEntry& world, const sim::Pose2& start, const sim::ObjectSpec& placement)>;

struct ExperimentSpec {
  std::vector<Method> methods;
  std::vector<WorldEntry> worlds;
  std::vector<std::string> targets;  // object labels that are search targets
  int starts = 1;                    // start poses per world
  int placements = 1;                // target placements per (world, target, start)
  std::vector<MapMode> map_modes{MapMode::kUnknown};
  uint64_t seed = 1;
  double time_limit_s = 1800;  // simulated, per trial
  // Whether a drawn placement counts (e.g. SeeablePlacementCheck, trial.h: some
  // pose the robot can reach from the start lets its camera see the target).
  // A placement it refuses is drawn again from the episode's stream, up to
  // max_placement_draws times; empty: every placement the rules allow counts.
  PlacementCheck placement_check;
  int max_placement_draws = 50;
};

uint64_t EpisodeSeed(uint64_t base_seed, const std::string& world, const std::string& target, int start_index,
                     int placement_index);

// Start pose `index` of a world (0: robot.start). NotFound if no free spot with
// the clearance was found.
absl::StatusOr<sim::Pose2> StartPose(const sim::World& world, uint64_t base_seed, int index);

// Episodes left out because their target could not be placed by the paper's
// rules (e.g. a cereal box in a world without a kitchen), or no placement drawn
// passed the placement check, per (world, target).
struct SkippedEpisodes {
  std::string world, target;
  int episodes = 0;    // (start, placement) pairs left out
  std::string reason;  // the first one's
};

// Every trial of the experiment: for each episode (world, target, start,
// placement) every map mode and method, methods innermost. InvalidArgument for
// an empty list or a count < 1, an unknown or non-target label. When a target
// cannot be placed in a world: without `skipped`, NotFound (naming world and
// target); with it, those episodes are left out and recorded there (the plan
// may then be empty).
absl::StatusOr<std::vector<TrialSpec>> PlanTrials(const ExperimentSpec& spec,
                                                  std::vector<SkippedEpisodes>* skipped = nullptr);

// The placement check avs-bench uses: a target counts if the oracle could see it
// — some view ViewsOfTarget (oracle.h) finds with the resources' cameras and
// oracle options, on the world's ground-truth costmap, is reachable from the
// start (PlanNearestView). The rules alone also put a mug at the back of a
// bookcase's bottom shelf or a stapler in the middle of a wide table, where no
// method's camera can see it, so every method fails and the episode measures
// nothing; a target behind a closed door is refused the same way. Each world's
// costmap is built once and kept (thread-safe).
PlacementCheck SeeablePlacementCheck(const TrialResources& resources);

// How many generated worlds an experiment may ask for, and the room range:
// from 2 rooms the generator's default mix (worldgen::DefaultCategoryCounts)
// always has a kitchen and an office, so the paper's three targets can all be
// placed (cereal box: kitchen; stapler: office or meeting room; mug: any room
// but a corridor).
inline constexpr int kMaxGeneratedWorlds = 1000;
inline constexpr int kMinGeneratedRooms = 2;

// World i (0-based) of `count`: worldgen::GenerateWorld with
//   seed   = seed + i,
//   layout = layouts[i mod |layouts|],
//   rooms  = min_rooms + floor(frac(i / phi) * (max_rooms - min_rooms + 1)),
//            phi the golden ratio, in exact 64-bit integer arithmetic (Fibonacci
//            hashing): the counts spread evenly over the range for any count,
//            each layout gets small and large floors, and world i does not
//            depend on `count` (the first 5 of 20 are the worlds of count 5);
//   the default category mix, inner_room_fraction and appearance, the given
//   closed_door_fraction, and the generator's default name
//   gen_<layout>_k<rooms>_s<seed>.
struct GeneratedWorldsOptions {
  int count = 0;  // 0..kMaxGeneratedWorlds
  uint64_t seed = 1;
  int min_rooms = 8, max_rooms = 16;  // kMinGeneratedRooms <= min <= max <= worldgen::kMaxRooms
  std::vector<sim::worldgen::Layout> layouts = {sim::worldgen::Layout::kDoubleLoaded, sim::worldgen::Layout::kLShaped,
                                                sim::worldgen::Layout::kTwoCorridorsLobby};
  double closed_door_fraction = 0.0;  // [0, 1]; rooms behind closed doors are unreachable
};

struct GeneratedWorldEntry {
  WorldEntry entry;  // source = `regenerate`
  sim::worldgen::WorldGenOptions options;
  sim::worldgen::CategoryCounts counts;
  std::string yaml;        // the world file, byte-identical to what `regenerate` writes
  std::string regenerate;  // worldgen::RegenerateCommand
  std::vector<std::string> closed_doors;
  std::vector<std::string> unreachable_rooms;  // from the start, through open doors
};

// The options of world `index` by the rule above (options must be valid).
sim::worldgen::WorldGenOptions GeneratedWorldOptions(const GeneratedWorldsOptions& options, int index);
// InvalidArgument naming the option (count, rooms, layouts, closed_door_fraction)
// if one is out of range.
absl::Status ValidateGeneratedWorldsOptions(const GeneratedWorldsOptions& options);
// The `count` worlds, in order. InvalidArgument for bad options; the generator's
// errors otherwise, naming the world's index and seed.
absl::StatusOr<std::vector<GeneratedWorldEntry>> GenerateWorlds(const GeneratedWorldsOptions& options);

using TrialDone = std::function<void(const TrialResult& result, size_t finished, size_t total)>;
using ObserverFor = std::function<SimSearchEnvironment::Observer(size_t trial_index)>;
// `on_done` is called (serialised) as each trial finishes; `observer_for` (may
// be empty) gives each trial's event observer, called on the trial's thread.
std::vector<TrialResult> RunTrials(const std::vector<TrialSpec>& trials, const TrialResources& resources, int jobs,
                                   const TrialDone& on_done = nullptr, const ObserverFor& observer_for = nullptr);

}  // namespace avs::bench
