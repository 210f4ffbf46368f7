// One benchmark trial (DESIGN.md §8): one search method, one world with one
// target placed on it, one start pose, run to its end in-process on simulated
// time — the robot (bench_robot.h), the server's world model and the search
// executive (offboard/executive) over SimSearchEnvironment — and what came of
// it: the outcome, the found object's position against the true one, the true
// path length, the simulated search time, views, collisions, decisions, the
// planner's CPU time and where the wall time went.
//
// Frames: the robot's map frame is its odometry frame at the start (the world
// model anchors the map there, knowing nothing of the world); the bench maps
// the found position into the world frame with the start pose to compare it
// with ground truth. Positions in results are world-frame metres.
//
// Methods: informed, uninformed and frontier run the server's SearchExecutive
// over the world model; oracle (oracle.h) knows the target's position and the
// robot's true pose, drives the shortest path to the nearest view that sees the
// target and runs PROCESSVIEW there — the lower bound. All drive the same
// BenchRobot and are measured the same way.
//
// RunTrial is thread-safe for distinct specs sharing one TrialResources (the
// detector is immutable, everything else is copied per trial).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "avs/v1/search.pb.h"
#include "offboard/executive/executive.h"
#include "offboard/knowledge/knowledge.h"
#include "offboard/place_properties/classifier.h"
#include "offboard/world_model/world_model.h"
#include "onboard/app/robot_config.h"
#include "onboard/perception/object_detector.h"
#include "tools/bench/search/bench_robot.h"
#include "tools/bench/search/oracle.h"
#include "tools/bench/search/profile.h"
#include "tools/bench/search/sim_environment.h"
#include "tools/sim/world/world.h"

namespace avs::bench {

enum class Method { kInformed, kUninformed, kFrontier, kOracle };
inline constexpr Method kAllMethods[] = {Method::kInformed, Method::kUninformed, Method::kFrontier, Method::kOracle};
const char* MethodName(Method method);
std::optional<Method> ParseMethod(const std::string& name);
// "informed, uninformed, frontier, oracle" (for messages).
std::string MethodNames();
// The executive's strategy; UNSPECIFIED for the oracle, which the executive does not run.
avs::v1::SearchMethod ToProto(Method method);

enum class MapMode { kUnknown, kKnown };
const char* MapModeName(MapMode mode);

struct TrialSpec {
  Method method = Method::kInformed;
  MapMode map_mode = MapMode::kUnknown;
  std::string world;                             // name, for results
  std::shared_ptr<const sim::World> base_world;  // without the target
  std::string target;                            // object label
  int start_index = 0;
  sim::Pose2 start;  // world frame
  int placement_index = 0;
  sim::ObjectSpec placement;  // the target, id "target" (id "": no target, known_maps.h's mapping run)
  // The episode's seed: drew the placement and seeds the simulator's noise. The
  // same for every method (and map mode) of one episode.
  uint64_t seed = 1;
  double time_limit_s = 1800;  // simulated
  // MapMode::kKnown: the known-map archive the world model starts from (known_maps.h
  // builds one per world). Its map frame is the world frame: the world model starts at
  // KnownMapStart::X_map_base = `start`, and found positions are world-frame as reported.
  std::string known_map_dir;
};

// The planner's R (§VII-B, c = Σ cost + R (1 − Π p)) for benchmark searches. The
// planner's default, 2000 s, makes the informed search give up at its start
// whenever the best single-room plan is unlikely — e.g. a cereal box behind a
// placeholder with p(kitchen) = 0.08: 0.064 · 2000 s < the 175 s the plan costs
// — which a search that is to find the object cannot do. 20000 s keeps
// searching while any room is worth a look; a larger R would make travel costs
// irrelevant to the choice between rooms.
inline constexpr double kBenchRewardS = 20000.0;

// Everything trials share (read-only while they run).
struct TrialResources {
  onboard::app::RobotConfig robot;
  std::shared_ptr<const onboard::perception::ObjectDetector> detector;
  offboard::knowledge::Knowledge knowledge;
  // The trained place classifiers (offboard/place_properties/models), as avs-server uses them.
  std::optional<offboard::place_properties::PlaceClassifiers> classifiers;
  offboard::executive::ExecutiveOptions executive;
  offboard::world_model::WorldModelOptions world_model;
  BenchRobotOptions bench_robot;
  // The oracle: the executive's camera model, view clearance, speeds and
  // detection threshold, the robot's radius and the server's cost ramp.
  OracleOptions oracle;
  // A FOUND search counts as a success when the reported position is within
  // this of the target's centre (3-D).
  double found_tolerance_m = 0.5;
};

struct TrialResult {
  TrialSpec spec;
  // FOUND, EXHAUSTED (nothing left worth searching), TIMED_OUT (the time limit),
  // FAILED (the executive gave up), ERROR (the trial could not be set up).
  std::string outcome;
  std::string reason;
  bool found = false;    // the executive reported the target found
  bool correct = false;  // ... within found_tolerance_m of the true position
  std::array<double, 3> target_position{};  // world frame, the object's centre
  std::optional<std::array<double, 3>> found_position;  // world frame
  double found_error_m = 0;                   // when found
  double trajectory_m = 0;           // true path length of the body
  // The body's true path, world frame: a vertex every BenchRobotOptions::path_sample_m.
  std::vector<sim::Vec2> trajectory;
  double estimated_trajectory_m = 0;  // what the executive measured from its pose estimates
  double time_s = 0;                 // simulated search time
  int views = 0;
  int decisions = 0;
  uint64_t collisions = 0;
  double planner_cpu_s = 0;  // thread CPU of the executive (the oracle's planning) outside the environment
  uint64_t telemetry_rejected = 0;
  uint64_t commands_rejected = 0;
  uint64_t camera_errors = 0;  // depth frames or views the cameras or detector failed on
  TrialProfile profile;
};

// The shared resources from files: the robot config (firmware_config/robot.yaml:
// geometry, limits, rates, cameras, detector options and its models), the
// detector built from its models, and the default knowledge; the executive's
// options are the defaults but for the planner's R (kBenchRewardS); the
// oracle's follow them and the robot config. Errors name the file (and line and
// key where the loaders do).
absl::StatusOr<TrialResources> LoadTrialResources(
    const std::string& robot_config_path,
    const std::string& commonsense_path = offboard::knowledge::kDefaultCommonsensePath,
    const std::string& learned_path = offboard::knowledge::kDefaultLearnedPath);

// Runs one trial. Errors (bad placement, robot or model that cannot be built, a
// known-map trial without a usable archive) come back as a result with outcome ERROR
// and the reason, not as a Status, so a batch keeps going. `observer` (may be empty)
// sees every SearchEvent; `after` (may be empty; not for the oracle) sees the world
// model once the search has ended (known_maps.h saves it).
using WorldModelHook = std::function<void(const offboard::world_model::WorldModel& model)>;
TrialResult RunTrial(const TrialSpec& spec, const TrialResources& resources,
                     const SimSearchEnvironment::Observer& observer = nullptr, const WorldModelHook& after = nullptr);

// The trial as one JSON object on one line (DESIGN.md §7: method, world, target,
// map, seed, found, trajectory_m, time_s, views, collisions, decisions,
// planner_cpu_s; and start, outcome, reason, positions, the true trajectory as
// [[x, y], ...] in millimetres' precision, profile).
std::string TrialJsonLine(const TrialResult& result);

}  // namespace avs::bench
