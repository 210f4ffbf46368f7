#include "offboard/app/server_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace avs::offboard::app {
namespace {

using ::testing::HasSubstr;

absl::StatusOr<ServerConfig> Parse(const std::string& text) {
  auto doc = common::ParseConfigString(text, "server.yaml");
  if (!doc.ok()) return doc.status();
  ServerConfig config;
  common::ConfigReader reader(*doc);
  if (absl::Status s = ParseServerConfig(reader, &config); !s.ok()) return s;
  return config;
}

TEST(ServerConfigTest, ShippedDefaultsLoad) {
  auto config = LoadServerConfig("offboard/app/server.yaml");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->listen_address, "127.0.0.1:50051");
  EXPECT_TRUE(FinalizeServerConfig(&*config).ok());
}

TEST(ServerConfigTest, Loopback) {
  EXPECT_TRUE(IsLoopbackAddress("127.0.0.1:50051"));
  EXPECT_TRUE(IsLoopbackAddress("127.1.2.3:1"));
  EXPECT_TRUE(IsLoopbackAddress("localhost:50051"));
  EXPECT_TRUE(IsLoopbackAddress("[::1]:50051"));
  EXPECT_TRUE(IsLoopbackAddress("unix:/tmp/avs.sock"));
  EXPECT_FALSE(IsLoopbackAddress("0.0.0.0:50051"));
  EXPECT_FALSE(IsLoopbackAddress("[::]:50051"));
  EXPECT_FALSE(IsLoopbackAddress("192.168.1.4:50051"));
  EXPECT_FALSE(IsLoopbackAddress("robot-server:50051"));
}

TEST(ServerConfigTest, NonLoopbackWithoutTlsIsRefused) {
  ServerConfig config;
  config.listen_address = "0.0.0.0:50051";
  absl::Status s = FinalizeServerConfig(&config);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("without TLS"));
}

TEST(ServerConfigTest, BadValuesNameTheKey) {
  EXPECT_THAT(Parse("heartbeat_period_s: -1\n").status().message(),
              HasSubstr("server.yaml:1:21: heartbeat_period_s: expected a number in"));
  EXPECT_THAT(Parse("heartbeat_period_s: 1\nheartbeat_timeout_s: 0.5\n").status().message(),
              HasSubstr("heartbeat_timeout_s: must be longer than heartbeat_period_s"));
  EXPECT_THAT(Parse("tls: {cert_file: a.crt}\n").status().message(), HasSubstr("tls.key_file: missing required key"));
  EXPECT_THAT(Parse("listen: x\n").status().message(), HasSubstr("listen: unknown key"));
}

TEST(ServerConfigTest, MissingTokenFileIsAnError) {
  ServerConfig config;
  config.auth_token_file = "no/such/token";
  EXPECT_THAT(FinalizeServerConfig(&config).message(), HasSubstr("auth_token_file"));
}

TEST(ServerConfigTest, MapsDirIsCreatedAndMustBeADirectory) {
  EXPECT_TRUE(LoadServerConfig("offboard/app/server.yaml")->maps_dir.empty()) << "no maps unless asked for";
  const std::string root = ::testing::TempDir() + "/server_config_maps_" + std::to_string(getpid());
  std::filesystem::remove_all(root);
  auto config = Parse("maps_dir: " + root + "/maps\n");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->maps_dir, root + "/maps");
  ASSERT_TRUE(FinalizeServerConfig(&*config).ok());
  EXPECT_TRUE(std::filesystem::is_directory(root + "/maps"));
  std::ofstream(root + "/file") << "x";
  config->maps_dir = root + "/file";
  EXPECT_THAT(FinalizeServerConfig(&*config).message(), HasSubstr("maps_dir: '" + root + "/file' is not a directory"));
  EXPECT_THAT(Parse("maps_dir: [a]\n").status().message(), HasSubstr("maps_dir"));
  std::filesystem::remove_all(root);
}

}  // namespace
}  // namespace avs::offboard::app
