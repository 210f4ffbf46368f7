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

TEST(RobotConfigTest, CamerasAndPerceptionDefaultOnWithTheirDocumentedValues) {
  auto config = LoadRobotConfig("firmware_config/robot.yaml");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_TRUE(config->cameras.enabled);
  EXPECT_DOUBLE_EQ(config->cameras.rgb.rate_hz, 1.0);
  EXPECT_DOUBLE_EQ(config->cameras.pan_tilt.center_m[2], 1.4);
  EXPECT_GT(config->cameras.pan_tilt.tilt_max_rad, 0) << "tilt is positive up: the unit looks up to 31°";
  EXPECT_LT(config->cameras.depth.tilt_rad, 0) << "the depth camera looks down";
  EXPECT_DOUBLE_EQ(config->control.view_settle_s, 0.5);
  EXPECT_DOUBLE_EQ(config->perception.jpeg_rate_hz, 0.2);
  EXPECT_DOUBLE_EQ(config->perception.landmark_rate_hz, 1.0);
  // Relative to the config's folder.
  EXPECT_EQ(config->perception.models_index, "firmware_config/models/models.yaml");

  auto tuned = LoadRobotConfig(
      Variant("laser:\n",
              "perception: {settle_s: 1.25, view_timeout_s: 30, landmark_labels: [fridge, sink], jpeg_rate_hz: 0}\n"
              "cameras: {enabled: false, pan_tilt: {speed_radps: 2.0}}\nlaser:\n"));
  ASSERT_TRUE(tuned.ok()) << tuned.status();
  EXPECT_DOUBLE_EQ(tuned->control.view_settle_s, 1.25);
  EXPECT_DOUBLE_EQ(tuned->control.view_timeout_s, 30);
  EXPECT_EQ(tuned->perception.landmark_labels, (std::vector<std::string>{"fridge", "sink"}));
  EXPECT_THAT(tuned->perception.landmark_labels_where, HasSubstr("avs_robot_config_test.yaml:"));
  EXPECT_DOUBLE_EQ(tuned->perception.jpeg_rate_hz, 0);
  EXPECT_FALSE(tuned->cameras.enabled);
  EXPECT_DOUBLE_EQ(tuned->cameras.pan_tilt.speed_radps, 2.0);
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
      {"laser:\n", "cameras: {rgb: {rate_hz: 0}}\nlaser:\n", "cameras.rgb.rate_hz: expected a number in"},
      {"laser:\n", "cameras: {pan_tilt: {tilt_min_rad: 0.2}}\nlaser:\n",
       "cameras.pan_tilt.tilt_min_rad: the range must contain 0"},
      {"laser:\n", "cameras: {depth: {range_min_m: 5}}\nlaser:\n",
       "cameras.depth.range_max_m: must be above range_min_m"},
      {"laser:\n", "cameras: {lens: fisheye}\nlaser:\n", "cameras.lens: unknown key"},
      {"laser:\n", "perception: {settle_s: -0.5}\nlaser:\n", "perception.settle_s: expected a number in [0, 60]"},
      {"laser:\n", "perception: {detector: {ratio: 2}}\nlaser:\n", "perception.detector.ratio: expected a number in"},
      {"laser:\n", "perception: {landmark_labels: mug}\nlaser:\n", "perception.landmark_labels: expected a list"},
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
