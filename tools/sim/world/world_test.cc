// Built worlds: walls, room lookup, furniture solids, support surfaces, doors and
// target placement.
#include "tools/sim/world/world.h"

#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "absl/strings/str_cat.h"
#include "tools/sim/world/world_file.h"

namespace avs::sim {
namespace {

using ::testing::HasSubstr;

constexpr HeightBand kLaser = {0.3, 0.3};

// Two 4 m × 4 m rooms side by side, a 1 m door in the wall they share.
WorldSpec TwoRooms() {
  WorldSpec spec;
  spec.name = "two_rooms";
  spec.rooms = {{"a", RoomCategory::kOffice, {{0, 0}, {4, 0}, {4, 4}, {0, 4}}, {}, {}, {}},
                {"b", RoomCategory::kKitchen, {{4, 0}, {8, 0}, {8, 4}, {4, 4}}, {}, {}, {}}};
  spec.doors = {{"door", {"a", "b"}, {4, 2}, 1.0, true}};
  spec.robot_start = {{1, 1}, 0};
  return spec;
}

TEST(SimWorldTest, WallsSkipDoorOpeningsAndSharedWallsOnce) {
  auto world = BuildWorld(TwoRooms());
  ASSERT_TRUE(world.ok()) << world.status();
  double total = 0;
  int shared = 0;
  for (const Wall& w : world->walls()) {
    total += Norm(w.b - w.a);
    if (w.rooms[1] >= 0) {
      ++shared;
      EXPECT_EQ(w.rooms[0], 0);
      EXPECT_EQ(w.rooms[1], 1);
    }
  }
  // 4 outer edges of each room minus the shared edge, plus the shared edge once
  // minus its 1 m opening.
  EXPECT_NEAR(total, 6 * 4 + 4 - 1, 1e-9);
  EXPECT_EQ(shared, 2);  // above and below the door
  const Door& d = world->doors()[0];
  EXPECT_NEAR(d.jamb_a.y, 1.5, 1e-12);
  EXPECT_NEAR(d.jamb_b.y, 2.5, 1e-12);
  EXPECT_THAT(world->rooms()[0].doors, ::testing::ElementsAre(0));
  EXPECT_THAT(world->rooms()[1].doors, ::testing::ElementsAre(0));
}

TEST(SimWorldTest, RoomLookup) {
  auto world = BuildWorld(TwoRooms());
  ASSERT_TRUE(world.ok());
  EXPECT_EQ(world->RoomAt({1, 1}), 0);
  EXPECT_EQ(world->RoomAt({7, 3}), 1);
  EXPECT_EQ(world->RoomAt({4, 2}), 0);  // in the doorway: the lower-indexed room
  EXPECT_EQ(world->RoomAt({9, 2}), -1);
  EXPECT_EQ(world->RoomAt({4, 4.01}), -1);
  EXPECT_EQ(world->FindRoom("b"), 1);
  EXPECT_EQ(world->FindRoom("c"), -1);
}

TEST(SimWorldTest, DoorStateBlocksRays) {
  auto world = BuildWorld(TwoRooms());
  ASSERT_TRUE(world.ok());
  auto hit = world->obstacles().CastRay({1, 2}, {1, 0}, 10, kLaser);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range_m, 7, 1e-9);  // through the open door to b's far wall
  ASSERT_TRUE(world->SetDoorOpen("door", false).ok());
  hit = world->obstacles().CastRay({1, 2}, {1, 0}, 10, kLaser);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range_m, 3, 1e-9);
  EXPECT_EQ(world->obstacles().obstacles()[static_cast<size_t>(hit->obstacle)].kind, ObstacleKind::kDoor);
  // Above the door leaf (2 m) the wall is open too: nothing there to see but the far wall.
  EXPECT_EQ(world->SetDoorOpen("nope", true).code(), absl::StatusCode::kNotFound);
}

TEST(SimWorldTest, DesksBlockTheLaserOnlyByTheirLegs) {
  WorldSpec spec = TwoRooms();
  spec.furniture = {{"desk", "a", FurnitureType::kDesk, {2, 3}, {1.6, 0.8, 0.72}, 0.0},
                    {"cabinet", "b", FurnitureType::kCabinet, {6, 3}, {1.0, 0.5, 0.7}, 0.0}};
  auto world = BuildWorld(spec);
  ASSERT_TRUE(world.ok()) << world.status();
  const ObstacleMap& map = world->obstacles();
  // Through the middle of the desk at laser height: passes under the top.
  auto hit = map.CastRay({2, 0.5}, {0, 1}, 10, kLaser);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range_m, 3.5, 1e-9);
  // Just below the top: hits the desk's front edge (y = 2.6).
  hit = map.CastRay({2, 0.5}, {0, 1}, 10, HeightBand::At(0.7));
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range_m, 2.1, 1e-9);
  // Aimed at a front leg (centre x = 2 - 0.8 + 0.03 + 0.025 = 1.255).
  hit = map.CastRay({1.255, 0.5}, {0, 1}, 10, kLaser);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range_m, 2.6 + 0.03 - 0.5, 1e-9);
  // A solid cabinet blocks at any height up to its top.
  hit = map.CastRay({6, 0.5}, {0, 1}, 10, kLaser);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range_m, 2.25, 1e-9);
  // The robot body (up to 1.5 m) hits the desk top even where the legs leave a gap.
  EXPECT_TRUE(map.CircleCollision({2, 3}, 0.25, {0, 1.5}));
  EXPECT_FALSE(map.CircleCollision({2, 3}, 0.25, {0, 0.5}));
}

TEST(SimWorldTest, ChairHasSeatAndBackrest) {
  Furniture chair{"chair", 0, FurnitureType::kChair, {{0, 0}, 0}, {0.5, 0.5, 0.9}};
  const std::vector<Solid> solids = FurnitureSolids(chair);
  ASSERT_EQ(solids.size(), 6u);  // 4 legs, seat, backrest
  EXPECT_NEAR(solids[4].z_max_m, kChairSeatHeightM, 1e-12);
  EXPECT_NEAR(solids[5].X_map_solid.p.y, 0.25 - 0.5 * kChairBackrestDepthM, 1e-12);
  EXPECT_NEAR(solids[5].z_max_m, 0.9, 1e-12);
  EXPECT_TRUE(FurnitureSupportSurfaces(chair, 0).empty());
}

TEST(SimWorldTest, SupportSurfacesByFurnitureType) {
  Furniture desk{"desk", 0, FurnitureType::kDesk, {{1, 2}, 0.5}, {1.6, 0.8, 0.72}};
  auto s = FurnitureSupportSurfaces(desk, 3);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].furniture, 3);
  EXPECT_NEAR(s[0].z_m, 0.72, 1e-12);
  EXPECT_NEAR(s[0].size_x_m, 1.6 - 2 * kSupportMarginM, 1e-12);
  EXPECT_TRUE(std::isinf(s[0].clearance_m));
  EXPECT_NEAR(s[0].X_map_surface.yaw_rad, 0.5, 1e-12);

  Furniture bookcase{"bc", 0, FurnitureType::kBookcase, {{0, 0}, 0}, {0.8, 0.32, 1.9}};
  s = FurnitureSupportSurfaces(bookcase, 0);
  ASSERT_EQ(s.size(), 5u);  // boards at 0.08, 0.44, 0.80, 1.16, 1.52; the 1.9 m top is too high
  for (size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(s[i].level, static_cast<int>(i));
    EXPECT_NEAR(s[i].z_m, 0.08 + 0.36 * static_cast<double>(i), 1e-9);
    EXPECT_GE(s[i].clearance_m, kMinShelfClearanceM);
  }
  Furniture shelf{"sh", 0, FurnitureType::kShelf, {{0, 0}, 0}, {0.8, 0.4, 1.2}};
  s = FurnitureSupportSurfaces(shelf, 0);
  ASSERT_EQ(s.size(), 4u);  // boards at 0.10, 0.50, 0.90 and the top at 1.2
  EXPECT_NEAR(s.back().z_m, 1.2, 1e-12);
}

TEST(SimWorldTest, AppearanceDefaultsAndOverrides) {
  WorldSpec spec = TwoRooms();
  spec.rooms[1].floor_pattern = FloorPattern::kWood;
  auto world = BuildWorld(spec);
  ASSERT_TRUE(world.ok());
  EXPECT_EQ(world->rooms()[0].appearance, Info(RoomCategory::kOffice).default_appearance);
  EXPECT_EQ(world->rooms()[1].appearance.floor_pattern, FloorPattern::kWood);
  EXPECT_EQ(world->rooms()[1].appearance.wall_rgb, Info(RoomCategory::kKitchen).default_appearance.wall_rgb);
}

TEST(SimWorldTest, ProgrammaticSpecErrorsNameTheWorld) {
  WorldSpec spec = TwoRooms();
  spec.robot_start = {{20, 20}, 0};
  auto world = BuildWorld(spec);
  ASSERT_FALSE(world.ok());
  EXPECT_THAT(world.status().message(), HasSubstr("world 'two_rooms': robot.start: robot start [20, 20]"));
}

TEST(SimWorldTest, SampledTargetsLandOnSurfacesInAcceptedRooms) {
  WorldSpec spec = TwoRooms();
  spec.furniture = {{"desk", "a", FurnitureType::kDesk, {2, 3}, {1.6, 0.8, 0.72}, 0.0},
                    {"counter", "b", FurnitureType::kCounter, {6, 0.35}, {2.0, 0.6, 0.9}, 0.0},
                    {"shelf", "b", FurnitureType::kShelf, {7.7, 2}, {0.8, 0.4, 1.2}, std::numbers::pi / 2}};
  auto world = BuildWorld(spec);
  ASSERT_TRUE(world.ok()) << world.status();
  std::mt19937_64 rng(3);
  auto kitchens = [](const Room& r) { return r.category == RoomCategory::kKitchen; };
  std::vector<ObjectSpec> placed;
  for (int i = 0; i < 50; ++i) {
    auto o = SampleObjectPlacement(*world, ObjectLabel::kCerealBox, "target", kitchens, rng);
    ASSERT_TRUE(o.ok()) << o.status();
    ASSERT_TRUE(o->on.has_value());
    EXPECT_NE(*o->on, "desk");
    // Every sample is a valid world.
    auto with = WithObjects(*world, {*o});
    ASSERT_TRUE(with.ok()) << with.status();
    const Object& target = with->objects().back();
    EXPECT_EQ(with->rooms()[static_cast<size_t>(target.room)].category, RoomCategory::kKitchen);
    placed.push_back(*o);
  }
  // Same seed, same placements.
  std::mt19937_64 again(3);
  auto first = SampleObjectPlacement(*world, ObjectLabel::kCerealBox, "target", kitchens, again);
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(first->offset, placed[0].offset);
  EXPECT_EQ(first->on, placed[0].on);
  // No surface in the accepted rooms.
  auto none = SampleObjectPlacement(*world, ObjectLabel::kMug, "m", [](const Room& r) {
    return r.category == RoomCategory::kCorridor;
  }, rng);
  EXPECT_EQ(none.status().code(), absl::StatusCode::kNotFound);
}

TEST(SimWorldTest, WithObjectsKeepsDoorStatesAndValidates) {
  auto world = BuildWorld(TwoRooms());
  ASSERT_TRUE(world.ok());
  world->SetDoorOpen(0, false);
  ObjectSpec mug;
  mug.id = "mug";
  mug.label = ObjectLabel::kMug;
  mug.position = std::array<double, 3>{1, 3, 0};
  auto with = WithObjects(*world, {mug});
  ASSERT_TRUE(with.ok()) << with.status();
  EXPECT_FALSE(with->door_open(0));
  EXPECT_EQ(with->objects().size(), 1u);
  mug.position = std::array<double, 3>{10, 3, 0};
  auto bad = WithObjects(*world, {mug});
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), HasSubstr("objects[0].position: object 'mug' at [10, 3] is outside every room"));
}

TEST(SimVocabularyTest, TablesAreConsistentAndDocumented) {
  std::ifstream in("tools/sim/README.md");
  ASSERT_TRUE(in) << "run from the repo root";
  std::stringstream readme;
  readme << in.rdbuf();
  auto documented = [&](std::string_view name) {
    return readme.str().find(absl::StrCat("`", std::string(name), "`")) != std::string::npos;
  };
  std::set<std::string_view> names;
  for (const auto& c : AllRoomCategories()) {
    EXPECT_TRUE(names.insert(c.name).second) << c.name;
    EXPECT_EQ(ParseRoomCategory(c.name), c.category);
    EXPECT_EQ(&Info(c.category), &c);
    EXPECT_TRUE(documented(c.name)) << c.name;
  }
  for (const auto& t : AllFurnitureTypes()) {
    EXPECT_TRUE(names.insert(t.name).second) << t.name;
    EXPECT_EQ(ParseFurnitureType(t.name), t.type);
    EXPECT_TRUE(documented(t.name)) << t.name;
  }
  for (const auto& l : AllObjectLabels()) {
    EXPECT_TRUE(names.insert(l.name).second) << l.name;
    EXPECT_EQ(ParseObjectLabel(l.name), l.label);
    for (double s : l.size_m) EXPECT_GT(s, 0) << l.name;
    EXPECT_TRUE(documented(l.name)) << l.name;
  }
  for (const char* target : {"cereal_box", "stapler", "mug"}) EXPECT_TRUE(Info(*ParseObjectLabel(target)).is_target);
  EXPECT_FALSE(ParseObjectLabel("toaster").has_value());
}

TEST(SimWorldTest, NonFiniteProgrammaticInputIsRejected) {
  WorldSpec spec = TwoRooms();
  spec.doors[0].center = {4, NAN};
  EXPECT_THAT(BuildWorld(spec).status().message(), HasSubstr("doors[0].center: coordinates must be finite"));
  spec = TwoRooms();
  spec.rooms[1].polygon[2] = {1e12, 4};
  EXPECT_THAT(BuildWorld(spec).status().message(), HasSubstr("rooms[1].polygon: coordinates must be finite"));
  spec = TwoRooms();
  spec.robot_start.yaw_rad = INFINITY;
  EXPECT_THAT(BuildWorld(spec).status().message(), HasSubstr("robot.start"));
}

}  // namespace
}  // namespace avs::sim
