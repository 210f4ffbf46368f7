// Runs each search's executive (offboard/executive) on a thread of its own, over the robot's
// session (commands, results) and world model (place map, grid, OctoMaps), and records what
// it does in the SearchRegistry: every event, the progress figures and the terminal state.
//
// One search per robot at a time (SearchRegistry enforces it). A search ends when its
// executive returns, or from outside (CancelSearch, the time limit): the executive sees
// Ended() within its poll period, stops the robot and returns. Shutdown() ends every running
// search as FAILED (the server is going away) and joins the threads.
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "absl/status/status.h"
#include "avs/v1/search.pb.h"
#include "offboard/executive/executive.h"
#include "offboard/knowledge/knowledge.h"
#include "offboard/service/search_registry.h"
#include "offboard/service/session_registry.h"
#include "offboard/world_model/world_model.h"

namespace avs::offboard::app {

// Calls `fn` with the robot's world model locked; NOT_FOUND / FAILED_PRECONDITION if the
// robot has no model yet.
using ModelAccess = std::function<absl::Status(const std::string& robot_id,
                                               const std::function<absl::Status(world_model::WorldModel&)>& fn)>;

struct SearchRunnerOptions {
  executive::ExecutiveOptions executive;
  double command_ack_timeout_s = 2.0;
  // The executive plans drives and views on a costmap whose lethal radius is the robot's
  // radius plus most of its onboard safety margin (firmware_config/robot.yaml: 0.25 + 0.1 m;
  // the inflation penalty keeps paths centred), so the robot's own obstacle avoidance rarely
  // stops it short of a planned path, while 0.8 m doors stay passable. Beyond it, to the
  // whole margin, paths pass only where there is no way around (keep_clear_m, costmap.h).
  mapping::CostmapOptions costmap = {.robot_radius_m = 0.3, .keep_clear_m = 0.35};
};

class SearchRunner {
 public:
  SearchRunner(service::SessionRegistry* sessions, service::SearchRegistry* searches,
               std::optional<knowledge::Knowledge> knowledge, ModelAccess models, SearchRunnerOptions options = {});
  ~SearchRunner();

  // Whether Start would take the search: FAILED_PRECONDITION without knowledge,
  // INVALID_ARGUMENT for a target the knowledge does not know, UNAVAILABLE while shutting
  // down. A known-map search runs on whatever world model the robot has when its executive
  // starts: the server loads the saved map into it first (AvsServer).
  absl::Status CanStart(const avs::v1::Search& search) const;
  // Starts the executive of a RUNNING search (CanStart's errors).
  absl::Status Start(const avs::v1::Search& search);
  // An opportunistic detection in a robot's telemetry.
  void OnDetection(const std::string& robot_id, const avs::v1::Detection& detection);
  // Ends running searches and joins their threads.
  void Shutdown();

 private:
  class Environment;
  struct Running {
    std::unique_ptr<Environment> env;
    std::unique_ptr<executive::SearchExecutive> executive;
    std::thread thread;
    std::atomic<bool> done{false};
  };
  void Reap();

  service::SessionRegistry* const sessions_;
  service::SearchRegistry* const searches_;
  const std::optional<knowledge::Knowledge> knowledge_;
  const ModelAccess models_;
  const SearchRunnerOptions options_;
  std::atomic<bool> stopping_{false};
  std::mutex mu_;
  std::map<std::string, std::unique_ptr<Running>> running_;  // by search id
};

}  // namespace avs::offboard::app
