#include "onboard/app/robot_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace avs::onboard::app {
namespace {

using ::testing::HasSubstr;

// Writes `text` over the shipped config's text with one line replaced.
std::string Variant(const std::string& from, const std::string& to) {
  std::ifstream in("firmware_config/robot.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  s.replace(at, from.size(), to);
  const std::string path = (std::filesystem::temp_directory_path() / "avs_robot_config_test.yaml").string();
  std::ofstream(path) << s;
  return path;
}

TEST(RobotConfigTest, ShippedConfigLoads) {
  auto config = LoadRobotConfig("firmware_config/robot.yaml");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->robot_id, "avs-robot-1");
  EXPECT_EQ(config->backend, Backend::kSim);
  EXPECT_EQ(config->sim.world_file, "tools/sim/worlds/three_rooms.yaml");  // relative to the config's folder
  EXPECT_DOUBLE_EQ(config->control.rate_hz, 100);
  EXPECT_DOUBLE_EQ(config->control.link_timeout_s, 0.25);
  EXPECT_LE(config->link.reconnect_max_s, 2.0);
}

TEST(RobotConfigTest, ErrorsNameFileLineAndKey) {
  struct Case {
    std::string from, to, expected;
  } cases[] = {
      {"  rate_hz: 100", "  rate_hz: 5", ":25:12: control.rate_hz: expected a number in [10, 1000], got 5"},
      {"  rate_hz: 100", "  rate_hz: fast", "control.rate_hz: expected a finite number, got 'fast'"},
      {"  backend: sim", "  backend: warp", "hardware.backend: expected one of {real, sim, replay}, got 'warp'"},
      {"  rate_hz: 100", "  rate_hz: 100\n  rate_hz_typo: 1", "control.rate_hz_typo: unknown key"},
      {"  wheel_radius_m: 0.1\n", "", "base.wheel_radius_m: missing required key"},
      {"robot_id: avs-robot-1", "robot_id: bad id!", "robot_id: must be 1-64 characters"},
      {"  reconnect_max_s: 1.0", "  reconnect_max_s: 5.0", "link.reconnect_max_s: expected a number in [0.01, 2]"},
  };
  for (const Case& c : cases) {
    auto config = LoadRobotConfig(Variant(c.from, c.to));
    ASSERT_FALSE(config.ok()) << c.to;
    EXPECT_THAT(config.status().message(), HasSubstr("avs_robot_config_test.yaml:")) << c.to;
    EXPECT_THAT(config.status().message(), HasSubstr(c.expected)) << c.to;
  }
}

}  // namespace
}  // namespace avs::onboard::app
