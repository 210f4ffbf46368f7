// FurnishRoom keeps its contract (furnishing.h) for every category over the
// range of room sizes the floor planner makes: the result validates as part of
// a world, holds the category's essentials and only suitable pieces, keeps the
// doorways clear and leaves the room's free floor drivable.
#include "tools/sim/worldgen/furnishing.h"

#include <tuple>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tools/sim/worldgen/worldgen_testing.h"

namespace avs::sim::worldgen {
namespace {

using ::testing::HasSubstr;
using ::testing::IsEmpty;

Polygon PolygonOf(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

// The room [0, w] x [0, d] with a corridor along its south wall (door at
// door_x) and an empty closet east of it reached only through the room (door at
// height closet_y in the east wall), furnished by FurnishRoom.
struct TestRoom {
  WorldSpec spec;
  absl::StatusOr<FurnishedRoom> furnished;
};

TestRoom Make(RoomCategory category, double w, double d, double door_x, double closet_y, uint64_t seed) {
  TestRoom t;
  t.spec.name = "furnishing_test";
  t.spec.rooms = {{"corridor", RoomCategory::kCorridor, PolygonOf(-1, -2, w + 3, 0), {}, {}, {}},
                  {"room", category, PolygonOf(0, 0, w, d), {}, {}, {}},
                  {"closet", RoomCategory::kStorage, PolygonOf(w, 0, w + 3, d), {}, {}, {}}};
  t.spec.doors = {{"door_room", {"corridor", "room"}, {door_x, 0}, 0.9, true},
                  {"door_closet", {"room", "closet"}, {w, closet_y}, 0.9, true}};
  t.spec.robot_start = {{0.0, -1.0}, 0.0};
  Box2 box;
  box.Extend({0, 0});
  box.Extend({w, d});
  Rng rng(seed);
  t.furnished = FurnishRoom("room", category, RoomStyle::kByCategory, box,
                            {{{door_x, 0}, 0.9, {0, 1}}, {{w, closet_y}, 0.9, {-1, 0}}}, rng);
  if (t.furnished.ok()) {
    t.spec.furniture = t.furnished->furniture;
    t.spec.objects = t.furnished->objects;
  }
  return t;
}

using Case = std::tuple<RoomCategory, std::pair<double, double>>;

class SimFurnishingTest : public ::testing::TestWithParam<Case> {};

TEST_P(SimFurnishingTest, ValidatesWithEssentialsAndDrivableFloor) {
  const auto [category, size] = GetParam();
  const auto [w, d] = size;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    SCOPED_TRACE(::testing::Message() << Name(category) << " " << w << " x " << d << " seed " << seed);
    // Doors near the west corner or in the middle; the closet door deep in the room.
    const double door_x = seed % 2 ? 0.6 + 0.05 * static_cast<double>(seed % 5) : 0.5 * w;
    const TestRoom t = Make(category, w, d, door_x, d - 1.2, seed);
    ASSERT_TRUE(t.furnished.ok()) << t.furnished.status();
    auto world = BuildWorld(t.spec);
    ASSERT_TRUE(world.ok()) << world.status();
    std::vector<std::string> problems;  // the closet is left empty on purpose
    for (const std::string& p : testing::FurnishingProblems(*world)) {
      if (p.rfind("closet:", 0) != 0) problems.push_back(p);
    }
    EXPECT_THAT(problems, IsEmpty());
    // Something beyond the essentials stands in every room of these sizes.
    EXPECT_GE(t.furnished->furniture.size() + t.furnished->objects.size(), 2u);

    const int room = world->FindRoom("room"), closet = world->FindRoom("closet");
    const testing::DrivableArea area = testing::FloodFill(*world, t.spec.robot_start.p);
    ASSERT_TRUE(area.rooms.contains(room));
    EXPECT_TRUE(area.rooms.contains(closet)) << "the furniture cuts the room's two doors apart";
    const double reached = static_cast<double>(area.reached_cells[static_cast<size_t>(room)]) /
                           area.free_cells[static_cast<size_t>(room)];
    EXPECT_GE(reached, 0.95) << "free floor the robot cannot get to";

    // Nothing in front of the doorways: a 0.9 m x 1 m box inside each is free of furniture.
    for (const auto& [a, b] : {std::pair{Vec2{door_x - 0.45, 0.0}, Vec2{door_x + 0.45, 1.0}},
                               std::pair{Vec2{w - 1.0, d - 1.65}, Vec2{w, d - 0.75}}}) {
      for (const Box2& fp : t.furnished->footprints) {
        EXPECT_FALSE(fp.min.x < b.x && a.x < fp.max.x && fp.min.y < b.y && a.y < fp.max.y)
            << "footprint [" << fp.min.x << ", " << fp.min.y << "]-[" << fp.max.x << ", " << fp.max.y
            << "] blocks a doorway";
      }
    }
  }
}

// The planner's extremes (floor_plan.h): each category's narrowest room, and
// its widest after the 25 % stretch, at the shallowest and deepest row depths.
std::vector<Case> PlannerExtremes() {
  const std::tuple<RoomCategory, double, double> widths[] = {
      {RoomCategory::kOffice, 3.0, 4.6},      {RoomCategory::kKitchen, 4.5, 6.0},
      {RoomCategory::kMeetingRoom, 5.0, 6.6}, {RoomCategory::kPrinterRoom, 2.6, 3.4},
      {RoomCategory::kRestroom, 2.6, 3.6},    {RoomCategory::kStorage, 2.4, 3.2}};
  std::vector<Case> cases;
  for (const auto& [c, lo, hi] : widths) {
    for (double w : {lo, 0.05 * std::floor(hi * 1.25 / 0.05 + 1e-9)}) {
      for (double d : {4.2, 5.6}) cases.push_back({c, {w, d}});
    }
  }
  return cases;
}

std::string CaseName(const ::testing::TestParamInfo<Case>& info) {
  const auto& [category, size] = info.param;
  return std::string(Name(category)) + "_" + std::to_string(std::lround(size.first * 100)) + "x" +
         std::to_string(std::lround(size.second * 100));
}

INSTANTIATE_TEST_SUITE_P(Sizes, SimFurnishingTest, ::testing::ValuesIn(PlannerExtremes()), CaseName);

TEST(SimFurnishingTest, SameRngSameRoom) {
  const TestRoom a = Make(RoomCategory::kOffice, 4.0, 5.0, 0.8, 3.8, 42);
  const TestRoom b = Make(RoomCategory::kOffice, 4.0, 5.0, 0.8, 3.8, 42);
  const TestRoom c = Make(RoomCategory::kOffice, 4.0, 5.0, 0.8, 3.8, 43);
  ASSERT_TRUE(a.furnished.ok() && b.furnished.ok() && c.furnished.ok());
  ASSERT_EQ(a.furnished->furniture.size(), b.furnished->furniture.size());
  for (size_t i = 0; i < a.furnished->furniture.size(); ++i) {
    EXPECT_EQ(a.furnished->furniture[i].id, b.furnished->furniture[i].id);
    EXPECT_EQ(a.furnished->furniture[i].center, b.furnished->furniture[i].center);
  }
  bool differs = a.furnished->furniture.size() != c.furnished->furniture.size();
  for (size_t i = 0; !differs && i < a.furnished->furniture.size(); ++i) {
    differs = !(a.furnished->furniture[i].center == c.furnished->furniture[i].center);
  }
  EXPECT_TRUE(differs) << "another seed furnished the room identically";
}

TEST(SimFurnishingTest, TooSmallForTheEssentialsIsAnError) {
  Box2 box;
  box.Extend({0, 0});
  box.Extend({1.6, 1.6});
  Rng rng(1);
  auto r = FurnishRoom("tiny_kitchen", RoomCategory::kKitchen, RoomStyle::kByCategory, box, {{{0.8, 0}, 0.9, {0, 1}}}, rng);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(r.status().message(), HasSubstr("tiny_kitchen"));
  EXPECT_THAT(r.status().message(), HasSubstr("counter"));
}

TEST(SimFurnishingTest, LobbyGetsSeating) {
  Box2 box;
  box.Extend({0, 0});
  box.Extend({5, 10});
  Rng rng(3);
  auto r = FurnishRoom("lobby", RoomCategory::kCorridor, RoomStyle::kLobby, box, {{{5, 1}, 1.8, {-1, 0}}}, rng);
  ASSERT_TRUE(r.ok()) << r.status();
  int sofas = 0;
  for (const FurnitureSpec& f : r->furniture) sofas += f.type == FurnitureType::kSofa;
  EXPECT_GE(sofas, 1);
}

TEST(SimFurnishingTest, TablesAreConsistent) {
  for (const RoomCategoryInfo& c : AllRoomCategories()) {
    EXPECT_FALSE(SuitableFurniture(c.category).empty()) << c.name;
  }
  EXPECT_TRUE(Suits(RoomCategory::kOffice, FurnitureType::kDesk));
  EXPECT_FALSE(Suits(RoomCategory::kRestroom, FurnitureType::kDesk));
  EXPECT_FALSE(Suits(RoomCategory::kCorridor, FurnitureType::kDesk));
  for (const ObjectLabelInfo& l : AllObjectLabels()) {
    const LandmarkRule* rule = FindLandmarkRule(l.label);
    if (l.is_target) {
      EXPECT_EQ(rule, nullptr) << l.name << " is a search target";
      continue;
    }
    ASSERT_NE(rule, nullptr) << l.name;
    EXPECT_TRUE(rule->floor || rule->wall || !rule->on.empty()) << l.name;
    // Whatever it may stand on has a support surface and suits one of its rooms.
    for (FurnitureType t : rule->on) {
      EXPECT_TRUE(Info(t).top_supports || Info(t).shelf_pitch_m > 0) << l.name;
      bool somewhere = false;
      for (RoomCategory c : rule->rooms) somewhere |= Suits(c, t);
      EXPECT_TRUE(somewhere) << l.name << " on " << Name(t);
    }
  }
}

}  // namespace
}  // namespace avs::sim::worldgen
