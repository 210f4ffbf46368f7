// WorldSpecToYaml is the inverse of ParseWorldSpec: shipped and odd specs come
// back field for field, numbers bit for bit.
#include "tools/sim/worldgen/world_yaml.h"

#include <cmath>
#include <cstring>
#include <limits>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tools/sim/world/world_file.h"

namespace avs::sim::worldgen {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

// Bitwise equality of doubles (so -0 vs 0 or a last-bit change would show).
bool Same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0 || (a == 0 && b == 0); }

void ExpectSameSpec(const WorldSpec& a, const WorldSpec& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_TRUE(Same(a.wall_height_m, b.wall_height_m));
  EXPECT_TRUE(Same(a.door_height_m, b.door_height_m));
  ASSERT_EQ(a.rooms.size(), b.rooms.size());
  for (size_t i = 0; i < a.rooms.size(); ++i) {
    const RoomSpec &x = a.rooms[i], &y = b.rooms[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.category, y.category);
    ASSERT_EQ(x.polygon.size(), y.polygon.size()) << x.id;
    for (size_t k = 0; k < x.polygon.size(); ++k) {
      EXPECT_TRUE(Same(x.polygon[k].x, y.polygon[k].x) && Same(x.polygon[k].y, y.polygon[k].y)) << x.id << " " << k;
    }
    EXPECT_EQ(x.wall_rgb, y.wall_rgb) << x.id;
    EXPECT_EQ(x.floor_rgb, y.floor_rgb) << x.id;
    EXPECT_EQ(x.floor_pattern, y.floor_pattern) << x.id;
  }
  ASSERT_EQ(a.doors.size(), b.doors.size());
  for (size_t i = 0; i < a.doors.size(); ++i) {
    const DoorSpec &x = a.doors[i], &y = b.doors[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.rooms, y.rooms);
    EXPECT_TRUE(Same(x.center.x, y.center.x) && Same(x.center.y, y.center.y)) << x.id;
    EXPECT_TRUE(Same(x.width_m, y.width_m)) << x.id;
    EXPECT_EQ(x.open, y.open) << x.id;
  }
  ASSERT_EQ(a.furniture.size(), b.furniture.size());
  for (size_t i = 0; i < a.furniture.size(); ++i) {
    const FurnitureSpec &x = a.furniture[i], &y = b.furniture[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.room, y.room);
    EXPECT_EQ(x.type, y.type);
    EXPECT_TRUE(Same(x.center.x, y.center.x) && Same(x.center.y, y.center.y)) << x.id;
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(Same(x.size_m[k], y.size_m[k])) << x.id;
    EXPECT_TRUE(Same(x.yaw_rad, y.yaw_rad)) << x.id;
  }
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (size_t i = 0; i < a.objects.size(); ++i) {
    const ObjectSpec &x = a.objects[i], &y = b.objects[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.label, y.label);
    EXPECT_EQ(x.on, y.on) << x.id;
    EXPECT_EQ(x.level, y.level) << x.id;
    EXPECT_TRUE(Same(x.offset.x, y.offset.x) && Same(x.offset.y, y.offset.y)) << x.id;
    ASSERT_EQ(x.position.has_value(), y.position.has_value()) << x.id;
    if (x.position) {
      for (int k = 0; k < 3; ++k) EXPECT_TRUE(Same((*x.position)[k], (*y.position)[k])) << x.id;
    }
    EXPECT_TRUE(Same(x.yaw_rad, y.yaw_rad)) << x.id;
  }
  EXPECT_TRUE(Same(a.robot_start.p.x, b.robot_start.p.x));
  EXPECT_TRUE(Same(a.robot_start.p.y, b.robot_start.p.y));
  EXPECT_TRUE(Same(a.robot_start.yaw_rad, b.robot_start.yaw_rad));
}

WorldSpec Reparse(const WorldSpec& spec, const std::string& header = {}) {
  auto parsed = ParseWorldSpec(WorldSpecToYaml(spec, header), "roundtrip.yaml");
  EXPECT_TRUE(parsed.ok()) << parsed.status() << "\n" << WorldSpecToYaml(spec, header);
  return parsed.ok() ? parsed->first : WorldSpec{};
}

TEST(SimWorldYamlTest, ShippedWorldsRoundTrip) {
  for (const char* path : {"tools/sim/worlds/cas_floor.yaml", "tools/sim/worlds/three_rooms.yaml"}) {
    auto world = LoadWorld(path);
    ASSERT_TRUE(world.ok()) << world.status();
    const WorldSpec& spec = world->spec();
    ExpectSameSpec(spec, Reparse(spec));
    // And the written file is a valid world with the same geometry.
    auto again = ParseWorld(WorldSpecToYaml(spec), path);
    ASSERT_TRUE(again.ok()) << again.status();
    EXPECT_EQ(again->walls().size(), world->walls().size()) << path;
    EXPECT_EQ(again->support_surfaces().size(), world->support_surfaces().size()) << path;
  }
}

TEST(SimWorldYamlTest, NumbersReadBackExactly) {
  WorldSpec spec;
  spec.name = "numbers";
  const double awkward[] = {0.1, 1.0 / 3.0, std::nextafter(2.0, 3.0), 1e-7, -123.456789012345, 9999.999999999};
  Polygon poly;
  for (size_t i = 0; i < std::size(awkward); ++i) poly.push_back({awkward[i], -awkward[i]});
  spec.rooms.push_back({"r", RoomCategory::kOffice, poly, {}, {}, {}});
  spec.robot_start = {{awkward[1], awkward[2]}, -0.0};
  const WorldSpec back = Reparse(spec);
  ASSERT_EQ(back.rooms.size(), 1u);
  for (size_t i = 0; i < std::size(awkward); ++i) {
    EXPECT_EQ(back.rooms[0].polygon[i].x, awkward[i]);
    EXPECT_EQ(back.rooms[0].polygon[i].y, -awkward[i]);
  }
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(-0.0), "0");
  EXPECT_EQ(FormatNumber(2.0), "2");
  EXPECT_EQ(FormatNumber(-1.570796), "-1.570796");
}

TEST(SimWorldYamlTest, OddStringsAreQuoted) {
  WorldSpec spec;
  spec.name = "a world: \"quoted\" \\ and\ttab";
  RoomSpec r;
  r.id = "true";
  r.polygon = {{0, 0}, {4, 0}, {4, 4}, {0, 4}};
  spec.rooms.push_back(r);
  RoomSpec r2 = r;
  r2.id = "- dash #hash";
  r2.polygon = {{4, 0}, {8, 0}, {8, 4}, {4, 4}};
  r2.floor_pattern = FloorPattern::kWood;
  r2.wall_rgb = std::array<int, 3>{1, 2, 3};
  spec.rooms.push_back(r2);
  spec.doors.push_back({"null", {"true", "- dash #hash"}, {4, 2}, 0.9, false});
  const WorldSpec back = Reparse(spec, "line one\nline two: with colon\r\n");
  ExpectSameSpec(spec, back);
}

TEST(SimWorldYamlTest, HeaderAndLayout) {
  auto world = LoadWorld("tools/sim/worlds/three_rooms.yaml");
  ASSERT_TRUE(world.ok()) << world.status();
  const std::string yaml = WorldSpecToYaml(world->spec(), "first\n\nthird");
  EXPECT_THAT(yaml, StartsWith("# first\n#\n# third\nname: three_rooms\n"));
  EXPECT_THAT(yaml, HasSubstr("\nrooms:\n  - {id: corridor, category: corridor, polygon: [[0, 4], [12, 4], [12, 6], [0, 6]]}\n"));
  EXPECT_THAT(yaml, HasSubstr("appearance: {floor_rgb: [150, 110, 70], floor_pattern: wood}"));
  EXPECT_THAT(yaml, HasSubstr("{id: d_kitchen, rooms: [corridor, kitchen], center: [7.5, 4], width: 0.9, open: true}"));
  EXPECT_THAT(yaml, HasSubstr("{id: o1_book_1, label: book, on: o1_bookcase, level: 1, offset: [-0.2, 0]}"));
  EXPECT_THAT(yaml, HasSubstr("{id: o1_plant, label: plant, position: [0.3, 9.7]}"));
  EXPECT_THAT(yaml, HasSubstr("\nrobot: {start: [1, 5, 0]}\n"));
  EXPECT_EQ(yaml, WorldSpecToYaml(world->spec(), "first\n\nthird"));  // deterministic
}

}  // namespace
}  // namespace avs::sim::worldgen
