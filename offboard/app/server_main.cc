// avs-server: the offboard reasoning server (DESIGN.md §1). See --help.
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "offboard/app/server.h"
#include "offboard/place_properties/classifier.h"
#include "offboard/app/server_config.h"
#include "offboard/knowledge/knowledge.h"
#include "onboard/common/flags.h"

namespace {

int Run(int argc, char** argv) {
  using avs::offboard::app::ServerConfig;
  std::string config_path;
  ServerConfig flags_config;
  std::string listen, token, token_file, tls_cert, tls_key, port_file;
  int64_t max_message_bytes = 0;
  avs::common::FlagParser flags(
      "avs-server", "avs-server [--config FILE] [flags]",
      "Serves avs.v1.RobotLink (robots), avs.v1.SearchService (users), grpc.health.v1.Health and\n"
      "server reflection. Listens on loopback unless TLS is configured. SIGINT/SIGTERM shut it down cleanly.");
  flags.AddString("config", &config_path, "server config YAML (offboard/app/server.yaml documents every key)");
  flags.AddString("listen", &listen, "listen address host:port, overrides listen_address (port 0 = any free port)");
  flags.AddString("token", &token, "bearer token SearchService callers must present");
  flags.AddString("token-file", &token_file, "file holding the bearer token");
  flags.AddString("tls-cert", &tls_cert, "PEM certificate chain; enables TLS with --tls-key");
  flags.AddString("tls-key", &tls_key, "PEM private key");
  flags.AddInt("max-message-bytes", &max_message_bytes, "largest message accepted, bytes");
  flags.AddString("port-file", &port_file, "write the bound port to this file once serving");
  std::string knowledge_dir, classifiers_dir = "-";
  flags.AddString("place-classifiers-dir", &classifiers_dir,
                  "folder of the trained place classifiers, overrides place_classifiers_dir (\"\": none)");
  flags.AddString("knowledge-dir", &knowledge_dir,
                  "folder with commonsense.yaml and learned.yaml, overrides knowledge_dir (default offboard/knowledge)");
  std::string maps_dir;
  flags.AddString("maps-dir", &maps_dir,
                  "folder of saved maps (SearchService.SaveMap, known-map searches), overrides maps_dir; created if "
                  "missing (\"\": none; default: none, no maps)");
  int exit_code = 0;
  if (!flags.ParseFlagsOnly(argc, argv, &exit_code)) return exit_code;

  ServerConfig config;
  if (!config_path.empty()) {
    absl::StatusOr<ServerConfig> loaded = avs::offboard::app::LoadServerConfig(config_path);
    if (!loaded.ok()) {
      std::cerr << "avs-server: " << loaded.status().message() << "\n";
      return 2;
    }
    config = *loaded;
  }
  if (!listen.empty()) config.listen_address = listen;
  if (!knowledge_dir.empty()) config.knowledge_dir = knowledge_dir;
  if (classifiers_dir != "-") config.place_classifiers_dir = classifiers_dir;
  if (flags.WasSet("maps-dir")) config.maps_dir = maps_dir;
  if (!token.empty()) config.auth_token = token;
  if (!token_file.empty()) config.auth_token_file = token_file;
  if (!tls_cert.empty()) config.tls.cert_file = tls_cert;
  if (!tls_key.empty()) config.tls.key_file = tls_key;
  if (config.tls.cert_file.empty() != config.tls.key_file.empty()) {
    std::cerr << "avs-server: TLS needs both a certificate and a key\n";
    return 2;
  }
  if (flags.WasSet("max-message-bytes")) {
    if (max_message_bytes < 1024 || max_message_bytes > (int64_t{1} << 30)) {
      std::cerr << "avs-server: --max-message-bytes must be in [1024, 1073741824]\n";
      return 2;
    }
    config.max_message_bytes = max_message_bytes;
  }
  if (absl::Status s = avs::offboard::app::FinalizeServerConfig(&config); !s.ok()) {
    std::cerr << "avs-server: " << s.message() << "\n";
    return 2;
  }

  // Block the shutdown signals in every thread; the main thread waits for them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  absl::StatusOr<avs::offboard::knowledge::Knowledge> knowledge = avs::offboard::knowledge::LoadKnowledge(
      config.knowledge_dir + "/commonsense.yaml", config.knowledge_dir + "/learned.yaml");
  if (!knowledge.ok()) {
    std::cerr << "avs-server: default knowledge: " << knowledge.status().message()
              << " (run from the repo root, or set --knowledge-dir)\n";
    return 2;
  }
  std::optional<avs::offboard::place_properties::PlaceClassifiers> classifiers;
  if (!config.place_classifiers_dir.empty()) {
    absl::StatusOr<avs::offboard::place_properties::PlaceClassifiers> loaded =
        avs::offboard::place_properties::LoadPlaceClassifiers(config.place_classifiers_dir, *knowledge);
    if (!loaded.ok()) {
      std::cerr << "avs-server: place classifiers: " << loaded.status().message()
                << " (run from the repo root, set --place-classifiers-dir, or \"\" for none)\n";
      return 2;
    }
    classifiers = std::move(*loaded);
  }
  avs::offboard::app::AvsServer server(config, std::move(*knowledge), std::move(classifiers));
  if (absl::Status s = server.Start(); !s.ok()) {
    std::cerr << "avs-server: " << s.message() << "\n";
    return 1;
  }
  std::string host = config.listen_address.substr(0, config.listen_address.rfind(':'));
  std::cout << "avs-server listening on " << host << ":" << server.port()
            << (config.tls.enabled() ? " (TLS)" : "") << (config.auth_token.empty() ? "" : " (token required)")
            << (config.maps_dir.empty() ? "" : " (maps in " + config.maps_dir + ")") << std::endl;
  if (!port_file.empty()) {
    std::ofstream out(port_file + ".tmp");
    out << server.port() << "\n";
    out.close();
    std::rename((port_file + ".tmp").c_str(), port_file.c_str());
  }
  int signal = 0;
  sigwait(&signals, &signal);
  std::cout << "avs-server: " << (signal == SIGINT ? "SIGINT" : "SIGTERM") << ", shutting down" << std::endl;
  server.Shutdown();
  std::cout << "avs-server: stopped" << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return Run(argc, argv); }
