#include "tools/bench/search/trial.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "onboard/app/perception_pipeline.h"
#include "onboard/perception/object_models.h"
#include "tools/sim/world/diff_drive.h"
#include "tools/bench/search/json.h"

namespace avs::bench {
namespace {

std::string PoseJson(const sim::Pose2& p) {
  return JsonObject().Num("x", p.p.x).Num("y", p.p.y).Num("yaw", p.yaw_rad).str();
}

std::string PointJson(const std::array<double, 3>& p) {
  return JsonArray({JsonNumber(p[0]), JsonNumber(p[1]), JsonNumber(p[2])});
}

// [[x, y], ...] in millimetres' precision (a search's path has thousands of vertices).
std::string PathJson(const std::vector<sim::Vec2>& path) {
  std::string out = "[";
  for (size_t i = 0; i < path.size(); ++i) {
    if (i > 0) out += ",";
    if (std::isfinite(path[i].x) && std::isfinite(path[i].y)) {
      absl::StrAppendFormat(&out, "[%.3f,%.3f]", path[i].x, path[i].y);
    } else {
      out += "[null,null]";
    }
  }
  return out + "]";
}

std::string ProfileJson(const TrialProfile& p) {
  return JsonObject()
      .Num("setup_s", p.setup_s)
      .Num("sim_s", p.sim_s)
      .Num("laser_s", p.laser_s)
      .Num("render_s", p.render_s)
      .Num("detector_s", p.detector_s)
      .Num("world_model_s", p.world_model_s)
      .Num("world_model_scans_s", p.world_model_scans_s)
      .Num("world_model_depth_s", p.world_model_depth_s)
      .Num("world_model_snapshots_s", p.world_model_snapshots_s)
      .Num("executive_s", p.executive_s)
      .Num("executive_cpu_s", p.executive_cpu_s)
      .Num("total_s", p.total_s)
      .str();
}

}  // namespace

const char* MethodName(Method method) {
  switch (method) {
    case Method::kInformed:
      return "informed";
    case Method::kUninformed:
      return "uninformed";
    case Method::kFrontier:
      return "frontier";
    case Method::kOracle:
      return "oracle";
  }
  return "?";
}

std::optional<Method> ParseMethod(const std::string& name) {
  for (Method m : kAllMethods) {
    if (name == MethodName(m)) return m;
  }
  return std::nullopt;
}

std::string MethodNames() {
  std::vector<std::string> names;
  for (Method m : kAllMethods) names.push_back(MethodName(m));
  return absl::StrJoin(names, ", ");
}

avs::v1::SearchMethod ToProto(Method method) {
  switch (method) {
    case Method::kInformed:
      return avs::v1::SEARCH_METHOD_INFORMED;
    case Method::kUninformed:
      return avs::v1::SEARCH_METHOD_UNINFORMED;
    case Method::kFrontier:
      return avs::v1::SEARCH_METHOD_FRONTIER;
    case Method::kOracle:
      break;
  }
  return avs::v1::SEARCH_METHOD_UNSPECIFIED;
}

const char* MapModeName(MapMode mode) { return mode == MapMode::kKnown ? "known" : "unknown"; }

absl::StatusOr<TrialResources> LoadTrialResources(const std::string& robot_config_path,
                                                  const std::string& commonsense_path,
                                                  const std::string& learned_path) {
  TrialResources res;
  absl::StatusOr<onboard::app::RobotConfig> config = onboard::app::LoadRobotConfig(robot_config_path);
  if (!config.ok()) return config.status();
  res.robot = *std::move(config);
  absl::StatusOr<onboard::perception::ModelLibrary> models =
      onboard::perception::LoadModelLibrary(res.robot.perception.models_index);
  if (!models.ok()) {
    return absl::Status(models.status().code(),
                        absl::StrCat(res.robot.perception.models_index_where, ": ", models.status().message()));
  }
  absl::StatusOr<std::unique_ptr<onboard::perception::ObjectDetector>> detector =
      onboard::perception::ObjectDetector::Create(*models, res.robot.perception.detector);
  if (!detector.ok()) {
    return absl::Status(detector.status().code(),
                        absl::StrCat(robot_config_path, ": perception: ", detector.status().message()));
  }
  res.detector = std::move(*detector);
  // Landmarks on the RGB stream, as avs-onboard looks for them.
  absl::StatusOr<std::vector<std::string>> landmarks = onboard::app::LandmarkLabels(res.robot, *models);
  if (!landmarks.ok()) return landmarks.status();
  res.bench_robot.landmark_labels = *std::move(landmarks);
  absl::StatusOr<offboard::knowledge::Knowledge> knowledge =
      offboard::knowledge::LoadKnowledge(commonsense_path, learned_path);
  if (!knowledge.ok()) return knowledge.status();
  res.knowledge = *std::move(knowledge);
  absl::StatusOr<offboard::place_properties::PlaceClassifiers> classifiers =
      offboard::place_properties::LoadPlaceClassifiers("offboard/place_properties/models", res.knowledge);
  if (!classifiers.ok()) return classifiers.status();
  res.classifiers = std::move(*classifiers);
  res.executive.reward_s = kBenchRewardS;
  // Paths keep out of the band the robot's avoidance keeps clear where they can (costmap.h).
  res.world_model.costmap.keep_clear_m =
      std::min(res.robot.control.robot_radius_m + res.robot.control.safety_margin_m,
               res.world_model.costmap.inflation_radius_m);
  // The oracle sees, stands, drives and confirms as the executive does; it plans
  // on the truth inflated by the robot's own radius.
  res.oracle.camera = res.executive.views.camera;
  res.oracle.view_clearance_m = res.executive.view_clearance_m;
  res.oracle.drive_speed_mps = res.executive.drive_speed_mps;
  res.oracle.turn_rate_radps = res.executive.turn_rate_radps;
  res.oracle.goal_tolerance_m = res.executive.goal_tolerance_m;
  res.oracle.view_process_s = res.executive.view_process_s;
  res.oracle.detection_min_confidence = res.executive.detection_min_confidence;
  res.oracle.costmap = res.world_model.costmap;
  res.oracle.costmap.robot_radius_m = res.robot.control.robot_radius_m;
  res.oracle.costmap.inflation_radius_m =
      std::max(res.oracle.costmap.inflation_radius_m, res.oracle.costmap.robot_radius_m);
  res.oracle.body_height_m = sim::DiffDriveOptions{}.body_height_m;
  return res;
}

TrialResult RunTrial(const TrialSpec& spec, const TrialResources& resources,
                     const SimSearchEnvironment::Observer& observer, const WorldModelHook& after) {
  const double wall0 = WallNowS();
  TrialResult r;
  r.spec = spec;
  TrialProfile& profile = r.profile;
  auto error = [&](const absl::Status& s) {
    r.outcome = "ERROR";
    r.reason = std::string(s.message());
    profile.total_s = WallNowS() - wall0;
    return r;
  };
  // A known map for the server's world model (the oracle has none: it knows the world).
  const bool known = spec.map_mode == MapMode::kKnown && spec.method != Method::kOracle;
  if (known && spec.known_map_dir.empty()) {
    return error(absl::FailedPreconditionError("map mode 'known' needs the world's known map (known_maps.h)"));
  }
  if (spec.base_world == nullptr || resources.detector == nullptr) {
    return error(absl::InvalidArgumentError("trial without a world or a detector"));
  }
  // A placement without an id: no target at all (known_maps.h's mapping run; not for the oracle).
  const bool no_target = spec.placement.id.empty() && spec.method != Method::kOracle;
  absl::StatusOr<sim::World> world =
      no_target ? absl::StatusOr<sim::World>(*spec.base_world) : sim::WithObjects(*spec.base_world, {spec.placement});
  if (!world.ok()) return error(world.status());
  const int target = no_target ? -1 : world->FindObject(spec.placement.id);
  if (target < 0 && !no_target) return error(absl::InternalError("the placed target is not in the world"));
  if (target >= 0) {
    const sim::Object& object = world->objects()[static_cast<size_t>(target)];
    r.target_position = {object.X_map_object.p.x, object.X_map_object.p.y, object.z_m + 0.5 * object.size_m[2]};
  }

  onboard::app::RobotConfig config = resources.robot;
  config.sim.has_start = true;
  config.sim.start = {spec.start.p.x, spec.start.p.y, spec.start.yaw_rad};
  config.sim.seed = spec.seed;
  BenchRobotOptions robot_options = resources.bench_robot;
  // The oracle has no world model to feed: the depth stream would go nowhere.
  if (spec.method == Method::kOracle) {
    robot_options.stream_depth = false;
    robot_options.stream_rgb = false;
  }
  absl::StatusOr<std::unique_ptr<BenchRobot>> robot =
      BenchRobot::Create(config, &*world, resources.detector, robot_options, &profile);
  if (!robot.ok()) return error(robot.status());

  std::optional<avs::v1::Detection> found;
  if (spec.method == Method::kOracle) {
    profile.setup_s = WallNowS() - wall0;
    OracleTask task;
    task.world = &*world;
    task.target = target;
    task.label = spec.target;
    task.X_world_map = spec.start;
    task.cameras = config.cameras;
    task.time_limit_s = spec.time_limit_s;
    const OracleOutcome out = RunOracle(task, robot->get(), resources.oracle, observer, &profile);
    r.outcome = out.outcome;
    r.reason = out.reason;
    found = out.found;
    r.estimated_trajectory_m = out.estimated_trajectory_m;
    r.views = out.views;
    r.decisions = out.decisions;
  } else {
    // Known map: the archive's frame is the world frame, so the start pose is the start there.
    absl::StatusOr<offboard::world_model::WorldModel> model =
        known ? offboard::world_model::WorldModel::CreateWithKnownMap(
                    resources.world_model, resources.knowledge, resources.classifiers, spec.known_map_dir,
                    {.X_map_base = {{spec.start.p.x, spec.start.p.y}, spec.start.yaw_rad}})
              : offboard::world_model::WorldModel::Create(resources.world_model, resources.knowledge,
                                                          resources.classifiers);
    if (!model.ok()) return error(model.status());
    SimSearchEnvironment env(robot->get(), &*model, resources.world_model.costmap, spec.time_limit_s, &profile);
    env.SetObserver(observer);

    avs::v1::Search search;
    search.set_search_id(absl::StrCat("bench-", MethodName(spec.method), "-", spec.seed));
    search.set_robot_id(config.robot_id);
    search.set_target_label(spec.target);
    search.set_method(ToProto(spec.method));
    search.set_map_mode(known ? avs::v1::MAP_MODE_KNOWN : avs::v1::MAP_MODE_UNKNOWN);
    search.set_timeout_s(spec.time_limit_s);
    offboard::executive::SearchExecutive executive(search, resources.knowledge, &env, resources.executive);
    profile.setup_s = WallNowS() - wall0;

    const double run_wall0 = WallNowS(), run_cpu0 = ThreadCpuNowS();
    const offboard::executive::SearchOutcome out = executive.Run();
    const double run_wall = WallNowS() - run_wall0, run_cpu = ThreadCpuNowS() - run_cpu0;
    profile.executive_s = run_wall - env.wall_s();
    profile.executive_cpu_s = run_cpu - env.cpu_s();

    switch (out.state) {
      case avs::v1::SEARCH_STATE_FOUND:
        r.outcome = "FOUND";
        break;
      case avs::v1::SEARCH_STATE_EXHAUSTED:
        r.outcome = "EXHAUSTED";
        break;
      case avs::v1::SEARCH_STATE_CANCELLED:
      case avs::v1::SEARCH_STATE_TIMED_OUT:
        r.outcome = env.Ended() ? "TIMED_OUT" : "FAILED";
        break;
      default:
        r.outcome = "FAILED";
    }
    r.reason = out.reason;
    if (out.state == avs::v1::SEARCH_STATE_FOUND) found = out.found;
    r.estimated_trajectory_m = out.trajectory_m;
    r.views = out.views;
    r.decisions = out.decisions;
    r.telemetry_rejected = env.counts().telemetry_rejected;
    r.commands_rejected = env.counts().commands_rejected;
    if (after) after(*model);
  }

  r.found = found.has_value();
  if (r.found) {
    // Map frame = the robot's odometry frame at the start pose (a known map's: the world's).
    const sim::Pose2 X_world_map = known ? sim::Pose2{} : spec.start;
    const avs::v1::Vector3& p = found->position();
    const double c = std::cos(X_world_map.yaw_rad), s = std::sin(X_world_map.yaw_rad);
    r.found_position = std::array<double, 3>{X_world_map.p.x + c * p.x() - s * p.y(),
                                             X_world_map.p.y + s * p.x() + c * p.y(), p.z()};
    r.found_error_m = std::hypot((*r.found_position)[0] - r.target_position[0],
                                 (*r.found_position)[1] - r.target_position[1],
                                 (*r.found_position)[2] - r.target_position[2]);
    r.correct = r.found_error_m <= resources.found_tolerance_m;
  }
  r.trajectory_m = (*robot)->distance_travelled_m();
  r.trajectory = (*robot)->true_path();
  r.time_s = (*robot)->time_s();
  r.collisions = (*robot)->collisions();
  r.planner_cpu_s = profile.executive_cpu_s;
  r.camera_errors = (*robot)->camera_errors();
  profile.total_s = WallNowS() - wall0;
  return r;
}

std::string TrialJsonLine(const TrialResult& r) {
  const TrialSpec& s = r.spec;
  JsonObject o;
  o.Str("method", MethodName(s.method))
      .Str("world", s.world)
      .Str("target", s.target)
      .Str("map", MapModeName(s.map_mode))
      .Raw("seed", absl::StrCat(s.seed))  // unsigned 64-bit: as an int64 half of them would read negative
      .Int("start_index", s.start_index)
      .Raw("start", PoseJson(s.start))
      .Int("placement_index", s.placement_index)
      .Str("outcome", r.outcome)
      .Str("reason", r.reason)
      .Bool("found", r.found)
      .Bool("correct", r.correct)
      .Raw("target_position", PointJson(r.target_position));
  if (r.found_position) {
    o.Raw("found_position", PointJson(*r.found_position)).Num("found_error_m", r.found_error_m);
  } else {
    o.Null("found_position").Null("found_error_m");
  }
  o.Num("trajectory_m", r.trajectory_m)
      .Num("estimated_trajectory_m", r.estimated_trajectory_m)
      .Num("time_s", r.time_s)
      .Num("time_limit_s", s.time_limit_s)
      .Int("views", r.views)
      .Int("collisions", static_cast<int64_t>(r.collisions))
      .Int("decisions", r.decisions)
      .Num("planner_cpu_s", r.planner_cpu_s)
      .Int("telemetry_rejected", static_cast<int64_t>(r.telemetry_rejected))
      .Int("commands_rejected", static_cast<int64_t>(r.commands_rejected))
      .Int("camera_errors", static_cast<int64_t>(r.camera_errors))
      .Raw("trajectory", PathJson(r.trajectory))
      .Num("wall_s", r.profile.total_s)
      .Raw("profile", ProfileJson(r.profile));
  return o.str();
}

}  // namespace avs::bench
