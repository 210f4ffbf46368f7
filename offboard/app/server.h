// The avs-server process assembled: gRPC server with RobotLink, SearchService,
// grpc.health.v1.Health and server reflection, plus the background ticker that
// expires timed-out searches. Used by server_main.cc and by in-process tests.
#pragma once

#include <atomic>
#include <memory>
#include <thread>

#include "absl/status/status.h"
#include "grpcpp/server.h"
#include "offboard/app/server_config.h"
#include "offboard/service/robot_link_service.h"
#include "offboard/service/search_registry.h"
#include "offboard/service/search_service.h"
#include "offboard/service/session_registry.h"

namespace avs::offboard::app {

class AvsServer {
 public:
  explicit AvsServer(ServerConfig config);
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

  const ServerConfig config_;
  service::SessionRegistry sessions_;
  service::SearchRegistry searches_;
  service::RobotLinkService robot_link_;
  service::SearchServiceImpl search_service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
  std::atomic<bool> stopping_{false};
  std::thread ticker_;
};

}  // namespace avs::offboard::app
