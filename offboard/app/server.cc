#include "offboard/app/server.h"

#include <chrono>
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
  search_service_.SetSearchStarter([this](const avs::v1::Search& search) { return runner_.Start(search); });
}

absl::Status AvsServer::WithModel(const std::string& robot_id,
                                  const std::function<absl::Status(world_model::WorldModel&)>& fn) {
  std::shared_ptr<RobotModel> robot = FindRobotModel(robot_id);
  if (robot == nullptr) return absl::NotFoundError(absl::StrCat("no telemetry from robot '", robot_id, "' yet"));
  std::lock_guard<std::mutex> lock(robot->mu);
  if (!robot->model) return absl::FailedPreconditionError(absl::StrCat("robot '", robot_id, "' has no world model"));
  return fn(*robot->model);
}

void AvsServer::OnTelemetry(const std::string& robot_id, const avs::v1::Telemetry& telemetry) {
  if (telemetry.has_detection()) runner_.OnDetection(robot_id, telemetry.detection());
  if (telemetry.has_image() || telemetry.has_drive_state() || telemetry.has_safety_state()) return;
  std::shared_ptr<RobotModel> robot;
  {
    std::lock_guard<std::mutex> lock(models_mu_);
    std::shared_ptr<RobotModel>& slot = models_[robot_id];
    if (slot == nullptr) slot = std::make_shared<RobotModel>();
    robot = slot;
  }
  std::lock_guard<std::mutex> lock(robot->mu);
  if (!robot->model) {
    knowledge::Knowledge k;
    if (knowledge_) {
      k = *knowledge_;
    }
    absl::StatusOr<world_model::WorldModel> created = world_model::WorldModel::Create(
        {}, std::move(k), knowledge_ ? classifiers_ : std::nullopt);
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
