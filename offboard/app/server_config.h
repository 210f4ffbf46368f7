// avs-server configuration: the typed home of offboard/app/server.yaml and the
// flags that override it. Validation rules (DESIGN.md §10): the server listens on
// loopback unless TLS is configured; a non-loopback address without TLS is a
// configuration error (exit 2).
#pragma once

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "onboard/common/config.h"

namespace avs::offboard::app {

struct TlsConfig {
  std::string cert_file;  // PEM certificate chain
  std::string key_file;   // PEM private key
  bool enabled() const { return !cert_file.empty(); }
};

struct ServerConfig {
  // host:port; "127.0.0.1:0" picks a free port (the chosen one is printed).
  std::string listen_address = "127.0.0.1:50051";
  TlsConfig tls;
  // Bearer token for SearchService; empty disables authentication. Prefer
  // `auth_token_file` so the token does not sit in a config file.
  std::string auth_token;
  std::string auth_token_file;
  // Largest message accepted or sent, bytes; larger ones fail with RESOURCE_EXHAUSTED.
  int64_t max_message_bytes = 16 * 1024 * 1024;
  // RobotLink heartbeat period and the silence after which a robot counts as gone.
  double heartbeat_period_s = 0.1;
  double heartbeat_timeout_s = 1.0;
  // How long SendCommand waits for a robot's ack when the call sets no deadline.
  double command_ack_timeout_s = 2.0;
  // Grace period for in-flight calls on SIGINT/SIGTERM.
  double shutdown_grace_s = 1.0;
  // Default knowledge for the semantic model: commonsense.yaml and learned.yaml
  // in this folder (offboard/knowledge/README.md), relative to the working directory.
  std::string knowledge_dir = "offboard/knowledge";
  // Trained place-property classifiers (offboard/place_properties/README.md); empty: rooms
  // are categorised without shape, size and appearance evidence.
  std::string place_classifiers_dir = "offboard/place_properties/models";
  // Where SearchService.SaveMap writes maps and StartSearch with MAP_MODE_KNOWN reads them
  // (one known-map archive per map name, offboard/world_model/known_map.h), relative to the
  // working directory; created if missing. Empty (the default): the server keeps no maps,
  // and SaveMap, ListMaps and known-map searches are FAILED_PRECONDITION.
  std::string maps_dir;
};

// Parses a server config file (every key optional; unknown keys are errors).
absl::StatusOr<ServerConfig> LoadServerConfig(const std::string& path);
absl::Status ParseServerConfig(common::ConfigReader& reader, ServerConfig* config);

// Cross-field checks after flags are applied: loopback-or-TLS, readable TLS and
// token files (the token file's contents go to `auth_token`), heartbeat timeout
// longer than its period, a maps_dir that is (or can be made) a writable directory.
absl::Status FinalizeServerConfig(ServerConfig* config);

// True for 127.0.0.0/8, ::1, "localhost" and unix: sockets.
bool IsLoopbackAddress(const std::string& host_port);

}  // namespace avs::offboard::app
