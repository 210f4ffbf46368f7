// The executive's SearchEnvironment on simulated time (offboard/executive/executive.h):
// what avs-server does over a robot's session, done in-process against a
// BenchRobot and the server's own world model (offboard/world_model).
//
//   - Telemetry from the robot goes straight into the WorldModel; the map→odom
//     corrections it returns go back to the robot (as the server posts them).
//   - Snapshot: the place map with beliefs, the robot pose in the map frame
//     (the mapper's corrected odometry, not ground truth), map→odom and, when
//     asked, the inflated costmap of the current grid (built once per mapped scan).
//   - RoomGeometryOf: a copy of the room's OctoMap and its bounds.
//   - Send hands the command to the robot (accepted at once: no link latency).
//   - WaitResult and Sleep STEP THE SIMULATION, one control cycle at a time, up
//     to the timeout or until the result exists; NowS is simulated time. Nothing
//     here reads a clock that affects the search (wall time is only profiled).
//   - Ended: the trial's time limit (simulated seconds) has passed.
//
// Events are counted by kind (and may be forwarded to an observer). Not
// thread-safe: the executive calls in from the trial's thread only.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "offboard/executive/executive.h"
#include "offboard/mapping/costmap.h"
#include "offboard/world_model/world_model.h"
#include "tools/bench/search/bench_robot.h"
#include "tools/bench/search/profile.h"

namespace avs::bench {

struct EnvironmentCounts {
  uint64_t decisions = 0;  // Decision events (plans and notes)
  uint64_t actions = 0;
  uint64_t detections = 0;
  uint64_t telemetry_rejected = 0;  // by the world model
  uint64_t commands_rejected = 0;
};

class SimSearchEnvironment : public offboard::executive::SearchEnvironment {
 public:
  // Sees every event with the simulated time and the robot's true pose (world frame).
  using Observer = std::function<void(double now_s, const sim::Pose2& X_world_base, const avs::v1::SearchEvent&)>;

  // `robot`, `model` and `profile` must outlive the environment. `time_limit_s`:
  // simulated seconds from now after which Ended() is true.
  SimSearchEnvironment(BenchRobot* robot, offboard::world_model::WorldModel* model,
                       offboard::mapping::CostmapOptions costmap, double time_limit_s, TrialProfile* profile);

  absl::StatusOr<offboard::executive::WorldSnapshot> Snapshot(bool with_costmap) override;
  absl::StatusOr<offboard::executive::RoomGeometry> RoomGeometryOf(int64_t room_id) override;
  absl::StatusOr<uint64_t> Send(avs::v1::Command command) override;
  absl::StatusOr<avs::v1::CommandResult> WaitResult(uint64_t command_id, double timeout_s) override;
  double NowS() override { return robot_->time_s(); }
  void Sleep(double seconds) override;
  void Emit(avs::v1::SearchEvent event) override;
  void ReportSearchedFraction(int64_t room_id, const std::string& label, double beta) override {
    (void)model_->SetSearchedFraction(room_id, label, beta);
  }
  void ReportDeadEnd(int64_t placeholder_id) override { (void)model_->MarkDeadEnd(placeholder_id); }
  bool Ended() override { return robot_->time_s() >= deadline_s_; }

  void SetObserver(Observer observer) { observer_ = std::move(observer); }
  const EnvironmentCounts& counts() const { return counts_; }
  // Wall and thread-CPU seconds spent inside the methods above.
  double wall_s() const { return wall_s_; }
  double cpu_s() const { return cpu_s_; }

 private:
  // Times a public method (not re-entrant: they do not call each other).
  class Span;
  void StepOnce();

  BenchRobot* robot_;
  offboard::world_model::WorldModel* model_;
  const offboard::mapping::CostmapOptions costmap_options_;
  const double deadline_s_;
  TrialProfile* profile_;
  Observer observer_;
  EnvironmentCounts counts_;
  std::shared_ptr<const offboard::mapping::Costmap> costmap_;
  uint64_t costmap_scans_ = ~uint64_t{0};  // mapped scans the cached costmap is of
  std::vector<offboard::mapping::CellIndex> costmap_obstacles_;  // and the depth obstacles it holds
  BenchRobot::TelemetrySink sink_;
  double wall_s_ = 0, cpu_s_ = 0;
};

}  // namespace avs::bench
