// The avs-server process assembled: gRPC server with RobotLink, SearchService,
// grpc.health.v1.Health and server reflection, plus the background ticker that
// expires timed-out searches. Used by server_main.cc and by in-process tests.
//
// One world model per robot, made on its first telemetry and guarded by its own mutex
// (the telemetry worker, the search's executive through ModelAccess and the map exports
// all take it). Saved maps (paper §VIII-B "known map") live in config.maps_dir
// (map_store.h): SaveMap writes a robot's model there; a MAP_MODE_KNOWN StartSearch
// replaces the robot's model by one started from a saved map (loaded outside the lock,
// swapped in under it) before the search's executive starts.
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "absl/status/status.h"
#include "grpcpp/server.h"
#include "offboard/app/map_store.h"
#include "offboard/app/search_runner.h"
#include "offboard/app/server_config.h"
#include "offboard/knowledge/knowledge.h"
#include "offboard/place_properties/classifier.h"
#include "offboard/world_model/world_model.h"
#include "offboard/service/robot_link_service.h"
#include "offboard/service/search_registry.h"
#include "offboard/service/search_service.h"
#include "offboard/service/session_registry.h"
#include "offboard/service/telemetry_dispatcher.h"

namespace avs::offboard::app {

class AvsServer {
 public:
  // `knowledge`: the semantic model's default knowledge; without it the server
  // still maps (place maps without beliefs).
  explicit AvsServer(ServerConfig config, std::optional<knowledge::Knowledge> knowledge = std::nullopt,
                     std::optional<place_properties::PlaceClassifiers> classifiers = std::nullopt);
  ~AvsServer();

  // Binds and starts serving. UNAVAILABLE if the address cannot be bound.
  absl::Status Start();
  // The bound port (useful with port 0).
  int port() const { return port_; }
  // Stops accepting calls; in-flight calls get the configured grace period.
  void Shutdown();

  service::SessionRegistry& sessions() { return sessions_; }
  service::SearchRegistry& searches() { return searches_; }

 private:
  void Tick();
  // Each robot's telemetry goes into its world model (map, place map, beliefs);
  // map→odom corrections go back to the robot.
  void OnTelemetry(const std::string& robot_id, const avs::v1::Telemetry& telemetry);
  absl::StatusOr<avs::v1::PlaceMap> PlaceMapOf(const std::string& robot_id);
  // Runs `fn` on the robot's world model under its lock (the executive's view of it).
  absl::Status WithModel(const std::string& robot_id, const std::function<absl::Status(world_model::WorldModel&)>& fn);

  struct RobotModel {
    std::mutex mu;
    std::optional<world_model::WorldModel> model;
  };

  // Map exports (SearchService.GetOccupancyGrid / GetOctoMap) from the robots'
  // world models; FailedPrecondition for a robot whose telemetry made no model yet.
  void WireMapExports();
  std::shared_ptr<RobotModel> FindRobotModel(const std::string& robot_id);
  absl::StatusOr<avs::v1::GetOccupancyGridResponse> OccupancyGridOf(const std::string& robot_id,
                                                                    const std::string& image_name);
  absl::StatusOr<avs::v1::GetOctoMapResponse> OctoMapOf(const std::string& robot_id, int64_t room_id);

  // Saved maps (SaveMap, ListMaps; MAP_MODE_KNOWN), in config_.maps_dir. The robot's model is
  // locked while its archive is written (its telemetry waits that long).
  absl::StatusOr<avs::v1::SaveMapResponse> SaveMapOf(const avs::v1::SaveMapRequest& request);
  absl::StatusOr<avs::v1::ListMapsResponse> ListSavedMaps() const;
  // A known-map search's start: the robot's world model replaced by one created from the
  // saved map at the request's start pose (WorldModel::CreateWithKnownMap; loaded outside
  // the robot model's lock, swapped in under it). Before the executive starts.
  absl::Status LoadKnownMapFor(const avs::v1::Search& search, const avs::v1::StartSearchRequest& request);
  // The robot's model slot, made if missing.
  std::shared_ptr<RobotModel> RobotModelSlot(const std::string& robot_id);

  const ServerConfig config_;
  const std::optional<knowledge::Knowledge> knowledge_;
  const std::optional<place_properties::PlaceClassifiers> classifiers_;
  // The world models' options, for every robot (defaults).
  const world_model::WorldModelOptions model_options_;
  std::unique_ptr<MapStore> maps_;  // null without a maps_dir
  std::mutex models_mu_;
  std::map<std::string, std::shared_ptr<RobotModel>> models_;
  service::SessionRegistry sessions_;
  service::SearchRegistry searches_;
  service::RobotLinkService robot_link_;
  service::SearchServiceImpl search_service_;
  SearchRunner runner_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
  std::atomic<bool> stopping_{false};
  std::thread ticker_;
  // Telemetry from the stream readers to OnTelemetry, per robot on its own worker,
  // so acks, results and heartbeats never wait behind a world-model update.
  // Declared last: its destructor still feeds the members above.
  service::TelemetryDispatcher telemetry_;
};

}  // namespace avs::offboard::app
