// avs.v1.SearchService: the user-facing API (protos/avs/v1/search.proto).
//
// Every call checks the bearer token first (UNAUTHENTICATED without it when one is
// configured), validates its request (INVALID_ARGUMENT, NOT_FOUND, ...) and only
// then touches state. WatchSearch streams a search's history and then its live
// events until the search ends or the client goes away.
#pragma once

#include <functional>
#include <string>

#include "avs/v1/search.grpc.pb.h"
#include "offboard/service/search_registry.h"
#include "offboard/service/session_registry.h"

namespace avs::offboard::service {

struct SearchServiceOptions {
  std::string token;                    // empty: no authentication
  double default_command_timeout_s = 2.0;  // SendCommand wait when the call has no deadline
};

// Returns the robot's place map (mapping lives elsewhere); NOT_FOUND if unknown.
using PlaceMapProvider = std::function<absl::StatusOr<avs::v1::PlaceMap>(const std::string& robot_id)>;
// Map exports (GetOccupancyGrid, GetOctoMap), called for a known robot with a
// validated request: the robot's grid with its map_server files naming the image
// `image_name`; the OctoMap of `room_id` (0: the whole map). Their errors become
// the call's status: NotFound (unknown room), FailedPrecondition (no data yet).
using OccupancyGridProvider = std::function<absl::StatusOr<avs::v1::GetOccupancyGridResponse>(
    const std::string& robot_id, const std::string& image_name)>;
using OctoMapProvider =
    std::function<absl::StatusOr<avs::v1::GetOctoMapResponse>(const std::string& robot_id, int64_t room_id)>;

// Starts the search's executive once the search exists (RUNNING); an error ends the
// search as FAILED and is the StartSearch call's status. `request` is the validated
// StartSearch request (for MAP_MODE_KNOWN: its map, start pose and tolerances).
using SearchStarter =
    std::function<absl::Status(const avs::v1::Search& search, const avs::v1::StartSearchRequest& request)>;
// Saved maps (SaveMap, ListMaps), called with a validated request for a known robot; their
// errors become the call's status (search.proto lists them).
using MapSaver = std::function<absl::StatusOr<avs::v1::SaveMapResponse>(const avs::v1::SaveMapRequest& request)>;
using MapLister = std::function<absl::StatusOr<avs::v1::ListMapsResponse>()>;

// A saved map's name (SaveMapRequest.name, StartSearchRequest.known_map): 1-128 characters
// of [A-Za-z0-9_.-], not starting with '.' — a plain directory name (no '/', no "..",
// nothing hidden).
bool IsValidMapName(const std::string& name);
// The rule above, for messages about the field `field`.
std::string MapNameRule(const std::string& field);

class SearchServiceImpl final : public avs::v1::SearchService::Service {
 public:
  SearchServiceImpl(SessionRegistry* sessions, SearchRegistry* searches, SearchServiceOptions options);

  void SetPlaceMapProvider(PlaceMapProvider provider) { place_maps_ = std::move(provider); }
  void SetOccupancyGridProvider(OccupancyGridProvider provider) { occupancy_grids_ = std::move(provider); }
  void SetOctoMapProvider(OctoMapProvider provider) { octomaps_ = std::move(provider); }
  void SetSearchStarter(SearchStarter starter) { starter_ = std::move(starter); }
  void SetMapSaver(MapSaver saver) { map_saver_ = std::move(saver); }
  void SetMapLister(MapLister lister) { map_lister_ = std::move(lister); }

  grpc::Status StartSearch(grpc::ServerContext* context, const avs::v1::StartSearchRequest* request,
                           avs::v1::StartSearchResponse* response) override;
  grpc::Status WatchSearch(grpc::ServerContext* context, const avs::v1::WatchSearchRequest* request,
                           grpc::ServerWriter<avs::v1::WatchSearchResponse>* writer) override;
  grpc::Status GetSearch(grpc::ServerContext* context, const avs::v1::GetSearchRequest* request,
                         avs::v1::GetSearchResponse* response) override;
  grpc::Status CancelSearch(grpc::ServerContext* context, const avs::v1::CancelSearchRequest* request,
                            avs::v1::CancelSearchResponse* response) override;
  grpc::Status GetPlaceMap(grpc::ServerContext* context, const avs::v1::GetPlaceMapRequest* request,
                           avs::v1::GetPlaceMapResponse* response) override;
  grpc::Status ListRobots(grpc::ServerContext* context, const avs::v1::ListRobotsRequest* request,
                          avs::v1::ListRobotsResponse* response) override;
  grpc::Status SendCommand(grpc::ServerContext* context, const avs::v1::SendCommandRequest* request,
                           avs::v1::SendCommandResponse* response) override;
  grpc::Status GetOccupancyGrid(grpc::ServerContext* context, const avs::v1::GetOccupancyGridRequest* request,
                                avs::v1::GetOccupancyGridResponse* response) override;
  grpc::Status GetOctoMap(grpc::ServerContext* context, const avs::v1::GetOctoMapRequest* request,
                          avs::v1::GetOctoMapResponse* response) override;
  grpc::Status SaveMap(grpc::ServerContext* context, const avs::v1::SaveMapRequest* request,
                       avs::v1::SaveMapResponse* response) override;
  grpc::Status ListMaps(grpc::ServerContext* context, const avs::v1::ListMapsRequest* request,
                        avs::v1::ListMapsResponse* response) override;

 private:
  // INVALID_ARGUMENT for an empty id, NOT_FOUND for a robot without a session.
  grpc::Status CheckKnownRobot(const std::string& robot_id) const;

  SessionRegistry* const sessions_;
  SearchRegistry* const searches_;
  const SearchServiceOptions options_;
  PlaceMapProvider place_maps_;
  OccupancyGridProvider occupancy_grids_;
  OctoMapProvider octomaps_;
  SearchStarter starter_;
  MapSaver map_saver_;
  MapLister map_lister_;
};

// absl::Status -> grpc::Status with the same code and message.
grpc::Status ToGrpc(const absl::Status& status);

}  // namespace avs::offboard::service
