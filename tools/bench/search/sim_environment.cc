#include "tools/bench/search/sim_environment.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace avs::bench {

namespace executive = offboard::executive;

class SimSearchEnvironment::Span {
 public:
  explicit Span(SimSearchEnvironment* env) : env_(env), wall0_(WallNowS()), cpu0_(ThreadCpuNowS()) {}
  ~Span() {
    env_->wall_s_ += WallNowS() - wall0_;
    env_->cpu_s_ += ThreadCpuNowS() - cpu0_;
  }
  Span(const Span&) = delete;
  Span& operator=(const Span&) = delete;

 private:
  SimSearchEnvironment* env_;
  double wall0_, cpu0_;
};

SimSearchEnvironment::SimSearchEnvironment(BenchRobot* robot, offboard::world_model::WorldModel* model,
                                           offboard::mapping::CostmapOptions costmap, double time_limit_s,
                                           TrialProfile* profile)
    : robot_(robot),
      model_(model),
      costmap_options_(costmap),
      deadline_s_(robot->time_s() + time_limit_s),
      profile_(profile) {
  sink_ = [this](const avs::v1::Telemetry& t) {
    const double start = WallNowS();
    absl::StatusOr<std::optional<avs::v1::Transform2D>> correction = model_->Add(t);
    const double spent = WallNowS() - start;
    profile_->world_model_s += spent;
    if (t.has_laser_scan()) profile_->world_model_scans_s += spent;
    if (t.has_depth_points()) profile_->world_model_depth_s += spent;
    if (!correction.ok()) {
      ++counts_.telemetry_rejected;
    } else if (correction->has_value()) {
      robot_->SetMapToOdom(**correction);
    }
  };
}

void SimSearchEnvironment::StepOnce() { robot_->Step(sink_); }

absl::StatusOr<executive::WorldSnapshot> SimSearchEnvironment::Snapshot(bool with_costmap) {
  Span span(this);
  ScopedWallTimer timer(&profile_->world_model_s);
  ScopedWallTimer snapshots(&profile_->world_model_snapshots_s);
  const std::optional<offboard::mapping::Pose2> robot = model_->mapper().LatestX_map_base();
  if (!robot) return absl::FailedPreconditionError("no telemetry from the robot yet");
  executive::WorldSnapshot snap;
  snap.place_map = model_->place_map();
  snap.robot_x_m = robot->p.x;
  snap.robot_y_m = robot->p.y;
  snap.robot_yaw_rad = robot->yaw_rad;
  const offboard::mapping::MapToOdom& m = model_->mapper().map_to_odom();
  snap.map_to_odom.mutable_header()->set_frame_id("map");
  snap.map_to_odom.set_child_frame_id("odom");
  snap.map_to_odom.mutable_pose()->set_x(m.X_map_odom.p.x);
  snap.map_to_odom.mutable_pose()->set_y(m.X_map_odom.p.y);
  snap.map_to_odom.mutable_pose()->set_yaw(m.X_map_odom.yaw_rad);
  if (with_costmap) {
    const uint64_t scans = model_->mapper().stats().scans_inserted;
    const std::vector<offboard::mapping::CellIndex>& obstacles = model_->ObstacleCells();  // none unless on
    if (costmap_ == nullptr || scans != costmap_scans_ || obstacles != costmap_obstacles_) {
      absl::StatusOr<offboard::mapping::Costmap> built =
          offboard::mapping::Costmap::Build(model_->mapper().grid(), costmap_options_, nullptr, obstacles);
      if (!built.ok()) return built.status();
      costmap_ = std::make_shared<const offboard::mapping::Costmap>(std::move(*built));
      costmap_scans_ = scans;
      costmap_obstacles_ = obstacles;
    }
    snap.costmap = costmap_;
  }
  return snap;
}

absl::StatusOr<executive::RoomGeometry> SimSearchEnvironment::RoomGeometryOf(int64_t room_id) {
  Span span(this);
  ScopedWallTimer timer(&profile_->world_model_s);
  ScopedWallTimer snapshots(&profile_->world_model_snapshots_s);
  absl::StatusOr<offboard::views::RoomBounds> bounds = model_->RoomBoundsOf(room_id);
  if (!bounds.ok()) return bounds.status();
  const octomap::OcTree* tree = model_->RoomOcTree(room_id);
  if (tree == nullptr) return absl::FailedPreconditionError(absl::StrCat("room ", room_id, ": no 3-D data yet"));
  executive::RoomGeometry geometry;
  geometry.tree = std::make_shared<const octomap::OcTree>(*tree);
  geometry.bounds = *std::move(bounds);
  return geometry;
}

absl::StatusOr<uint64_t> SimSearchEnvironment::Send(avs::v1::Command command) {
  Span span(this);
  absl::StatusOr<uint64_t> id = robot_->Send(command);
  if (!id.ok()) ++counts_.commands_rejected;
  return id;
}

absl::StatusOr<avs::v1::CommandResult> SimSearchEnvironment::WaitResult(uint64_t command_id, double timeout_s) {
  Span span(this);
  if (!robot_->known_command(command_id)) return absl::NotFoundError(absl::StrCat("no command ", command_id));
  const double until = robot_->time_s() + std::max(0.0, timeout_s);
  while (true) {
    if (std::optional<avs::v1::CommandResult> r = robot_->TakeResult(command_id)) return *std::move(r);
    if (robot_->time_s() + 1e-9 >= until) {
      return absl::DeadlineExceededError(absl::StrCat("command ", command_id, " has not ended"));
    }
    StepOnce();
  }
}

void SimSearchEnvironment::Sleep(double seconds) {
  Span span(this);
  const double until = robot_->time_s() + std::max(0.0, seconds);
  while (robot_->time_s() + 1e-9 < until) StepOnce();
}

void SimSearchEnvironment::Emit(avs::v1::SearchEvent event) {
  if (event.has_decision()) ++counts_.decisions;
  if (event.has_action()) ++counts_.actions;
  if (event.has_detection()) ++counts_.detections;
  if (observer_) observer_(robot_->time_s(), robot_->X_world_base(), event);
}

}  // namespace avs::bench
