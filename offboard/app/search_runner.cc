#include "offboard/app/search_runner.h"

#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "offboard/service/robot_link_service.h"

namespace avs::offboard::app {

// The executive's window on one robot: its world model (copied out under the model's lock),
// its session (commands and results) and the search's record.
class SearchRunner::Environment final : public executive::SearchEnvironment {
 public:
  Environment(SearchRunner* runner, avs::v1::Search search) : runner_(runner), search_(std::move(search)) {}

  absl::StatusOr<executive::WorldSnapshot> Snapshot(bool with_costmap) override {
    executive::WorldSnapshot snap;
    std::optional<mapping::OccupancyGrid> grid;
    std::vector<mapping::CellIndex> obstacles;
    absl::Status s = runner_->models_(search_.robot_id(), [&](world_model::WorldModel& model) -> absl::Status {
      std::optional<mapping::Pose2> pose = model.mapper().LatestX_map_base();
      if (!pose) return absl::FailedPreconditionError("no odometry from the robot yet");
      snap.place_map = model.place_map();
      snap.robot_x_m = pose->p.x;
      snap.robot_y_m = pose->p.y;
      snap.robot_yaw_rad = pose->yaw_rad;
      const mapping::Pose2& X = model.mapper().map_to_odom().X_map_odom;
      snap.map_to_odom.mutable_header()->set_frame_id("map");
      snap.map_to_odom.set_child_frame_id("odom");
      snap.map_to_odom.mutable_pose()->set_x(X.p.x);
      snap.map_to_odom.mutable_pose()->set_y(X.p.y);
      snap.map_to_odom.mutable_pose()->set_yaw(X.yaw_rad);
      // Copied under the lock, inflated outside it: the robot's telemetry waits on this lock.
      if (with_costmap) {
        grid = model.mapper().grid();
        obstacles = model.ObstacleCells();  // what the depth camera saw above and below the laser
      }
      return absl::OkStatus();
    });
    if (!s.ok()) return s;
    if (grid) {
      absl::StatusOr<mapping::Costmap> costmap = mapping::Costmap::Build(*grid, runner_->options_.costmap, nullptr, obstacles);
      if (!costmap.ok()) return costmap.status();
      snap.costmap = std::make_shared<const mapping::Costmap>(std::move(*costmap));
    }
    return snap;
  }

  absl::StatusOr<executive::RoomGeometry> RoomGeometryOf(int64_t room_id) override {
    executive::RoomGeometry g;
    absl::Status s = runner_->models_(search_.robot_id(), [&](world_model::WorldModel& model) -> absl::Status {
      const octomap::OcTree* tree = model.RoomOcTree(room_id);
      if (tree == nullptr) return absl::FailedPreconditionError(absl::StrCat("room ", room_id, " has no OctoMap yet"));
      absl::StatusOr<views::RoomBounds> bounds = model.RoomBoundsOf(room_id);
      if (!bounds.ok()) return bounds.status();
      g.tree = std::make_shared<const octomap::OcTree>(*tree);
      g.bounds = std::move(*bounds);
      return absl::OkStatus();
    });
    if (!s.ok()) return s;
    return g;
  }

  absl::StatusOr<uint64_t> Send(avs::v1::Command command) override {
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::milliseconds(static_cast<int64_t>(runner_->options_.command_ack_timeout_s * 1e3));
    absl::StatusOr<avs::v1::CommandAck> ack =
        runner_->sessions_->SendCommand(search_.robot_id(), std::move(command), deadline);
    if (!ack.ok()) return ack.status();
    if (ack->status() != avs::v1::ACK_STATUS_ACCEPTED) {
      return absl::FailedPreconditionError(
          absl::StrCat("the robot rejected command ", ack->command_id(), ": ", avs::v1::AckStatus_Name(ack->status())));
    }
    return ack->command_id();
  }

  absl::StatusOr<avs::v1::CommandResult> WaitResult(uint64_t command_id, double timeout_s) override {
    return runner_->sessions_->WaitResult(
        search_.robot_id(), command_id,
        std::chrono::steady_clock::now() + std::chrono::microseconds(static_cast<int64_t>(timeout_s * 1e6)));
  }

  double NowS() override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }

  void Sleep(double seconds) override {
    std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int64_t>(seconds * 1e6)));
  }

  void Emit(avs::v1::SearchEvent event) override {
    const google::protobuf::Timestamp now = service::NowTimestamp();
    (void)runner_->searches_->Append(search_.search_id(), std::move(event), now);
    if (executive_ != nullptr) {
      (void)runner_->searches_->SetProgress(search_.search_id(), executive_->trajectory_m(),
                                            static_cast<uint32_t>(executive_->views()),
                                            static_cast<uint32_t>(executive_->decisions()));
    }
  }

  void ReportSearchedFraction(int64_t room_id, const std::string& label, double beta) override {
    (void)runner_->models_(search_.robot_id(), [&](world_model::WorldModel& model) {
      return model.SetSearchedFraction(room_id, label, beta);
    });
  }

  void ReportDeadEnd(int64_t placeholder_id) override {
    (void)runner_->models_(search_.robot_id(),
                           [&](world_model::WorldModel& model) { return model.MarkDeadEnd(placeholder_id); });
  }

  bool Ended() override {
    if (runner_->stopping_) return true;
    absl::StatusOr<avs::v1::Search> s = runner_->searches_->Get(search_.search_id());
    return !s.ok() || service::IsTerminal(s->state());
  }

  void set_executive(const executive::SearchExecutive* e) { executive_ = e; }

 private:
  SearchRunner* const runner_;
  const avs::v1::Search search_;
  const executive::SearchExecutive* executive_ = nullptr;
};

SearchRunner::SearchRunner(service::SessionRegistry* sessions, service::SearchRegistry* searches,
                           std::optional<knowledge::Knowledge> knowledge, ModelAccess models,
                           SearchRunnerOptions options)
    : sessions_(sessions),
      searches_(searches),
      knowledge_(std::move(knowledge)),
      models_(std::move(models)),
      options_(std::move(options)) {}

SearchRunner::~SearchRunner() { Shutdown(); }

absl::Status SearchRunner::CanStart(const avs::v1::Search& search) const {
  if (!knowledge_) return absl::FailedPreconditionError("the server has no knowledge loaded (--knowledge-dir)");
  if (knowledge_->FindObject(search.target_label()) < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("unknown target label '", search.target_label(), "': the knowledge has no such object"));
  }
  if (stopping_) return absl::UnavailableError("the server is shutting down");
  return absl::OkStatus();
}

absl::Status SearchRunner::Start(const avs::v1::Search& search) {
  if (absl::Status s = CanStart(search); !s.ok()) return s;
  Reap();
  auto running = std::make_unique<Running>();
  running->env = std::make_unique<Environment>(this, search);
  running->executive =
      std::make_unique<executive::SearchExecutive>(search, *knowledge_, running->env.get(), options_.executive);
  running->env->set_executive(running->executive.get());
  Running* r = running.get();
  {
    std::lock_guard<std::mutex> lock(mu_);
    running_[search.search_id()] = std::move(running);
  }
  r->thread = std::thread([this, r, search] {
    executive::SearchOutcome outcome = r->executive->Run();
    const google::protobuf::Timestamp now = service::NowTimestamp();
    (void)searches_->SetProgress(search.search_id(), outcome.trajectory_m, static_cast<uint32_t>(outcome.views),
                                 static_cast<uint32_t>(outcome.decisions),
                                 outcome.found ? &*outcome.found : nullptr);
    absl::StatusOr<avs::v1::Search> now_search = searches_->Get(search.search_id());
    if (now_search.ok() && !service::IsTerminal(now_search->state())) {
      avs::v1::SearchEvent why;
      why.mutable_decision()->set_trigger(absl::StrCat("search ended: ", outcome.reason));
      (void)searches_->Append(search.search_id(), std::move(why), now);
      (void)searches_->Finish(search.search_id(), stopping_ ? avs::v1::SEARCH_STATE_FAILED : outcome.state, now);
    }
    sessions_->SetActiveSearch(search.robot_id(), "");
    avs::v1::Command stop;
    stop.mutable_stop();
    (void)sessions_->PostCommand(search.robot_id(), stop);
    r->done = true;
  });
  return absl::OkStatus();
}

void SearchRunner::OnDetection(const std::string& robot_id, const avs::v1::Detection& detection) {
  std::lock_guard<std::mutex> lock(mu_);
  for (auto& [id, r] : running_) {
    if (!r->done && r->env != nullptr && searches_->ActiveSearch(robot_id) == id) r->executive->OnDetection(detection);
  }
}

void SearchRunner::Reap() {
  std::map<std::string, std::unique_ptr<Running>> finished;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto it = running_.begin(); it != running_.end();) {
      if (it->second->done) {
        finished.insert(running_.extract(it++));
      } else {
        ++it;
      }
    }
  }
  for (auto& [id, r] : finished) {
    if (r->thread.joinable()) r->thread.join();
  }
}

void SearchRunner::Shutdown() {
  stopping_ = true;
  std::map<std::string, std::unique_ptr<Running>> all;
  {
    std::lock_guard<std::mutex> lock(mu_);
    all.swap(running_);
  }
  for (auto& [id, r] : all) {
    if (r->thread.joinable()) r->thread.join();
  }
}

}  // namespace avs::offboard::app
