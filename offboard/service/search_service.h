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
// search as FAILED and is the StartSearch call's status.
using SearchStarter = std::function<absl::Status(const avs::v1::Search& search)>;

class SearchServiceImpl final : public avs::v1::SearchService::Service {
 public:
  SearchServiceImpl(SessionRegistry* sessions, SearchRegistry* searches, SearchServiceOptions options);

  void SetPlaceMapProvider(PlaceMapProvider provider) { place_maps_ = std::move(provider); }
  void SetOccupancyGridProvider(OccupancyGridProvider provider) { occupancy_grids_ = std::move(provider); }
  void SetOctoMapProvider(OctoMapProvider provider) { octomaps_ = std::move(provider); }
  void SetSearchStarter(SearchStarter starter) { starter_ = std::move(starter); }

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
};

// absl::Status -> grpc::Status with the same code and message.
grpc::Status ToGrpc(const absl::Status& status);

}  // namespace avs::offboard::service
