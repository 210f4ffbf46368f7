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

namespace avs::bench {

inline constexpr double kStartClearanceM = 0.6;

struct WorldEntry {
  std::string name;
  std::shared_ptr<const sim::World> world;
};

struct ExperimentSpec {
  std::vector<Method> methods;
  std::vector<WorldEntry> worlds;
  std::vector<std::string> targets;  // object labels that are search targets
  int starts = 1;                    // start poses per world
  int placements = 1;                // target placements per (world, target, start)
  std::vector<MapMode> map_modes{MapMode::kUnknown};
  uint64_t seed = 1;
  double time_limit_s = 1800;  // simulated, per trial
};

// The paper's rooms for a target: where it may be placed.
std::function<bool(const sim::Room&)> PaperTargetRooms(sim::ObjectLabel target);

uint64_t EpisodeSeed(uint64_t base_seed, const std::string& world, const std::string& target, int start_index,
                     int placement_index);

// Start pose `index` of a world (0: robot.start). NotFound if no free spot with
// the clearance was found.
absl::StatusOr<sim::Pose2> StartPose(const sim::World& world, uint64_t base_seed, int index);

// Every trial of the experiment: for each episode (world, target, start,
// placement) every map mode and method, methods innermost. InvalidArgument for
// an empty list or a count < 1, an unknown or non-target label; NotFound (naming
// world and target) when a target cannot be placed in the world.
absl::StatusOr<std::vector<TrialSpec>> PlanTrials(const ExperimentSpec& spec);

using TrialDone = std::function<void(const TrialResult& result, size_t finished, size_t total)>;
using ObserverFor = std::function<SimSearchEnvironment::Observer(size_t trial_index)>;
// `on_done` is called (serialised) as each trial finishes; `observer_for` (may
// be empty) gives each trial's event observer, called on the trial's thread.
std::vector<TrialResult> RunTrials(const std::vector<TrialSpec>& trials, const TrialResources& resources, int jobs,
                                   const TrialDone& on_done = nullptr, const ObserverFor& observer_for = nullptr);

}  // namespace avs::bench
