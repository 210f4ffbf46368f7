// Every world-validation error names file, line and what is wrong.
#include "tools/sim/world/world_file.h"

#include <random>
#include <string>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace avs::sim {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;

// Line numbers matter below: each entity is on one line.
constexpr char kBase[] = R"(name: test
rooms:
  - {id: corridor, category: corridor, polygon: [[0, 4], [12, 4], [12, 6], [0, 6]]}
  - {id: kitchen, category: kitchen, polygon: [[0, 0], [4, 0], [4, 4], [0, 4]]}
  - {id: office, category: office, polygon: [[4, 0], [8, 0], [8, 4], [4, 4]]}
  - {id: closet, category: storage, polygon: [[8, 0], [9, 0], [9, 4], [8, 4]]}
  - {id: store, category: storage, polygon: [[20, 0], [22, 0], [22, 2], [20, 2]]}
doors:
  - {id: d1, rooms: [corridor, kitchen], center: [2.0, 4.0], width: 0.9, open: true}
  - {id: d2, rooms: [corridor, office], center: [6.0, 4.0], width: 0.9, open: false}
furniture:
  - {id: counter_1, room: kitchen, type: counter, center: [1.0, 0.4], size: [1.8, 0.6, 0.9], yaw: 0}
  - {id: desk_1, room: office, type: desk, center: [6.0, 0.5], size: [1.6, 0.8, 0.72]}
  - {id: chair_1, room: office, type: chair, center: [6.0, 1.3], size: [0.5, 0.5, 0.9], yaw: 3.14159}
  - {id: shelf_1, room: office, type: bookcase, center: [7.8, 2.0], size: [0.8, 0.3, 1.9], yaw: -1.5708}
objects:
  - {id: cm_1, label: coffee_machine, on: counter_1, offset: [0.5, 0.0]}
  - {id: plant_1, label: plant, position: [11.5, 5.5]}
  - {id: book_1, label: book, on: shelf_1, level: 0, offset: [0.0, 0.0]}
robot: {start: [1.0, 5.0, 0.0]}
)";

int LineOf(const std::string& text, const std::string& needle) {
  const size_t at = text.find(needle);
  if (at == std::string::npos) return -1;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

TEST(SimWorldFileTest, BaseWorldLoads) {
  auto world = ParseWorld(kBase, "test.yaml");
  ASSERT_TRUE(world.ok()) << world.status();
  EXPECT_EQ(world->name(), "test");
  EXPECT_EQ(world->rooms().size(), 5u);
  EXPECT_EQ(world->doors().size(), 2u);
  EXPECT_FALSE(world->door_open(world->FindDoor("d2")));
  EXPECT_TRUE(world->door_open(world->FindDoor("d1")));
  EXPECT_EQ(world->objects()[static_cast<size_t>(world->FindObject("book_1"))].level, 0);
  EXPECT_NEAR(world->objects()[static_cast<size_t>(world->FindObject("cm_1"))].z_m, 0.9, 1e-12);
}

TEST(SimWorldFileTest, DesignDocExampleLoads) {
  // The core schema of DESIGN.md §6, verbatim.
  constexpr char kExample[] = R"(name: three_rooms
rooms:                       # simple polygons, metres, map frame, counter-clockwise
  - {id: corridor, category: corridor, polygon: [[0,4],[12,4],[12,6],[0,6]]}
  - {id: kitchen,  category: kitchen,  polygon: [[0,0],[4,0],[4,4],[0,4]]}
doors:                       # an opening in the wall two rooms share
  - {id: d1, rooms: [corridor, kitchen], center: [2.0, 4.0], width: 0.9, open: true}
furniture:
  - {id: counter_1, room: kitchen, type: counter, center: [1.0, 0.4], size: [1.8, 0.6, 0.9], yaw: 0}
objects:                     # objects always present (landmarks, distractors)
  - {id: cm_1, label: coffee_machine, on: counter_1, offset: [0.5, 0.0]}
robot: {start: [1.0, 5.0, 0.0]}   # x, y, yaw
)";
  auto world = ParseWorld(kExample, "example.yaml");
  ASSERT_TRUE(world.ok()) << world.status();
}

TEST(SimWorldFileTest, MissingFileIsNotFound) {
  auto world = LoadWorld("/nonexistent/world.yaml");
  EXPECT_EQ(world.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(world.status().message(), HasSubstr("/nonexistent/world.yaml"));
}

TEST(SimWorldFileTest, MutatedWorldsNeverCrash) {
  // A cheap, deterministic stand-in for the fuzzer (world_file_fuzz.cc):
  // every mutation of a valid file either loads or fails with InvalidArgument.
  std::mt19937_64 rng(99);
  const std::string base = kBase;
  const char* splices[] = {"[", "]", "{", "}", ",", ":", "-", "1e9", "nan", ".inf", "0", "-1", "\n", "  ", "id: x"};
  int loaded = 0;
  for (int i = 0; i < 3000; ++i) {
    std::string text = base;
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < edits; ++e) {
      const size_t at = rng() % text.size();
      switch (rng() % 3) {
        case 0: text.erase(at, 1 + rng() % 4); break;
        case 1: text.insert(at, splices[rng() % std::size(splices)]); break;
        default: text[at] = static_cast<char>(32 + rng() % 95); break;
      }
    }
    auto world = ParseWorld(text, "m.yaml");
    if (world.ok()) {
      ++loaded;
    } else {
      EXPECT_EQ(world.status().code(), absl::StatusCode::kInvalidArgument) << world.status();
      EXPECT_THAT(std::string(world.status().message()), ::testing::StartsWith("m.yaml"));
    }
  }
  EXPECT_GT(loaded, 0);  // some mutations are harmless (e.g. in a number's last digit)
}

struct BadWorld {
  const char* name;
  const char* from;    // replaced in kBase ...
  const char* to;      // ... by this
  const char* path;    // key path named in the error
  const char* what;    // substring of the error
  const char* line_of = nullptr;  // text on the reported line (default: `to`)
};

// gtest prints the case by name.
void PrintTo(const BadWorld& c, std::ostream* os) { *os << c.name; }

class SimBadWorldTest : public ::testing::TestWithParam<BadWorld> {};

TEST_P(SimBadWorldTest, ReportsFileLineAndProblem) {
  const BadWorld& c = GetParam();
  std::string text = kBase;
  const size_t at = text.find(c.from);
  ASSERT_NE(at, std::string::npos) << c.from;
  ASSERT_EQ(text.find(c.from, at + 1), std::string::npos) << "ambiguous: " << c.from;
  text.replace(at, std::string(c.from).size(), c.to);
  const int line = LineOf(text, c.line_of ? c.line_of : c.to);
  ASSERT_GT(line, 0);

  auto world = ParseWorld(text, "test.yaml");
  ASSERT_FALSE(world.ok()) << c.name;
  EXPECT_EQ(world.status().code(), absl::StatusCode::kInvalidArgument);
  const std::string message(world.status().message());
  EXPECT_THAT(message, MatchesRegex(absl::StrCat("test\\.yaml:", line, ":[0-9]+: .*")));
  EXPECT_THAT(message, HasSubstr(absl::StrCat(": ", c.path, ": ")));
  EXPECT_THAT(message, HasSubstr(c.what));
}

const BadWorld kBadWorlds[] = {
    // Rooms.
    {"OverlappingRooms", "[[4, 0], [8, 0], [8, 4], [4, 4]]", "[[3, 0], [8, 0], [8, 4], [3, 4]]",
     "rooms[2].polygon", "room 'office' overlaps room 'kitchen'"},
    {"ClockwisePolygon", "[[0, 0], [4, 0], [4, 4], [0, 4]]", "[[0, 0], [0, 4], [4, 4], [4, 0]]",
     "rooms[1].polygon", "clockwise"},
    {"SelfIntersectingPolygon", "[[0, 0], [4, 0], [4, 4], [0, 4]]", "[[0, 0], [4, 4], [4, 0], [0, 4]]",
     "rooms[1].polygon", "self-intersecting"},
    {"DegenerateTwoVertices", "[[0, 0], [4, 0], [4, 4], [0, 4]]", "[[0, 0], [4, 0]]", "rooms[1].polygon",
     "degenerate polygon: needs at least 3 vertices"},
    {"DegenerateRepeatedVertex", "[[0, 0], [4, 0], [4, 4], [0, 4]]", "[[0, 0], [4, 0], [4, 0], [0, 4]]",
     "rooms[1].polygon", "degenerate polygon: vertices 1 and 2 coincide"},
    {"DegenerateZeroArea", "[[0, 0], [4, 0], [4, 4], [0, 4]]", "[[0, 0], [4, 0], [2, 0.01]]",
     "rooms[1].polygon", "degenerate polygon: area"},
    {"UnknownCategory", "category: kitchen", "category: bathroom", "rooms[1].category",
     "expected one of {corridor, office, kitchen, meeting_room, printer_room, restroom, storage}, got 'bathroom'"},
    {"UnknownRoomKey", "category: storage, polygon: [[20", "category: storage, colour: red, polygon: [[20",
     "rooms[4].colour", "unknown key"},
    {"BadAppearance", "{id: store, category: storage,", "{id: store, category: storage, appearance: {wall_rgb: [0, 300, 0]},",
     "rooms[4].appearance.wall_rgb", "colour components must be in [0, 255]"},
    // Ids.
    {"DuplicateRoomId", "{id: office, category: office", "{id: kitchen, category: office", "rooms[2].id",
     "duplicate id 'kitchen' (already used by rooms[1] at test.yaml:4:"},
    {"DuplicateIdAcrossKinds", "{id: desk_1,", "{id: d2,", "furniture[1].id",
     "duplicate id 'd2' (already used by doors[1] at test.yaml:10:", "{id: d2, room: office"},
    // Doors.
    {"DoorOffTheSharedWall", "center: [2.0, 4.0]", "center: [2.0, 4.3]", "doors[0].center",
     "door 'd1' at [2, 4.3] is not on a wall shared by rooms 'corridor' and 'kitchen'"},
    {"DoorOnWallOfOtherRooms", "rooms: [corridor, kitchen], center: [2.0, 4.0]",
     "rooms: [office, kitchen], center: [2.0, 4.0]", "doors[0].center",
     "is not on a wall shared by rooms 'office' and 'kitchen'"},
    {"DoorBetweenRoomsSharingNoWall", "rooms: [corridor, kitchen]", "rooms: [corridor, store]", "doors[0].rooms",
     "rooms 'corridor' and 'store' share no wall"},
    {"DoorWiderThanSharedWall", "open: false}", "open: false}\n  - {id: d3, rooms: [corridor, closet], center: [8.5, 4.0], width: 1.2}",
     "doors[2].width", "door 'd3' is 1.2 m wide, wider than the wall [8, 4]-[9, 4] (1 m)", "id: d3"},
    {"DoorRunsPastWallEnd", "open: false}", "open: false}\n  - {id: d3, rooms: [corridor, closet], center: [8.8, 4.0], width: 0.9}",
     "doors[2].center", "runs past the end of the wall", "id: d3"},
    {"DoorUnknownRoom", "rooms: [corridor, office]", "rooms: [corridor, attic]", "doors[1].rooms",
     "unknown room 'attic'"},
    {"DoorToItself", "rooms: [corridor, office]", "rooms: [office, office]", "doors[1].rooms",
     "must connect two different rooms"},
    {"OverlappingDoors", "rooms: [corridor, office], center: [6.0, 4.0]", "rooms: [corridor, kitchen], center: [2.5, 4.0]",
     "doors[1].center", "overlaps door 'd1'"},
    // Furniture.
    {"FurnitureOutsideItsRoom", "center: [1.0, 0.4], size: [1.8, 0.6, 0.9]", "center: [1.0, 0.2], size: [1.8, 0.6, 0.9]",
     "furniture[0].center", "furniture 'counter_1' (1.8 x 0.6 m at [1, 0.2]) sticks out of its room 'kitchen'"},
    {"FurnitureInTheWrongRoom", "{id: desk_1, room: office", "{id: desk_1, room: kitchen", "furniture[1].center",
     "sticks out of its room 'kitchen'"},
    {"FurnitureUnknownRoom", "{id: desk_1, room: office", "{id: desk_1, room: attic", "furniture[1].room",
     "unknown room 'attic'"},
    {"FurnitureUnknownType", "type: desk", "type: bed", "furniture[1].type", "got 'bed'"},
    {"FurnitureBadSize", "size: [1.6, 0.8, 0.72]", "size: [1.6, 0.8]", "furniture[1].size",
     "expected a list of 3 values"},
    // Objects.
    {"UnknownLabel", "label: plant", "label: toaster", "objects[1].label", "got 'toaster'"},
    {"ObjectOnMissingFurniture", "on: counter_1", "on: counter_9", "objects[0].on",
     "object 'cm_1' is on missing furniture 'counter_9'"},
    {"ObjectOffTheFurniture", "offset: [0.5, 0.0]", "offset: [1.0, 0.0]", "objects[0].offset",
     "does not fit on the top of 'counter_1' (usable 1.76 x 0.56 m)"},
    {"ObjectOnFurnitureWithoutSurface", "on: shelf_1, level: 0", "on: chair_1", "objects[2].on",
     "furniture 'chair_1' (a chair) has no support surface"},
    {"ObjectLevelOutOfRange", "level: 0", "level: 9", "objects[2].level", "has support levels 0..4, got 9"},
    {"ObjectTooTallForShelf", "{id: book_1, label: book", "{id: book_1, label: monitor", "objects[2].level",
     "does not fit under the 0.34 m clearance of shelf level 0"},
    {"ObjectOutsideEveryRoom", "position: [11.5, 5.5]", "position: [30, 30]", "objects[1].position",
     "object 'plant_1' at [30, 30] is outside every room"},
    {"ObjectStraddlingAWall", "position: [11.5, 5.5]", "position: [11.5, 5.9]", "objects[1].position",
     "sticks out of room 'corridor'"},
    {"ObjectInsideFurniture", "position: [11.5, 5.5]", "position: [1.0, 0.4]", "objects[1].position",
     "object 'plant_1' overlaps furniture 'counter_1'"},
    {"ObjectsOverlapOnASurface", "on: shelf_1, level: 0, offset: [0.0, 0.0]", "on: counter_1, offset: [0.6, 0.0]",
     "objects[2].offset", "object 'book_1' overlaps object 'cm_1'"},
    {"ObjectOnAndPosition", "position: [11.5, 5.5]", "position: [11.5, 5.5], on: counter_1", "objects[1]",
     "needs either 'on'"},
    {"ObjectOffsetWithoutOn", "position: [11.5, 5.5]", "position: [11.5, 5.5], offset: [0, 0]", "objects[1].offset",
     "'offset' needs 'on'"},
    // Robot.
    {"RobotStartOutsideEveryRoom", "start: [1.0, 5.0, 0.0]", "start: [15.0, 5.0, 0.0]", "robot.start",
     "robot start [15, 5] is outside every room"},
    {"RobotStartInsideFurniture", "start: [1.0, 5.0, 0.0]", "start: [1.0, 0.4, 0.0]", "robot.start",
     "robot start [1, 0.4] is inside furniture 'counter_1'"},
    {"RobotMissing", "robot: {start: [1.0, 5.0, 0.0]}", "robots: {start: [1.0, 5.0, 0.0]}", "robot",
     "missing required key", "name: test"},
    {"RobotStartNotAPose", "start: [1.0, 5.0, 0.0]", "start: [1.0, 5.0]", "robot.start",
     "expected a list of 3 values"},
};

INSTANTIATE_TEST_SUITE_P(SimWorldErrors, SimBadWorldTest, ::testing::ValuesIn(kBadWorlds),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace avs::sim
