// The worlds in tools/sim/worlds/ load and are what they claim to be: the paper's
// test floor (§VIII) and its three-room environment (Fig. 11).
#include <algorithm>
#include <deque>
#include <map>
#include <set>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tools/sim/world/diff_drive.h"
#include "tools/sim/world/world_file.h"

namespace avs::sim {
namespace {

using ::testing::Contains;

int CountFurniture(const World& w, int room, FurnitureType type) {
  int n = 0;
  for (const Furniture& f : w.furniture()) n += f.room == room && f.type == type;
  return n;
}
int CountObjects(const World& w, int room, ObjectLabel label) {
  int n = 0;
  for (const Object& o : w.objects()) n += o.room == room && o.label == label;
  return n;
}

// Rooms a robot of the default size can drive into from its start (BFS on a
// 5 cm grid of collision-free positions).
std::set<int> ReachableRooms(const World& world) {
  const DiffDriveOptions robot;
  const HeightBand body{0.0, robot.body_height_m};
  const double cell = 0.05;
  const Box2& b = world.bounds();
  const int nx = static_cast<int>((b.max.x - b.min.x) / cell) + 1;
  const int ny = static_cast<int>((b.max.y - b.min.y) / cell) + 1;
  auto center = [&](int ix, int iy) { return Vec2{b.min.x + (ix + 0.5) * cell, b.min.y + (iy + 0.5) * cell}; };
  auto free = [&](Vec2 p) {
    return world.RoomAt(p) >= 0 && !world.obstacles().CircleCollision(p, robot.body_radius_m, body);
  };
  std::vector<char> seen(static_cast<size_t>(nx) * ny, 0);
  std::deque<std::pair<int, int>> queue;
  const Vec2 s = world.robot_start().p;
  const int sx = static_cast<int>((s.x - b.min.x) / cell), sy = static_cast<int>((s.y - b.min.y) / cell);
  queue.emplace_back(sx, sy);
  seen[static_cast<size_t>(sy) * nx + sx] = 1;
  std::set<int> rooms;
  while (!queue.empty()) {
    const auto [ix, iy] = queue.front();
    queue.pop_front();
    rooms.insert(world.RoomAt(center(ix, iy)));
    for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
      const int jx = ix + dx, jy = iy + dy;
      if (jx < 0 || jy < 0 || jx >= nx || jy >= ny) continue;
      char& v = seen[static_cast<size_t>(jy) * nx + jx];
      if (v || !free(center(jx, jy))) continue;
      v = 1;
      queue.emplace_back(jx, jy);
    }
  }
  return rooms;
}

void ExpectNoTargets(const World& world) {
  for (const Object& o : world.objects()) EXPECT_FALSE(Info(o.label).is_target) << o.id;
}

TEST(SimShippedWorldsTest, CasFloorIsThePapersTestFloor) {
  auto loaded = LoadWorld("tools/sim/worlds/cas_floor.yaml");
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const World& w = *loaded;
  EXPECT_EQ(w.name(), "cas_floor");
  EXPECT_NEAR(w.bounds().max.x - w.bounds().min.x, 33.0, 1e-9);
  EXPECT_NEAR(w.bounds().max.y - w.bounds().min.y, 12.0, 1e-9);
  std::map<RoomCategory, int> categories;
  double area = 0;
  for (const Room& r : w.rooms()) ++categories[r.category], area += r.area_m2;
  EXPECT_EQ(w.rooms().size(), 15u);
  EXPECT_EQ(categories[RoomCategory::kOffice], 12);
  EXPECT_EQ(categories[RoomCategory::kKitchen], 1);
  EXPECT_EQ(categories[RoomCategory::kMeetingRoom], 1);
  EXPECT_EQ(categories[RoomCategory::kCorridor], 1);
  EXPECT_NEAR(area, 33.0 * 12.0, 1e-6);  // the rooms tile the floor

  // A corridor connects everything; doors about 0.9 m.
  const int corridor = w.FindRoom("corridor");
  for (const Door& d : w.doors()) {
    EXPECT_THAT(d.rooms, Contains(corridor)) << d.id;
    EXPECT_GE(d.width_m, 0.8);
    EXPECT_LE(d.width_m, 1.0);
  }
  for (size_t r = 0; r < w.rooms().size(); ++r) EXPECT_FALSE(w.rooms()[r].doors.empty()) << w.rooms()[r].id;

  // The robot starts at the corridor's west end.
  EXPECT_EQ(w.RoomAt(w.robot_start().p), corridor);
  EXPECT_LT(w.robot_start().p.x, 2.0);

  // Furnished by category.
  for (size_t i = 0; i < w.rooms().size(); ++i) {
    const int r = static_cast<int>(i);
    const Room& room = w.rooms()[i];
    switch (room.category) {
      case RoomCategory::kOffice:
        EXPECT_GE(CountFurniture(w, r, FurnitureType::kDesk), 1) << room.id;
        EXPECT_GE(CountFurniture(w, r, FurnitureType::kChair), 1) << room.id;
        EXPECT_GE(CountFurniture(w, r, FurnitureType::kShelf) + CountFurniture(w, r, FurnitureType::kBookcase), 1);
        EXPECT_EQ(CountObjects(w, r, ObjectLabel::kMonitor), CountFurniture(w, r, FurnitureType::kDesk)) << room.id;
        EXPECT_EQ(CountObjects(w, r, ObjectLabel::kKeyboard), CountFurniture(w, r, FurnitureType::kDesk)) << room.id;
        break;
      case RoomCategory::kKitchen:
        EXPECT_GE(CountFurniture(w, r, FurnitureType::kCounter), 1);
        EXPECT_GE(CountFurniture(w, r, FurnitureType::kCabinet), 1);
        EXPECT_GE(CountFurniture(w, r, FurnitureType::kTable), 1);
        for (ObjectLabel l : {ObjectLabel::kFridge, ObjectLabel::kCoffeeMachine, ObjectLabel::kSink,
                              ObjectLabel::kMicrowave}) {
          EXPECT_EQ(CountObjects(w, r, l), 1) << Name(l);
        }
        break;
      case RoomCategory::kMeetingRoom:
        EXPECT_EQ(CountFurniture(w, r, FurnitureType::kTable), 1);
        EXPECT_GE(CountFurniture(w, r, FurnitureType::kChair), 6);
        EXPECT_EQ(CountObjects(w, r, ObjectLabel::kWhiteboard), 1);
        EXPECT_EQ(CountObjects(w, r, ObjectLabel::kProjector), 1);
        break;
      default:
        break;
    }
  }
  ExpectNoTargets(w);

  // Every room can be driven into from the start (doors not blocked by furniture).
  const std::set<int> reachable = ReachableRooms(w);
  for (size_t r = 0; r < w.rooms().size(); ++r) EXPECT_TRUE(reachable.contains(static_cast<int>(r))) << w.rooms()[r].id;
}

TEST(SimShippedWorldsTest, CasFloorTakesThePapersTargets) {
  auto w = LoadWorld("tools/sim/worlds/cas_floor.yaml");
  ASSERT_TRUE(w.ok()) << w.status();
  std::mt19937_64 rng(1);
  // §VIII-A footnote 4 (PaperTargetRooms): cereal box in the kitchen, stapler in an office or
  // the meeting room, mug in any room but the corridor.
  const std::vector<std::pair<ObjectLabel, std::vector<RoomCategory>>> protocol = {
      {ObjectLabel::kCerealBox, {RoomCategory::kKitchen}},
      {ObjectLabel::kStapler, {RoomCategory::kOffice, RoomCategory::kMeetingRoom}},
      {ObjectLabel::kMug, {RoomCategory::kOffice, RoomCategory::kMeetingRoom, RoomCategory::kKitchen}},
  };
  for (const auto& [label, categories] : protocol) {
    for (int trial = 0; trial < 20; ++trial) {
      auto target = SampleObjectPlacement(*w, label, "target", PaperTargetRooms(label), rng);
      ASSERT_TRUE(target.ok()) << target.status();
      auto with = WithObjects(*w, {*target});
      ASSERT_TRUE(with.ok()) << with.status();
      const RoomCategory room = with->rooms()[static_cast<size_t>(with->objects().back().room)].category;
      EXPECT_NE(std::find(categories.begin(), categories.end(), room), categories.end()) << Name(label);
    }
  }
}

TEST(SimShippedWorldsTest, ThreeRoomsIsFigure11) {
  auto loaded = LoadWorld("tools/sim/worlds/three_rooms.yaml");
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const World& w = *loaded;
  ASSERT_EQ(w.rooms().size(), 4u);
  const int corridor = w.FindRoom("corridor"), kitchen = w.FindRoom("kitchen");
  const int office1 = w.FindRoom("office1"), office2 = w.FindRoom("office2");
  ASSERT_GE(corridor, 0);
  ASSERT_GE(kitchen, 0);
  ASSERT_GE(office1, 0);
  ASSERT_GE(office2, 0);
  EXPECT_EQ(w.rooms()[static_cast<size_t>(kitchen)].category, RoomCategory::kKitchen);
  EXPECT_EQ(w.rooms()[static_cast<size_t>(office1)].category, RoomCategory::kOffice);
  EXPECT_EQ(w.rooms()[static_cast<size_t>(office2)].category, RoomCategory::kOffice);
  EXPECT_EQ(w.rooms()[static_cast<size_t>(office2)].appearance.floor_pattern, FloorPattern::kWood);
  // Each room has one door, to the corridor, in the order office1, kitchen, office2
  // going east from the start.
  std::vector<std::pair<double, int>> along;
  for (const Door& d : w.doors()) {
    EXPECT_THAT(d.rooms, Contains(corridor));
    along.emplace_back(d.center.x, d.rooms[0] == corridor ? d.rooms[1] : d.rooms[0]);
  }
  std::sort(along.begin(), along.end());
  ASSERT_EQ(along.size(), 3u);
  EXPECT_EQ(along[0].second, office1);
  EXPECT_EQ(along[1].second, kitchen);
  EXPECT_EQ(along[2].second, office2);
  EXPECT_EQ(w.RoomAt(w.robot_start().p), corridor);
  ExpectNoTargets(w);
  EXPECT_EQ(ReachableRooms(w).size(), 4u);
  // Closing the kitchen door (run c) cuts the kitchen off.
  World closed = w;
  ASSERT_TRUE(closed.SetDoorOpen("d_kitchen", false).ok());
  EXPECT_FALSE(ReachableRooms(closed).contains(kitchen));
}

}  // namespace
}  // namespace avs::sim
