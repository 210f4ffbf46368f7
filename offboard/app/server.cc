#include "offboard/app/server.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/health_check_service_interface.h"
#include "grpcpp/security/server_credentials.h"
#include "grpcpp/server_builder.h"
#include "offboard/world_model/map_export.h"

namespace avs::offboard::app {
namespace {

absl::Status NoMapsDir() {
  return absl::FailedPreconditionError(
      "this server keeps no maps: start avs-server with --maps-dir DIR (or maps_dir in its config file)");
}

google::protobuf::Timestamp ToTimestamp(double seconds) {
  google::protobuf::Timestamp t;
  const double whole = std::floor(seconds);
  t.set_seconds(static_cast<int64_t>(whole));
  t.set_nanos(std::min(999999999, static_cast<int>((seconds - whole) * 1e9)));
  return t;
}

void SetPose(const mapping::Pose2& X, avs::v1::Pose2D* out) {
  out->set_x(X.p.x);
  out->set_y(X.p.y);
  out->set_yaw(X.yaw_rad);
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

AvsServer::AvsServer(ServerConfig config, std::optional<knowledge::Knowledge> knowledge,
                     std::optional<place_properties::PlaceClassifiers> classifiers)
    : config_(std::move(config)),
      knowledge_(std::move(knowledge)),
      classifiers_(std::move(classifiers)),
      robot_link_(&sessions_, {.heartbeat_period_s = config_.heartbeat_period_s,
                               .heartbeat_timeout_s = config_.heartbeat_timeout_s}),
      search_service_(&sessions_, &searches_,
                      {.token = config_.auth_token, .default_command_timeout_s = config_.command_ack_timeout_s}),
      runner_(&sessions_, &searches_, knowledge_,
              [this](const std::string& robot_id, const std::function<absl::Status(world_model::WorldModel&)>& fn) {
                return WithModel(robot_id, fn);
              },
              {.executive = {}, .command_ack_timeout_s = config_.command_ack_timeout_s}),
      telemetry_([this](const std::string& robot_id, const avs::v1::Telemetry& t) { OnTelemetry(robot_id, t); }) {
  sessions_.SetTelemetrySink(
      [this](const std::string& robot_id, const avs::v1::Telemetry& t) { telemetry_.Dispatch(robot_id, t); });
  search_service_.SetPlaceMapProvider([this](const std::string& robot_id) { return PlaceMapOf(robot_id); });
  WireMapExports();
  if (!config_.maps_dir.empty()) maps_ = std::make_unique<MapStore>(config_.maps_dir);
  search_service_.SetMapSaver([this](const avs::v1::SaveMapRequest& request) { return SaveMapOf(request); });
  search_service_.SetMapLister([this] { return ListSavedMaps(); });
  search_service_.SetSearchStarter(
      [this](const avs::v1::Search& search, const avs::v1::StartSearchRequest& request) -> absl::Status {
        if (absl::Status s = runner_.CanStart(search); !s.ok()) return s;
        if (search.map_mode() == avs::v1::MAP_MODE_KNOWN) {
          if (absl::Status s = LoadKnownMapFor(search, request); !s.ok()) return s;
        }
        return runner_.Start(search);
      });
}

absl::Status AvsServer::WithModel(const std::string& robot_id,
                                  const std::function<absl::Status(world_model::WorldModel&)>& fn) {
  std::shared_ptr<RobotModel> robot = FindRobotModel(robot_id);
  if (robot == nullptr) return absl::NotFoundError(absl::StrCat("no telemetry from robot '", robot_id, "' yet"));
  std::lock_guard<std::mutex> lock(robot->mu);
  if (!robot->model) return absl::FailedPreconditionError(absl::StrCat("robot '", robot_id, "' has no world model"));
  return fn(*robot->model);
}

std::shared_ptr<AvsServer::RobotModel> AvsServer::RobotModelSlot(const std::string& robot_id) {
  std::lock_guard<std::mutex> lock(models_mu_);
  std::shared_ptr<RobotModel>& slot = models_[robot_id];
  if (slot == nullptr) slot = std::make_shared<RobotModel>();
  return slot;
}

void AvsServer::OnTelemetry(const std::string& robot_id, const avs::v1::Telemetry& telemetry) {
  if (telemetry.has_detection()) runner_.OnDetection(robot_id, telemetry.detection());
  if (telemetry.has_image() || telemetry.has_drive_state() || telemetry.has_safety_state()) return;
  std::shared_ptr<RobotModel> robot = RobotModelSlot(robot_id);
  std::lock_guard<std::mutex> lock(robot->mu);
  if (!robot->model) {
    knowledge::Knowledge k;
    if (knowledge_) {
      k = *knowledge_;
    }
    absl::StatusOr<world_model::WorldModel> created = world_model::WorldModel::Create(
        model_options_, std::move(k), knowledge_ ? classifiers_ : std::nullopt);
    if (!created.ok()) {
      std::fprintf(stderr, "avs-server: %s: no world model: %s\n", robot_id.c_str(),
                   std::string(created.status().message()).c_str());
      return;
    }
    robot->model.emplace(std::move(*created));
  }
  // The model runs on this robot's stream thread: it keeps the robot's
  // telemetry in order, and a slow update only delays this robot.
  absl::StatusOr<std::optional<avs::v1::Transform2D>> correction = robot->model->Add(telemetry);
  if (correction.ok() && correction->has_value()) {
    avs::v1::ConnectResponse message;
    *message.mutable_map_to_odom() = **correction;
    (void)sessions_.Post(robot_id, std::move(message));
  }
}

absl::StatusOr<avs::v1::PlaceMap> AvsServer::PlaceMapOf(const std::string& robot_id) {
  std::shared_ptr<RobotModel> robot;
  {
    std::lock_guard<std::mutex> lock(models_mu_);
    auto it = models_.find(robot_id);
    if (it != models_.end()) robot = it->second;
  }
  avs::v1::PlaceMap empty;
  empty.mutable_header()->set_frame_id("map");
  if (robot == nullptr) return empty;
  std::lock_guard<std::mutex> lock(robot->mu);
  if (!robot->model) return empty;
  avs::v1::PlaceMap map = robot->model->place_map();
  for (const mapping::Pose2& X : robot->model->robot_path()) {
    avs::v1::Pose2D* q = map.add_robot_path();
    q->set_x(X.p.x);
    q->set_y(X.p.y);
    q->set_yaw(X.yaw_rad);
  }
  return map;
}

// --- Map exports (GetOccupancyGrid, GetOctoMap) ---

void AvsServer::WireMapExports() {
  search_service_.SetOccupancyGridProvider(
      [this](const std::string& robot_id, const std::string& image_name) {
        return OccupancyGridOf(robot_id, image_name);
      });
  search_service_.SetOctoMapProvider(
      [this](const std::string& robot_id, int64_t room_id) { return OctoMapOf(robot_id, room_id); });
}

std::shared_ptr<AvsServer::RobotModel> AvsServer::FindRobotModel(const std::string& robot_id) {
  std::lock_guard<std::mutex> lock(models_mu_);
  auto it = models_.find(robot_id);
  return it == models_.end() ? nullptr : it->second;
}

absl::StatusOr<avs::v1::GetOccupancyGridResponse> AvsServer::OccupancyGridOf(const std::string& robot_id,
                                                                             const std::string& image_name) {
  std::shared_ptr<RobotModel> robot = FindRobotModel(robot_id);
  if (robot == nullptr) return absl::FailedPreconditionError("no telemetry from this robot mapped yet");
  avs::v1::GetOccupancyGridResponse response;
  {
    std::lock_guard<std::mutex> lock(robot->mu);
    if (!robot->model) return absl::FailedPreconditionError("no telemetry from this robot mapped yet");
    absl::StatusOr<avs::v1::OccupancyGrid> grid = robot->model->ExportOccupancyGrid();
    if (!grid.ok()) return grid.status();
    *response.mutable_grid() = std::move(*grid);
  }
  absl::StatusOr<world_model::MapServerFiles> files = world_model::ToMapServerFiles(response.grid(), image_name);
  if (!files.ok()) return files.status();
  response.set_pgm(std::move(files->pgm));
  response.set_yaml(std::move(files->yaml));
  return response;
}

absl::StatusOr<avs::v1::GetOctoMapResponse> AvsServer::OctoMapOf(const std::string& robot_id, int64_t room_id) {
  std::shared_ptr<RobotModel> robot = FindRobotModel(robot_id);
  if (robot == nullptr) return absl::FailedPreconditionError("no telemetry from this robot mapped yet");
  std::lock_guard<std::mutex> lock(robot->mu);
  if (!robot->model) return absl::FailedPreconditionError("no telemetry from this robot mapped yet");
  return robot->model->ExportOctoMap(room_id);
}

// --- Saved maps (SaveMap, ListMaps, MAP_MODE_KNOWN) ---

absl::StatusOr<avs::v1::SaveMapResponse> AvsServer::SaveMapOf(const avs::v1::SaveMapRequest& request) {
  if (maps_ == nullptr) return NoMapsDir();
  std::shared_ptr<RobotModel> robot = FindRobotModel(request.robot_id());
  if (robot == nullptr) {
    return absl::FailedPreconditionError(
        absl::StrCat("no telemetry from robot '", request.robot_id(), "' mapped yet: no map to save"));
  }
  avs::v1::SaveMapResponse response;
  absl::StatusOr<SavedMapFiles> saved =
      maps_->Save(request.name(), request.overwrite(), [&](const std::string& dir) -> absl::Status {
        std::lock_guard<std::mutex> lock(robot->mu);
        if (!robot->model) {
          return absl::FailedPreconditionError(
              absl::StrCat("no telemetry from robot '", request.robot_id(), "' mapped yet: no map to save"));
        }
        const world_model::WorldModel& model = *robot->model;
        if (absl::Status s = model.SaveKnownMap(dir); !s.ok()) return s;
        response.set_places(static_cast<uint32_t>(model.places().places().size()));
        response.set_rooms(static_cast<uint32_t>(model.places().rooms().size()));
        response.set_doors(static_cast<uint32_t>(model.places().doors().size()));
        if (absl::StatusOr<avs::v1::OccupancyGrid> grid = model.ExportOccupancyGrid(); grid.ok()) {
          response.set_grid_width(grid->width());
          response.set_grid_height(grid->height());
          response.set_grid_resolution_m(grid->resolution_m());
          *response.mutable_header() = grid->header();
        }
        if (model.octree() != nullptr) response.set_octomap_leaves(model.octree()->getNumLeafNodes());
        if (std::optional<mapping::Pose2> pose = model.mapper().LatestX_map_base()) {
          SetPose(*pose, response.mutable_robot_pose_map());
        }
        return absl::OkStatus();
      });
  if (!saved.ok()) return saved.status();
  response.set_name(request.name());
  response.set_path(saved->path);
  for (const auto& [name, size] : saved->files) {
    avs::v1::SavedMapFile* f = response.add_files();
    f->set_name(name);
    f->set_size_bytes(size);
  }
  response.set_total_bytes(saved->total_bytes);
  response.set_replaced(saved->replaced);
  response.mutable_header()->set_frame_id("map");
  return response;
}

absl::StatusOr<avs::v1::ListMapsResponse> AvsServer::ListSavedMaps() const {
  if (maps_ == nullptr) return NoMapsDir();
  avs::v1::ListMapsResponse response;
  for (const SavedMapEntry& e : maps_->List()) {
    avs::v1::SavedMap* m = response.add_maps();
    m->set_name(e.name);
    m->set_total_bytes(e.total_bytes);
    if (!e.manifest.ok()) {
      m->set_error(std::string(e.manifest.status().message()));
      continue;
    }
    m->mutable_header()->set_frame_id("map");
    if (e.manifest->saved_stamp_s) *m->mutable_header()->mutable_stamp() = ToTimestamp(*e.manifest->saved_stamp_s);
    if (e.manifest->X_map_base_at_save) SetPose(*e.manifest->X_map_base_at_save, m->mutable_robot_pose_map());
  }
  return response;
}

absl::Status AvsServer::LoadKnownMapFor(const avs::v1::Search& search, const avs::v1::StartSearchRequest& request) {
  if (maps_ == nullptr) return NoMapsDir();
  world_model::KnownMapStart start;
  start.X_map_base = {{request.start_pose_map().x(), request.start_pose_map().y()}, request.start_pose_map().yaw()};
  if (request.start_tolerance_m() > 0) start.search_radius_m = request.start_tolerance_m();
  if (request.start_tolerance_rad() > 0) start.search_yaw_rad = request.start_tolerance_rad();
  // Loaded and set up outside the robot model's lock: the robot's telemetry keeps flowing.
  std::optional<world_model::WorldModel> model;
  absl::Status s = maps_->Read(search.known_map(), [&](const std::string& dir) -> absl::Status {
    absl::StatusOr<world_model::WorldModel> created = world_model::WorldModel::CreateWithKnownMap(
        model_options_, knowledge_ ? *knowledge_ : knowledge::Knowledge{}, knowledge_ ? classifiers_ : std::nullopt,
        dir, start);
    if (!created.ok()) {
      return absl::FailedPreconditionError(
          absl::StrCat("saved map '", search.known_map(), "' cannot be loaded: ", created.status().message()));
    }
    model.emplace(std::move(*created));
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  std::shared_ptr<RobotModel> robot = RobotModelSlot(search.robot_id());
  std::lock_guard<std::mutex> lock(robot->mu);
  robot->model.emplace(std::move(*model));
  std::fprintf(stderr, "avs-server: %s: world model replaced by saved map '%s' at (%.2f, %.2f, %.2f) for %s\n",
               search.robot_id().c_str(), search.known_map().c_str(), start.X_map_base.p.x, start.X_map_base.p.y,
               start.X_map_base.yaw_rad, search.search_id().c_str());
  return absl::OkStatus();
}

AvsServer::~AvsServer() { Shutdown(); }

absl::Status AvsServer::Start() {
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  std::shared_ptr<grpc::ServerCredentials> credentials;
  if (config_.tls.enabled()) {
    grpc::SslServerCredentialsOptions ssl;
    ssl.pem_key_cert_pairs.push_back({ReadFile(config_.tls.key_file), ReadFile(config_.tls.cert_file)});
    credentials = grpc::SslServerCredentials(ssl);
  } else {
    credentials = grpc::InsecureServerCredentials();
  }
  grpc::ServerBuilder builder;
  builder.AddListeningPort(config_.listen_address, credentials, &port_);
  builder.SetMaxReceiveMessageSize(static_cast<int>(config_.max_message_bytes));
  builder.SetMaxSendMessageSize(static_cast<int>(config_.max_message_bytes));
  // Keep the robot link alive through NATs and detect dead peers at the transport too.
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS, 1000);
  builder.RegisterService(&robot_link_);
  builder.RegisterService(&search_service_);
  server_ = builder.BuildAndStart();
  if (server_ == nullptr || port_ == 0) {
    server_.reset();
    return absl::UnavailableError(absl::StrCat("cannot listen on '", config_.listen_address,
                                               "' (address in use or not available)"));
  }
  auto* health = server_->GetHealthCheckService();
  health->SetServingStatus(true);
  health->SetServingStatus("avs.v1.RobotLink", true);
  health->SetServingStatus("avs.v1.SearchService", true);
  ticker_ = std::thread([this] { Tick(); });
  return absl::OkStatus();
}

void AvsServer::Tick() {
  while (!stopping_) {
    for (const std::string& id : searches_.ExpireTimeouts(service::NowTimestamp())) {
      absl::StatusOr<avs::v1::Search> search = searches_.Get(id);
      if (!search.ok()) continue;
      sessions_.SetActiveSearch(search->robot_id(), "");
      avs::v1::Command stop;
      stop.mutable_stop();
      (void)sessions_.PostCommand(search->robot_id(), stop);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

void AvsServer::Shutdown() {
  if (stopping_.exchange(true)) return;
  runner_.Shutdown();
  if (server_ != nullptr) {
    server_->GetHealthCheckService()->SetServingStatus(false);
    server_->Shutdown(std::chrono::system_clock::now() +
                      std::chrono::milliseconds(static_cast<int64_t>(config_.shutdown_grace_s * 1000)));
    server_->Wait();
  }
  telemetry_.Shutdown();  // no reader is left to queue more
  if (ticker_.joinable()) ticker_.join();
}

}  // namespace avs::offboard::app
