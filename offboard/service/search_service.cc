#include "offboard/service/search_service.h"

#include <chrono>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "offboard/service/auth.h"
#include "offboard/service/robot_link_service.h"
#include "onboard/common/proto_checks.h"

namespace avs::offboard::service {
namespace {

bool ValidLabel(const std::string& label) {
  if (label.empty() || label.size() > 64) return false;
  for (char c : label) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

grpc::Status Invalid(const std::string& message) {
  return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, message);
}

// A file name for the map_server YAML's image entry: no directories, nothing YAML would parse.
bool ValidImageName(const std::string& name) {
  if (name.empty() || name.size() > 255 || name == "." || name == "..") return false;
  for (char c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
          c == '-')) {
      return false;
    }
  }
  return true;
}

// StartSearch's known-map fields: required and well-formed with MAP_MODE_KNOWN, absent otherwise.
grpc::Status CheckKnownMapFields(const avs::v1::StartSearchRequest& r) {
  if (r.map_mode() != avs::v1::MAP_MODE_KNOWN) {
    if (!r.known_map().empty() || r.has_start_pose_map() || r.start_tolerance_m() != 0 ||
        r.start_tolerance_rad() != 0) {
      return Invalid("known_map, start_pose_map and start_tolerance_m/_rad are for map_mode MAP_MODE_KNOWN only");
    }
    return grpc::Status::OK;
  }
  if (r.known_map().empty()) {
    return Invalid("map_mode MAP_MODE_KNOWN needs known_map: the name of a map saved with SaveMap");
  }
  if (!IsValidMapName(r.known_map())) return Invalid(MapNameRule("known_map"));
  if (!r.has_start_pose_map()) {
    return Invalid("map_mode MAP_MODE_KNOWN needs start_pose_map: the robot's pose (x, y metres, yaw radians) in the "
                   "saved map's frame, as a ROS initial pose");
  }
  const avs::v1::Pose2D& p = r.start_pose_map();
  if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.yaw())) {
    return Invalid("start_pose_map must be finite (x, y metres, yaw radians)");
  }
  if (!std::isfinite(r.start_tolerance_m()) || r.start_tolerance_m() < 0 || r.start_tolerance_m() > 5) {
    return Invalid("start_tolerance_m must be in [0, 5] metres (0: the server's default)");
  }
  if (!std::isfinite(r.start_tolerance_rad()) || r.start_tolerance_rad() < 0 || r.start_tolerance_rad() > M_PI) {
    return Invalid("start_tolerance_rad must be in [0, pi] radians (0: the server's default)");
  }
  return grpc::Status::OK;
}

#define AVS_CHECK_AUTH(context)                                                    \
  if (grpc::Status auth = CheckBearerToken(*(context), options_.token); !auth.ok()) \
  return auth

}  // namespace

bool IsValidMapName(const std::string& name) {
  if (name.empty() || name.size() > 128 || name[0] == '.') return false;
  for (char c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
          c == '-')) {
      return false;
    }
  }
  return true;
}

std::string MapNameRule(const std::string& field) {
  return absl::StrCat(field, " must be a map name of 1-128 characters of [A-Za-z0-9_.-] not starting with '.' (no "
                             "directories), e.g. floor3_2024-05-01");
}

grpc::Status ToGrpc(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()), std::string(status.message()));
}

SearchServiceImpl::SearchServiceImpl(SessionRegistry* sessions, SearchRegistry* searches,
                                     SearchServiceOptions options)
    : sessions_(sessions), searches_(searches), options_(std::move(options)) {}

grpc::Status SearchServiceImpl::StartSearch(grpc::ServerContext* context, const avs::v1::StartSearchRequest* request,
                                            avs::v1::StartSearchResponse* response) {
  AVS_CHECK_AUTH(context);
  if (!ValidLabel(request->target_label())) {
    return Invalid("target_label must be 1-64 characters of [a-z0-9_], e.g. cereal_box");
  }
  if (!std::isfinite(request->timeout_s()) || request->timeout_s() < 0) {
    return Invalid("timeout_s must be a finite number >= 0");
  }
  if (!avs::v1::SearchMethod_IsValid(request->method()) || !avs::v1::MapMode_IsValid(request->map_mode())) {
    return Invalid("unknown method or map_mode");
  }
  if (grpc::Status known = CheckKnownMapFields(*request); !known.ok()) return known;
  if (!sessions_->IsConnected(request->robot_id())) {
    return grpc::Status(grpc::StatusCode::NOT_FOUND,
                        absl::StrCat("robot '", request->robot_id(), "' is not connected"));
  }
  absl::StatusOr<avs::v1::Search> search = searches_->Start(*request, NowTimestamp());
  if (!search.ok()) return ToGrpc(search.status());
  sessions_->SetActiveSearch(request->robot_id(), search->search_id());
  if (starter_) {
    absl::Status started = starter_(*search, *request);
    if (!started.ok()) {
      (void)searches_->Finish(search->search_id(), avs::v1::SEARCH_STATE_FAILED, NowTimestamp());
      sessions_->SetActiveSearch(request->robot_id(), "");
      return ToGrpc(started);
    }
  }
  *response->mutable_search() = *search;
  return grpc::Status::OK;
}

grpc::Status SearchServiceImpl::WatchSearch(grpc::ServerContext* context, const avs::v1::WatchSearchRequest* request,
                                            grpc::ServerWriter<avs::v1::WatchSearchResponse>* writer) {
  AVS_CHECK_AUTH(context);
  uint64_t next = std::max<uint64_t>(request->from_sequence(), 1);
  while (!context->IsCancelled()) {
    absl::StatusOr<WatchBatch> batch = searches_->Wait(
        request->search_id(), next, std::chrono::steady_clock::now() + std::chrono::milliseconds(200));
    if (!batch.ok()) return ToGrpc(batch.status());
    for (avs::v1::SearchEvent& event : batch->events) {
      next = event.sequence() + 1;
      avs::v1::WatchSearchResponse response;
      *response.mutable_event() = std::move(event);
      if (!writer->Write(response)) return grpc::Status::CANCELLED;
    }
    if (batch->ended) return grpc::Status::OK;
  }
  return grpc::Status::CANCELLED;
}

grpc::Status SearchServiceImpl::GetSearch(grpc::ServerContext* context, const avs::v1::GetSearchRequest* request,
                                          avs::v1::GetSearchResponse* response) {
  AVS_CHECK_AUTH(context);
  absl::StatusOr<avs::v1::Search> search = searches_->Get(request->search_id());
  if (!search.ok()) return ToGrpc(search.status());
  *response->mutable_search() = *search;
  return grpc::Status::OK;
}

grpc::Status SearchServiceImpl::CancelSearch(grpc::ServerContext* context, const avs::v1::CancelSearchRequest* request,
                                             avs::v1::CancelSearchResponse* response) {
  AVS_CHECK_AUTH(context);
  absl::StatusOr<avs::v1::Search> before = searches_->Get(request->search_id());
  if (!before.ok()) return ToGrpc(before.status());
  absl::StatusOr<avs::v1::Search> search = searches_->Cancel(request->search_id(), NowTimestamp());
  if (!search.ok()) return ToGrpc(search.status());
  if (!IsTerminal(before->state())) {
    sessions_->SetActiveSearch(search->robot_id(), "");
    avs::v1::Command stop;
    stop.mutable_stop();
    // Best effort: a disconnected robot has already stopped on its link watchdog.
    (void)sessions_->PostCommand(search->robot_id(), stop);
  }
  *response->mutable_search() = *search;
  return grpc::Status::OK;
}

grpc::Status SearchServiceImpl::GetPlaceMap(grpc::ServerContext* context, const avs::v1::GetPlaceMapRequest* request,
                                            avs::v1::GetPlaceMapResponse* response) {
  AVS_CHECK_AUTH(context);
  if (!sessions_->GetRobot(request->robot_id()).ok()) {
    return grpc::Status(grpc::StatusCode::NOT_FOUND, absl::StrCat("unknown robot '", request->robot_id(), "'"));
  }
  if (place_maps_) {
    absl::StatusOr<avs::v1::PlaceMap> map = place_maps_(request->robot_id());
    if (!map.ok()) return ToGrpc(map.status());
    *response->mutable_place_map() = std::move(*map);
  } else {
    response->mutable_place_map()->mutable_header()->set_frame_id("map");
  }
  return grpc::Status::OK;
}

grpc::Status SearchServiceImpl::ListRobots(grpc::ServerContext* context, const avs::v1::ListRobotsRequest*,
                                           avs::v1::ListRobotsResponse* response) {
  AVS_CHECK_AUTH(context);
  for (avs::v1::Robot& robot : sessions_->ListRobots()) *response->add_robots() = std::move(robot);
  return grpc::Status::OK;
}

grpc::Status SearchServiceImpl::SendCommand(grpc::ServerContext* context, const avs::v1::SendCommandRequest* request,
                                            avs::v1::SendCommandResponse* response) {
  AVS_CHECK_AUTH(context);
  const avs::v1::Command& command = request->command();
  if (command.action_case() == avs::v1::Command::ACTION_NOT_SET) return Invalid("command has no action");
  std::string bad_field;
  if (!common::AllFinite(command, &bad_field)) return Invalid("command field '" + bad_field + "' is not finite");
  if (!sessions_->IsConnected(request->robot_id())) {
    return grpc::Status(grpc::StatusCode::NOT_FOUND,
                        absl::StrCat("robot '", request->robot_id(), "' is not connected"));
  }
  auto deadline = context->deadline();
  const auto now_system = std::chrono::system_clock::now();
  auto wait = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options_.default_command_timeout_s));
  if (deadline < now_system + wait) {
    wait = std::chrono::duration_cast<std::chrono::steady_clock::duration>(deadline - now_system);
  }
  absl::StatusOr<avs::v1::CommandAck> ack =
      sessions_->SendCommand(request->robot_id(), command, std::chrono::steady_clock::now() + wait);
  if (!ack.ok()) return ToGrpc(ack.status());
  *response->mutable_ack() = *ack;
  return grpc::Status::OK;
}

grpc::Status SearchServiceImpl::CheckKnownRobot(const std::string& robot_id) const {
  if (robot_id.empty()) return Invalid("robot_id is required");
  if (!sessions_->GetRobot(robot_id).ok()) {
    return grpc::Status(grpc::StatusCode::NOT_FOUND, absl::StrCat("unknown robot '", robot_id, "'"));
  }
  return grpc::Status::OK;
}

grpc::Status SearchServiceImpl::GetOccupancyGrid(grpc::ServerContext* context,
                                                 const avs::v1::GetOccupancyGridRequest* request,
                                                 avs::v1::GetOccupancyGridResponse* response) {
  AVS_CHECK_AUTH(context);
  const std::string image_name = request->image_name().empty() ? "map.pgm" : request->image_name();
  if (!ValidImageName(image_name)) {
    return Invalid("image_name must be a file name of 1-255 characters of [A-Za-z0-9._-], e.g. floor.pgm");
  }
  if (grpc::Status known = CheckKnownRobot(request->robot_id()); !known.ok()) return known;
  if (!occupancy_grids_) return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION, "this server keeps no maps");
  absl::StatusOr<avs::v1::GetOccupancyGridResponse> grid = occupancy_grids_(request->robot_id(), image_name);
  if (!grid.ok()) return ToGrpc(grid.status());
  *response = std::move(*grid);
  return grpc::Status::OK;
}

grpc::Status SearchServiceImpl::GetOctoMap(grpc::ServerContext* context, const avs::v1::GetOctoMapRequest* request,
                                           avs::v1::GetOctoMapResponse* response) {
  AVS_CHECK_AUTH(context);
  if (request->room_id() > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
    return Invalid("room_id must be at most 2^63 - 1 (0: the whole map)");
  }
  if (grpc::Status known = CheckKnownRobot(request->robot_id()); !known.ok()) return known;
  if (!octomaps_) return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION, "this server keeps no maps");
  absl::StatusOr<avs::v1::GetOctoMapResponse> map =
      octomaps_(request->robot_id(), static_cast<int64_t>(request->room_id()));
  if (!map.ok()) return ToGrpc(map.status());
  *response = std::move(*map);
  return grpc::Status::OK;
}

grpc::Status SearchServiceImpl::SaveMap(grpc::ServerContext* context, const avs::v1::SaveMapRequest* request,
                                        avs::v1::SaveMapResponse* response) {
  AVS_CHECK_AUTH(context);
  if (!IsValidMapName(request->name())) return Invalid(MapNameRule("name"));
  if (grpc::Status known = CheckKnownRobot(request->robot_id()); !known.ok()) return known;
  if (!map_saver_) return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION, "this server keeps no maps");
  absl::StatusOr<avs::v1::SaveMapResponse> saved = map_saver_(*request);
  if (!saved.ok()) return ToGrpc(saved.status());
  *response = std::move(*saved);
  return grpc::Status::OK;
}

grpc::Status SearchServiceImpl::ListMaps(grpc::ServerContext* context, const avs::v1::ListMapsRequest*,
                                         avs::v1::ListMapsResponse* response) {
  AVS_CHECK_AUTH(context);
  if (!map_lister_) return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION, "this server keeps no maps");
  absl::StatusOr<avs::v1::ListMapsResponse> maps = map_lister_();
  if (!maps.ok()) return ToGrpc(maps.status());
  *response = std::move(*maps);
  return grpc::Status::OK;
}

}  // namespace avs::offboard::service
