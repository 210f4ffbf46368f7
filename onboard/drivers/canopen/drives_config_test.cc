#include "onboard/drivers/canopen/drives_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>

namespace avs::onboard::drivers::canopen {
namespace {

using ::testing::HasSubstr;

absl::StatusOr<DrivesConfig> Parse(std::string_view yaml) {
  auto doc = common::ParseConfigString(yaml, "robot.yaml");
  if (!doc.ok()) return doc.status();
  DrivesConfig config;
  common::ConfigReader root(*doc);
  absl::Status inner;
  root.Section("drives", true, [&](common::ConfigReader& r) { inner = ParseDrivesConfig(r, &config); });
  absl::Status s = root.Finish();
  if (!s.ok()) return s;
  if (!inner.ok()) return inner;
  return config;
}

constexpr char kExample[] = R"(
drives:
  heartbeat_period_s: 0.1
  heartbeat_timeout_s: 0.35
  boot_timeout_s: 5.0
  master_node_id: 127
  axes:
    - name: left
      node_id: 1
      encoder_counts_per_rev: 4096
      gear_ratio: 24.0
      max_velocity_radps: 12.0
      pdo:
        rpdo:
          - cob_id: 0x201
            map: [{object: controlword, offset: 0}, {object: target_velocity, offset: 2}]
        tpdo:
          - cob_id: 0x181
            map: [{object: statusword}, {object: velocity_actual}]
          - cob_id: 0x281
            map: [{object: 0x6064, offset: 0}]
    - name: right
      node_id: 2
      encoder_counts_per_rev: 4096
      gear_ratio: 24.0
      invert: true
      max_velocity_radps: 12.0
)";

TEST(DrivesConfigTest, ParsesTheExample) {
  auto c = Parse(kExample);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_DOUBLE_EQ(c->heartbeat_timeout_s, 0.35);
  EXPECT_DOUBLE_EQ(c->drive_heartbeat_period_s, 0.1) << "default";
  ASSERT_EQ(c->axes.size(), 2u);
  const AxisConfig& left = c->axes[0];
  EXPECT_EQ(left.name, "left");
  EXPECT_EQ(left.encoder_counts_per_rev, 4096u);
  EXPECT_FALSE(left.invert);
  EXPECT_EQ(left.pdo, DefaultPdoLayout(1)) << "offsets default to packing in order";
  EXPECT_TRUE(c->axes[1].invert);
  EXPECT_EQ(c->axes[1].pdo, DefaultPdoLayout(2)) << "pdo omitted: the predefined layout";
  EXPECT_TRUE(ValidateDrivesConfig(*c).ok());
}

std::string ErrorFor(std::string_view yaml) {
  auto c = Parse(yaml);
  return c.ok() ? "OK" : std::string(c.status().message());
}

TEST(DrivesConfigTest, DuplicateNodeIdNamesTheKey) {
  const std::string err = ErrorFor(R"(
drives:
  axes:
    - {name: left, node_id: 1, encoder_counts_per_rev: 4096, gear_ratio: 24, max_velocity_radps: 10}
    - {name: right, node_id: 1, encoder_counts_per_rev: 4096, gear_ratio: 24, max_velocity_radps: 10}
)");
  EXPECT_THAT(err, HasSubstr("robot.yaml:5:"));
  EXPECT_THAT(err, HasSubstr("drives.axes[1].node_id: duplicate node id 1 (also axes[0] 'left')"));
}

TEST(DrivesConfigTest, RejectsBadValuesWithKeyPaths) {
  const std::string axis = "{name: a, node_id: 1, encoder_counts_per_rev: 4096, gear_ratio: 24, max_velocity_radps: 10";
  EXPECT_THAT(ErrorFor("drives: {axes: [" + axis + ", node_id: 128}]}"), HasSubstr("duplicate key"));
  EXPECT_THAT(ErrorFor("drives:\n  axes:\n    - {name: a, node_id: 0, encoder_counts_per_rev: 1, gear_ratio: 1, "
                       "max_velocity_radps: 1}\n"),
              HasSubstr("drives.axes[0].node_id: expected a number in [1, 127]"));
  EXPECT_THAT(ErrorFor("drives: {axes: [" + axis +
                       "}, {name: a, node_id: 2, encoder_counts_per_rev: 1, gear_ratio: 1, "
                       "max_velocity_radps: 1}]}"),
              HasSubstr("drives.axes[1].name: duplicate axis name 'a'"));
  EXPECT_THAT(ErrorFor("drives: {master_node_id: 1, axes: [" + axis + "}]}"),
              HasSubstr("drives.axes[0].node_id: node id 1 is the master's"));
  EXPECT_THAT(ErrorFor("drives: {heartbeat_timeout_s: 0.1, axes: [" + axis + "}]}"),
              HasSubstr("drives.heartbeat_timeout_s: must exceed drive_heartbeat_period_s"));
  EXPECT_THAT(ErrorFor("drives: {drive_heartbeat_timeout_s: 0.05, axes: [" + axis + "}]}"),
              HasSubstr("drives.drive_heartbeat_timeout_s: must exceed heartbeat_period_s"));
  EXPECT_THAT(ErrorFor("drives: {axes: []}"), HasSubstr("drives.axes: at least one axis is required"));
  EXPECT_THAT(ErrorFor("drives: {axes: [" + axis + ", gearratio: 3}]}"),
              HasSubstr("drives.axes[0].gearratio: unknown key"));
  EXPECT_THAT(ErrorFor("drives: {axes: [{name: a, node_id: 1, encoder_counts_per_rev: 1000000000, gear_ratio: 1000, "
                       "max_velocity_radps: 100}]}"),
              HasSubstr("beyond the int32 range of 0x60FF"));
}

TEST(DrivesConfigTest, AutomaticFaultResetKeys) {
  auto defaults = Parse(kExample);
  ASSERT_TRUE(defaults.ok()) << defaults.status();
  EXPECT_TRUE(defaults->auto_reset_comm_faults) << "default";
  EXPECT_EQ(defaults->max_fault_resets_per_min, 3u) << "default";
  const std::string axis =
      "{name: a, node_id: 1, encoder_counts_per_rev: 4096, gear_ratio: 24, max_velocity_radps: 10}";
  auto set =
      Parse("drives:\n  auto_reset_comm_faults: false\n  max_fault_resets_per_min: 10\n  axes: [" + axis + "]\n");
  ASSERT_TRUE(set.ok()) << set.status();
  EXPECT_FALSE(set->auto_reset_comm_faults);
  EXPECT_EQ(set->max_fault_resets_per_min, 10u);
  std::string err = ErrorFor("drives:\n  max_fault_resets_per_min: 0\n  axes: [" + axis + "]\n");
  EXPECT_THAT(err, HasSubstr("robot.yaml:2:"));
  EXPECT_THAT(err, HasSubstr("drives.max_fault_resets_per_min: expected a number in [1, 60]"));
  EXPECT_THAT(ErrorFor("drives:\n  max_fault_resets_per_min: 2.5\n  axes: [" + axis + "]\n"),
              HasSubstr("drives.max_fault_resets_per_min:"));
  err = ErrorFor("drives:\n  axes: [" + axis + "]\n  auto_reset_comm_faults: yes\n");
  EXPECT_THAT(err, HasSubstr("robot.yaml:3:"));
  EXPECT_THAT(err, HasSubstr("drives.auto_reset_comm_faults:"));
  DrivesConfig c = *set;
  c.max_fault_resets_per_min = 0;
  EXPECT_THAT(ValidateDrivesConfig(c).message(),
              HasSubstr("drives.max_fault_resets_per_min: expected an integer in [1, 60]"));
}

TEST(DrivesConfigTest, RejectsBadPdoLayouts) {
  const std::string head =
      "drives:\n  axes:\n    - name: a\n      node_id: 1\n      encoder_counts_per_rev: 4096\n      gear_ratio: 24\n"
      "      max_velocity_radps: 10\n      pdo:\n";
  const std::string tpdo =
      "        tpdo:\n          - {cob_id: 0x181, map: [{object: statusword}, {object: velocity_actual}]}\n"
      "          - {cob_id: 0x281, map: [{object: position_actual}]}\n";
  EXPECT_THAT(ErrorFor(head + "        rpdo:\n          - {cob_id: 0x201, map: [{object: statusword}]}\n" + tpdo),
              HasSubstr("drives.axes[0].pdo.rpdo[0].map: statusword cannot be mapped into a RPDO"));
  EXPECT_THAT(ErrorFor(head + "        rpdo:\n          - {cob_id: 0x701, map: [{object: controlword}]}\n" + tpdo),
              HasSubstr("drives.axes[0].pdo.rpdo[0].cob_id: PDO COB-id 0x701 is outside 0x181..0x57F"));
  EXPECT_THAT(ErrorFor(head + "        rpdo:\n          - {cob_id: 2x01, map: [{object: controlword}]}\n" + tpdo),
              HasSubstr("expected a COB-id such as 0x181, got '2x01'"));
  EXPECT_THAT(ErrorFor(head + "        rpdo:\n          - {cob_id: 0x201, map: [{object: controlword}]}\n" + tpdo),
              HasSubstr("drives.axes[0].pdo: target_velocity (0x60ff) must be mapped exactly once, found 0"));
  EXPECT_THAT(ErrorFor(head + "        rpdo:\n          - {cob_id: 0x201, map: [{object: torque}]}\n" + tpdo),
              HasSubstr("expected one of {controlword, 0x6040"));
  EXPECT_THAT(ErrorFor(head +
                       "        rpdo:\n          - {cob_id: 0x181, map: [{object: controlword}, "
                       "{object: target_velocity}]}\n" +
                       tpdo),
              HasSubstr("PDO COB-id 0x181 is used twice"));
}

TEST(DrivesConfigTest, ValidateCoversConfigsBuiltInCode) {
  DrivesConfig c;
  c.axes.push_back({"left", 1, 4096, 24.0, false, 10.0, DefaultPdoLayout(1)});
  c.axes.push_back({"right", 2, 4096, 24.0, true, 10.0, DefaultPdoLayout(1)});
  EXPECT_THAT(ValidateDrivesConfig(c).message(), HasSubstr("drives.axes[1].pdo: PDO COB-id 0x201 is used twice"));
  c.axes[1].pdo = DefaultPdoLayout(2);
  EXPECT_TRUE(ValidateDrivesConfig(c).ok());
  c.axes[1].gear_ratio = 0;
  EXPECT_THAT(ValidateDrivesConfig(c).message(), HasSubstr("drives.axes[1].gear_ratio: must be positive"));
}

TEST(AxisScalingTest, WheelToCountsWithGearEncoderAndSign) {
  AxisConfig a{"left", 1, 4096, 24.0, false, 10.0, {}};
  AxisScaling s(a);
  // One wheel revolution per second = 24 motor revolutions = 98304 counts/s.
  EXPECT_EQ(s.WheelVelocityToCounts(2 * std::numbers::pi), 98304);
  EXPECT_NEAR(s.CountsToWheelVelocity(98304), 2 * std::numbers::pi, 1e-12);
  EXPECT_NEAR(s.CountsToWheelAngle(98304 * 3), 6 * std::numbers::pi, 1e-12);
  a.invert = true;
  AxisScaling inv(a);
  EXPECT_EQ(inv.WheelVelocityToCounts(1.0), -s.WheelVelocityToCounts(1.0));
  EXPECT_NEAR(inv.CountsToWheelVelocity(-98304), 2 * std::numbers::pi, 1e-12);
  EXPECT_EQ(s.WheelVelocityToCounts(1e12), std::numeric_limits<int32_t>::max()) << "saturates";
  EXPECT_EQ(s.WheelVelocityToCounts(std::nan("")), 0);
}

}  // namespace
}  // namespace avs::onboard::drivers::canopen
