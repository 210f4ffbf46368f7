#include "offboard/app/server_config.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::app {

absl::Status ParseServerConfig(common::ConfigReader& r, ServerConfig* c) {
  using common::Range;
  r.Optional("listen_address", &c->listen_address)
      .Optional("auth_token", &c->auth_token)
      .Optional("auth_token_file", &c->auth_token_file)
      .Optional("max_message_bytes", &c->max_message_bytes, Range{1024, 1024.0 * 1024 * 1024})
      .Optional("heartbeat_period_s", &c->heartbeat_period_s, Range{0.01, 10})
      .Optional("heartbeat_timeout_s", &c->heartbeat_timeout_s, Range{0.05, 60})
      .Optional("command_ack_timeout_s", &c->command_ack_timeout_s, Range{0.01, 60})
      .Optional("shutdown_grace_s", &c->shutdown_grace_s, Range{0, 60})
      .Optional("knowledge_dir", &c->knowledge_dir)
      .Optional("place_classifiers_dir", &c->place_classifiers_dir)
      .Optional("maps_dir", &c->maps_dir);
  r.Section("tls", false, [&](common::ConfigReader& t) {
    t.Required("cert_file", &c->tls.cert_file).Required("key_file", &c->tls.key_file);
  });
  if (r.ok() && c->heartbeat_timeout_s <= c->heartbeat_period_s) {
    r.Error("heartbeat_timeout_s", "must be longer than heartbeat_period_s");
  }
  if (r.ok() && c->listen_address.empty()) r.Error("listen_address", "must not be empty");
  return r.Finish();
}

absl::StatusOr<ServerConfig> LoadServerConfig(const std::string& path) {
  AVS_ASSIGN_OR_RETURN(common::ConfigDocument doc, common::LoadConfigFile(path));
  ServerConfig config;
  common::ConfigReader reader(doc);
  AVS_RETURN_IF_ERROR(ParseServerConfig(reader, &config));
  return config;
}

bool IsLoopbackAddress(const std::string& host_port) {
  if (absl::StartsWith(host_port, "unix:")) return true;
  std::string host = host_port;
  if (absl::StartsWith(host, "[")) {
    host = host.substr(1, host.find(']') == std::string::npos ? std::string::npos : host.find(']') - 1);
  } else if (size_t colon = host.rfind(':'); colon != std::string::npos) {
    host = host.substr(0, colon);
  }
  return host == "localhost" || host == "::1" || absl::StartsWith(host, "127.");
}

namespace {
absl::StatusOr<std::string> ReadSmallFile(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::InvalidArgumentError(absl::StrCat(what, ": cannot read '", path, "'"));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}
}  // namespace

absl::Status FinalizeServerConfig(ServerConfig* c) {
  if (!IsLoopbackAddress(c->listen_address) && !c->tls.enabled()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "refusing to listen on non-loopback address '", c->listen_address,
        "' without TLS: configure tls.cert_file and tls.key_file (or --tls-cert/--tls-key), "
        "or listen on 127.0.0.1"));
  }
  if (c->tls.enabled()) {
    AVS_RETURN_IF_ERROR(ReadSmallFile(c->tls.cert_file, "tls.cert_file").status());
    AVS_RETURN_IF_ERROR(ReadSmallFile(c->tls.key_file, "tls.key_file").status());
  }
  if (!c->auth_token_file.empty()) {
    AVS_ASSIGN_OR_RETURN(std::string token, ReadSmallFile(c->auth_token_file, "auth_token_file"));
    c->auth_token = std::string(absl::StripAsciiWhitespace(token));
    if (c->auth_token.empty()) {
      return absl::InvalidArgumentError(absl::StrCat("auth_token_file '", c->auth_token_file, "' is empty"));
    }
  }
  if (c->heartbeat_timeout_s <= c->heartbeat_period_s) {
    return absl::InvalidArgumentError("heartbeat_timeout_s must be longer than heartbeat_period_s");
  }
  if (!c->maps_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(c->maps_dir, ec);
    if (ec || !std::filesystem::is_directory(c->maps_dir, ec)) {
      return absl::InvalidArgumentError(absl::StrCat("maps_dir: '", c->maps_dir, "' is not a directory and cannot be made one",
                                                     ec ? ": " + ec.message() : std::string()));
    }
    if (::access(c->maps_dir.c_str(), W_OK | X_OK) != 0) {
      return absl::InvalidArgumentError(absl::StrCat("maps_dir: '", c->maps_dir, "' is not writable"));
    }
  }
  return absl::OkStatus();
}

}  // namespace avs::offboard::app
