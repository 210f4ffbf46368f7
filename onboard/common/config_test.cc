#include "onboard/common/config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace avs::common {
namespace {

using ::testing::HasSubstr;

struct Link {
  std::string server = "127.0.0.1:50051";
  double heartbeat_period_s = 0.1;
};
enum class Backend { kReal, kSim };
struct Robot {
  std::string id;
  int64_t count = 0;
  bool enabled = false;
  Backend backend = Backend::kSim;
  std::array<double, 3> start{};
  std::vector<double> gains;
  std::vector<std::array<double, 2>> polygon;
  Link link;
  std::vector<std::string> names;
};

absl::StatusOr<Robot> Parse(std::string_view text) {
  auto doc = ParseConfigString(text, "robot.yaml");
  if (!doc.ok()) return doc.status();
  Robot robot;
  ConfigReader r(*doc);
  r.Required("id", &robot.id)
      .Optional("count", &robot.count, Range{0, 10})
      .Optional("enabled", &robot.enabled)
      .Optional("start", &robot.start)
      .Optional("gains", &robot.gains)
      .Optional("polygon", &robot.polygon)
      .Enum("backend", &robot.backend, {{"real", Backend::kReal}, {"sim", Backend::kSim}}, false);
  r.Section("link", false, [&](ConfigReader& l) {
    l.Optional("server", &robot.link.server)
        .Optional("heartbeat_period_s", &robot.link.heartbeat_period_s, Range{0.01, 10});
  });
  r.List("items", false, [&](ConfigReader& item, size_t) {
    std::string name;
    item.Required("name", &name);
    robot.names.push_back(name);
  });
  absl::Status s = r.Finish();
  if (!s.ok()) return s;
  return robot;
}

TEST(ConfigTest, ReadsEveryTypeAndKeepsDefaults) {
  auto robot = Parse(R"(
id: r1
count: 3
enabled: true
backend: real
start: [1.0, 2, -0.5]
gains: [0.1, 0.2]
polygon: [[0, 0], [4, 0], [4, 3]]
link: {heartbeat_period_s: 0.2}
items: [{name: a}, {name: b}]
)");
  ASSERT_TRUE(robot.ok()) << robot.status();
  EXPECT_EQ(robot->id, "r1");
  EXPECT_EQ(robot->count, 3);
  EXPECT_TRUE(robot->enabled);
  EXPECT_EQ(robot->backend, Backend::kReal);
  EXPECT_DOUBLE_EQ(robot->start[2], -0.5);
  EXPECT_EQ(robot->gains.size(), 2u);
  ASSERT_EQ(robot->polygon.size(), 3u);
  EXPECT_DOUBLE_EQ(robot->polygon[2][1], 3.0);
  EXPECT_DOUBLE_EQ(robot->link.heartbeat_period_s, 0.2);
  EXPECT_EQ(robot->link.server, "127.0.0.1:50051");
  EXPECT_THAT(robot->names, ::testing::ElementsAre("a", "b"));
}

TEST(ConfigTest, UnknownKeyNamesFileLineAndKey) {
  auto robot = Parse("id: r1\nlink:\n  server: x\n  heartbeat_perod_s: 1\n");
  ASSERT_FALSE(robot.ok());
  EXPECT_EQ(robot.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(robot.status().message(), HasSubstr("robot.yaml:4:3: link.heartbeat_perod_s: unknown key"));
}

TEST(ConfigTest, MissingRequiredKey) {
  auto robot = Parse("count: 1\n");
  ASSERT_FALSE(robot.ok());
  EXPECT_THAT(robot.status().message(), HasSubstr("robot.yaml:1:1: id: missing required key"));
}

TEST(ConfigTest, WrongTypeNamesTheValue) {
  auto robot = Parse("id: r1\ncount: many\n");
  ASSERT_FALSE(robot.ok());
  EXPECT_THAT(robot.status().message(), HasSubstr("robot.yaml:2:8: count: expected an integer, got 'many'"));
}

TEST(ConfigTest, OutOfRange) {
  auto robot = Parse("id: r1\nlink: {heartbeat_period_s: 0}\n");
  ASSERT_FALSE(robot.ok());
  EXPECT_THAT(robot.status().message(),
              HasSubstr("link.heartbeat_period_s: expected a number in [0.01, 10], got 0"));
}

TEST(ConfigTest, RejectsNonFiniteNumbers) {
  for (const char* text : {"id: r\nstart: [0, .nan, 0]\n", "id: r\ngains: [.inf]\n"}) {
    auto robot = Parse(text);
    ASSERT_FALSE(robot.ok()) << text;
    EXPECT_THAT(robot.status().message(), HasSubstr("expected a finite number"));
  }
}

TEST(ConfigTest, WrongListLength) {
  auto robot = Parse("id: r\nstart: [0, 1]\n");
  ASSERT_FALSE(robot.ok());
  EXPECT_THAT(robot.status().message(), HasSubstr("start: expected a list of 3 values"));
}

TEST(ConfigTest, BadEnumListsChoices) {
  auto robot = Parse("id: r\nbackend: fake\n");
  ASSERT_FALSE(robot.ok());
  EXPECT_THAT(robot.status().message(), HasSubstr("backend: expected one of {real, sim}, got 'fake'"));
}

TEST(ConfigTest, DuplicateKey) {
  auto robot = Parse("id: r\ncount: 1\ncount: 2\n");
  ASSERT_FALSE(robot.ok());
  EXPECT_THAT(robot.status().message(), HasSubstr("robot.yaml:3:1: count: duplicate key"));
}

TEST(ConfigTest, ErrorInsideListItemNamesIndex) {
  auto robot = Parse("id: r\nitems:\n  - {name: a}\n  - {nam: b}\n");
  ASSERT_FALSE(robot.ok());
  EXPECT_THAT(robot.status().message(), HasSubstr("robot.yaml:4:5: items[1]"));
}

TEST(ConfigTest, SyntaxErrorHasPosition) {
  auto robot = Parse("id: r\nlink: {server: [\n");
  ASSERT_FALSE(robot.ok());
  EXPECT_THAT(robot.status().message(), HasSubstr("robot.yaml:"));
  EXPECT_THAT(robot.status().message(), HasSubstr("YAML syntax error"));
}

TEST(ConfigTest, TopLevelMustBeMapping) {
  for (const char* text : {"", "- a\n- b\n", "just a string"}) {
    auto robot = Parse(text);
    ASSERT_FALSE(robot.ok()) << text;
    EXPECT_THAT(robot.status().message(), HasSubstr("expected a mapping"));
  }
}

TEST(ConfigTest, MissingFileIsNotFound) {
  EXPECT_EQ(LoadConfigFile("no/such/robot.yaml").status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace avs::common
