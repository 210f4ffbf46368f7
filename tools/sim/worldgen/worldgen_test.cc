// The world generator keeps the contract of worldgen.h over many seeds and
// every layout: worlds validate as files, every room can be driven into (or is
// behind a closed door by the documented rule), rooms open onto rooms when asked,
// the category mix is what the options say, and output is reproducible.
#include "tools/sim/worldgen/worldgen.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <functional>
#include <random>
#include <set>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tools/sim/world/world_file.h"
#include "tools/sim/worldgen/world_yaml.h"
#include "tools/sim/worldgen/worldgen_testing.h"

namespace avs::sim::worldgen {
namespace {

using ::testing::HasSubstr;
using ::testing::IsEmpty;

constexpr Layout kLayouts[] = {Layout::kDoubleLoaded, Layout::kLShaped, Layout::kTwoCorridorsLobby};

bool IsCirculation(const World& w, int room) {
  return w.rooms()[static_cast<size_t>(room)].category == RoomCategory::kCorridor;
}
// A door between two circulation spaces (never closed by the generator).
bool JoinsCirculation(const World& w, const Door& d) { return IsCirculation(w, d.rooms[0]) && IsCirculation(w, d.rooms[1]); }

std::set<int> ReachableSet(const World& w) {
  std::set<int> out;
  const std::vector<bool> r = RoomsReachableFromStart(w);
  for (size_t i = 0; i < r.size(); ++i) {
    if (r[i]) out.insert(static_cast<int>(i));
  }
  return out;
}

std::string RoomNames(const World& w, const std::set<int>& rooms) {
  std::string s;
  for (int r : rooms) s += w.rooms()[static_cast<size_t>(r)].id + " ";
  return s;
}

WorldGenOptions Options(Layout layout, uint64_t seed, int rooms) {
  WorldGenOptions o;
  o.layout = layout;
  o.seed = seed;
  o.rooms = rooms;
  return o;
}

// The YAML without its header comment; with open_all, every door written open.
std::string Body(const std::string& yaml, bool open_all = false) {
  std::string out;
  size_t pos = 0;
  while (pos < yaml.size()) {
    const size_t end = std::min(yaml.find('\n', pos), yaml.size());
    std::string line = yaml.substr(pos, end - pos);
    pos = end + 1;
    if (line.rfind("#", 0) == 0) continue;
    if (open_all) {
      if (const size_t k = line.find("open: false"); k != std::string::npos) line.replace(k, 11, "open: true");
    }
    out += line + "\n";
  }
  return out;
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "_" + name)).string();
}

// ---- Many seeds x every layout ------------------------------------------------

struct SeedCase {
  Layout layout;
  uint64_t seed;
  int rooms;
  double inner_room_fraction;
};

// 30 seeds per layout, 1 to 40 rooms, every third with many rooms opening onto rooms.
std::vector<SeedCase> SeedCases() {
  std::vector<SeedCase> cases;
  for (Layout l : kLayouts) {
    for (uint64_t seed = 1; seed <= 30; ++seed) {
      cases.push_back({l, seed, 1 + static_cast<int>((seed * 7) % 40), seed % 3 == 0 ? 0.4 : 0.15});
    }
  }
  return cases;
}

class SimWorldgenSeedTest : public ::testing::TestWithParam<SeedCase> {};

TEST_P(SimWorldgenSeedTest, LoadsAndEveryRoomCanBeDrivenInto) {
  const SeedCase c = GetParam();
  WorldGenOptions o = Options(c.layout, c.seed, c.rooms);
  o.inner_room_fraction = c.inner_room_fraction;
  auto gen = GenerateWorld(o);
  ASSERT_TRUE(gen.ok()) << gen.status();

  // The file loads with the project's own loader.
  const std::string path = TempPath(DefaultWorldName(o) + ".yaml");
  {
    std::ofstream(path, std::ios::binary) << gen->yaml;
  }
  auto loaded = LoadWorld(path);
  std::filesystem::remove(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const World& w = *loaded;
  EXPECT_EQ(w.name(), DefaultWorldName(o));

  // Rooms: K requested plus the circulation spaces; the mix as resolved.
  std::map<RoomCategory, int> categories;
  int circulation = 0;
  for (const Room& r : w.rooms()) ++categories[r.category];
  circulation = categories[RoomCategory::kCorridor];
  EXPECT_EQ(circulation, c.layout == Layout::kTwoCorridorsLobby ? 3 : 1);
  EXPECT_EQ(static_cast<int>(w.rooms().size()), c.rooms + circulation);
  const CategoryCounts counts = *ResolveCategoryMix(c.rooms, {});
  EXPECT_EQ(gen->counts, counts);
  for (RoomCategory cat : {RoomCategory::kOffice, RoomCategory::kKitchen, RoomCategory::kMeetingRoom,
                           RoomCategory::kPrinterRoom, RoomCategory::kRestroom, RoomCategory::kStorage}) {
    EXPECT_EQ(categories[cat], counts.Of(cat)) << Name(cat);
  }

  // The robot starts in a corridor; every room has a door; nothing is a target.
  const int start = w.RoomAt(w.robot_start().p);
  ASSERT_GE(start, 0);
  EXPECT_TRUE(IsCirculation(w, start));
  for (const Room& r : w.rooms()) EXPECT_FALSE(r.doors.empty()) << r.id;
  EXPECT_THAT(testing::FurnishingProblems(w), IsEmpty());
  EXPECT_TRUE(gen->closed_doors.empty());

  // With every door open, a robot of radius 0.25 m gets into every room, and
  // to (nearly) all of the free floor of each.
  const testing::DrivableArea area = testing::FloodFill(w, w.robot_start().p);
  for (size_t r = 0; r < w.rooms().size(); ++r) {
    ASSERT_TRUE(area.rooms.contains(static_cast<int>(r))) << w.rooms()[r].id << " cannot be driven into";
    if (IsCirculation(w, static_cast<int>(r))) continue;
    EXPECT_GE(static_cast<double>(area.reached_cells[r]) / area.free_cells[r], 0.95) << w.rooms()[r].id;
  }
  EXPECT_EQ(ReachableSet(w).size(), w.rooms().size());

  // Rooms that open onto rooms have exactly one door, to a room that is not a corridor.
  const std::set<std::string> inner(gen->inner_rooms.begin(), gen->inner_rooms.end());
  for (size_t r = 0; r < w.rooms().size(); ++r) {
    const Room& room = w.rooms()[r];
    if (IsCirculation(w, static_cast<int>(r))) continue;
    int to_corridor = 0, to_room = 0;
    for (int d : room.doors) {
      const Door& door = w.doors()[static_cast<size_t>(d)];
      const int other = door.rooms[0] == static_cast<int>(r) ? door.rooms[1] : door.rooms[0];
      (IsCirculation(w, other) ? to_corridor : to_room) += 1;
    }
    if (inner.contains(room.id)) {
      EXPECT_EQ(to_corridor, 0) << room.id;
      EXPECT_EQ(to_room, 1) << room.id;
    } else {
      EXPECT_GE(to_corridor, 1) << room.id << " has no door to a corridor";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, SimWorldgenSeedTest, ::testing::ValuesIn(SeedCases()),
                         [](const ::testing::TestParamInfo<SeedCase>& info) {
                           return std::string(LayoutName(info.param.layout)) + "_seed" +
                                  std::to_string(info.param.seed) + "_k" + std::to_string(info.param.rooms);
                         });

// ---- Closed doors -----------------------------------------------------------------

class SimWorldgenClosedDoorsTest : public ::testing::TestWithParam<std::tuple<Layout, double>> {};

TEST_P(SimWorldgenClosedDoorsTest, FollowTheRuleAndBlock) {
  const auto [layout, fraction] = GetParam();
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    WorldGenOptions o = Options(layout, seed, 6 + static_cast<int>(seed) * 2);
    o.closed_door_fraction = fraction;
    auto gen = GenerateWorld(o);
    ASSERT_TRUE(gen.ok()) << gen.status();
    const World& w = gen->world;

    int closable = 0, closed = 0, open_corridor_doors = 0;
    std::set<std::string> closed_ids;
    for (size_t d = 0; d < w.doors().size(); ++d) {
      const Door& door = w.doors()[d];
      if (JoinsCirculation(w, door)) {
        EXPECT_TRUE(w.door_open(static_cast<int>(d))) << door.id << ": openings between corridors stay open";
        continue;
      }
      ++closable;
      if (!w.door_open(static_cast<int>(d))) {
        ++closed;
        closed_ids.insert(door.id);
      } else if (IsCirculation(w, door.rooms[0]) || IsCirculation(w, door.rooms[1])) {
        ++open_corridor_doors;
      }
    }
    EXPECT_EQ(closed_ids, std::set<std::string>(gen->closed_doors.begin(), gen->closed_doors.end()));
    const int wanted = static_cast<int>(std::lround(fraction * closable));
    if (closed != wanted) {
      // Only the keep-one-room-reachable rule may reopen a door: then the one
      // open corridor door is the reopened one.
      EXPECT_EQ(closed, wanted - 1);
      EXPECT_EQ(open_corridor_doors, 1);
    }
    if (fraction == 1.0) {
      EXPECT_EQ(closed, closable - 1);
    }

    // Geometry agrees with the door graph: closed doors block the robot.
    const std::set<int> by_doors = ReachableSet(w);
    const testing::DrivableArea area = testing::FloodFill(w, w.robot_start().p);
    EXPECT_EQ(area.rooms, by_doors) << "driven: " << RoomNames(w, area.rooms) << "\ndoor graph: " << RoomNames(w, by_doors);
    int reachable_rooms = 0;
    std::string unreachable;
    for (size_t r = 0; r < w.rooms().size(); ++r) {
      if (by_doors.contains(static_cast<int>(r))) {
        reachable_rooms += !IsCirculation(w, static_cast<int>(r));
      } else {
        unreachable += (unreachable.empty() ? "" : ", ") + w.rooms()[r].id;
      }
    }
    EXPECT_GE(reachable_rooms, 1) << "the start is cut off from every room";
    EXPECT_THAT(gen->yaml, HasSubstr("unreachable from the start: " + (unreachable.empty() ? "none" : unreachable) + ".\n"));

    // Opening every door makes everything reachable again.
    World opened = w;
    for (size_t d = 0; d < w.doors().size(); ++d) opened.SetDoorOpen(static_cast<int>(d), true);
    EXPECT_EQ(ReachableSet(opened).size(), w.rooms().size());

    // Door states come from their own random stream: apart from them (and the
    // header that reports them) the world is the one with every door open.
    WorldGenOptions all_open = o;
    all_open.closed_door_fraction = 0.0;
    auto base = GenerateWorld(all_open);
    ASSERT_TRUE(base.ok()) << base.status();
    EXPECT_EQ(Body(base->yaml), Body(gen->yaml, /*open_all=*/true));
  }
}

INSTANTIATE_TEST_SUITE_P(Fractions, SimWorldgenClosedDoorsTest,
                         ::testing::Combine(::testing::ValuesIn(kLayouts), ::testing::Values(0.2, 0.5, 1.0)),
                         [](const ::testing::TestParamInfo<std::tuple<Layout, double>>& info) {
                           return std::string(LayoutName(std::get<0>(info.param))) + "_" +
                                  std::to_string(std::lround(std::get<1>(info.param) * 100));
                         });

// ---- Rooms onto rooms -----------------------------------------------------------

TEST(SimWorldgenTest, RoomsOpenOntoRoomsWhenAsked) {
  for (Layout layout : kLayouts) {
    for (auto [fraction, expected] : {std::pair{0.0, 0}, std::pair{0.25, 3}, std::pair{0.5, 6}}) {
      SCOPED_TRACE(::testing::Message() << LayoutName(layout) << " fraction " << fraction);
      WorldGenOptions o = Options(layout, 11, 12);
      o.inner_room_fraction = fraction;
      o.mix = {0, 0, 0, 0, 0};  // offices only: every room may be inner or host
      auto gen = GenerateWorld(o);
      ASSERT_TRUE(gen.ok()) << gen.status();
      const World& w = gen->world;
      ASSERT_EQ(static_cast<int>(gen->inner_rooms.size()), expected);
      for (const std::string& id : gen->inner_rooms) {
        const int r = w.FindRoom(id);
        ASSERT_GE(r, 0);
        const Room& room = w.rooms()[static_cast<size_t>(r)];
        ASSERT_EQ(room.doors.size(), 1u) << id;
        const Door& door = w.doors()[static_cast<size_t>(room.doors[0])];
        const int host = door.rooms[0] == r ? door.rooms[1] : door.rooms[0];
        ASSERT_FALSE(IsCirculation(w, host)) << id;
        // Reachable only through the host: closing the host's other doors cuts it off,
        // though the host itself is driven into.
        World cut = w;
        for (int d : w.rooms()[static_cast<size_t>(host)].doors) {
          if (d != room.doors[0]) cut.SetDoorOpen(d, false);
        }
        EXPECT_TRUE(testing::FloodFill(w, w.robot_start().p).rooms.contains(r)) << id;
        EXPECT_FALSE(testing::FloodFill(cut, cut.robot_start().p).rooms.contains(r)) << id;
      }
      // The header names them.
      for (const std::string& id : gen->inner_rooms) EXPECT_THAT(gen->yaml, HasSubstr(id + " (through "));
    }
  }
}

TEST(SimWorldgenTest, InnerRoomsDefaultAndLimits) {
  // Default fraction 0.15 of 12 rooms: 2, with the default mix.
  auto gen = GenerateWorld(Options(Layout::kDoubleLoaded, 5, 12));
  ASSERT_TRUE(gen.ok()) << gen.status();
  EXPECT_EQ(gen->inner_rooms.size(), 2u);
  // Restrooms neither open onto rooms nor host them; kitchens and meeting rooms
  // host but are never inner: with only those, nothing opens onto a room.
  WorldGenOptions o = Options(Layout::kLShaped, 5, 6);
  o.inner_room_fraction = 0.5;
  o.mix = {3, 0, 0, 3, 0};
  gen = GenerateWorld(o);
  ASSERT_TRUE(gen.ok()) << gen.status();
  EXPECT_TRUE(gen->inner_rooms.empty());
  // Two rooms, half inner: one office opens onto the other.
  o = Options(Layout::kTwoCorridorsLobby, 5, 2);
  o.inner_room_fraction = 0.5;
  o.mix = {0, 0, 0, 0, 0};
  gen = GenerateWorld(o);
  ASSERT_TRUE(gen.ok()) << gen.status();
  EXPECT_EQ(gen->inner_rooms.size(), 1u);
  EXPECT_EQ(testing::FloodFill(gen->world, gen->world.robot_start().p).rooms.size(), gen->world.rooms().size());
}

// ---- Category mix -------------------------------------------------------------------

TEST(SimWorldgenTest, DefaultMixIsOfficeHeavy) {
  EXPECT_EQ(DefaultCategoryCounts(12), (CategoryCounts{7, 1, 1, 1, 1, 1}));
  EXPECT_EQ(DefaultCategoryCounts(1), (CategoryCounts{1, 0, 0, 0, 0, 0}));
  EXPECT_EQ(DefaultCategoryCounts(2), (CategoryCounts{1, 1, 0, 0, 0, 0}));
  EXPECT_EQ(DefaultCategoryCounts(200), (CategoryCounts{134, 13, 20, 10, 13, 10}));
  for (int k = 1; k <= kMaxRooms; ++k) {
    const CategoryCounts c = DefaultCategoryCounts(k);
    EXPECT_EQ(c.offices + c.kitchens + c.meeting_rooms + c.printer_rooms + c.restrooms + c.storage_rooms, k);
    EXPECT_GE(2 * c.offices, k) << k;  // at least half offices
    if (k >= 2) {
      EXPECT_GE(c.kitchens, 1) << k;
    }
  }
}

TEST(SimWorldgenTest, ExplicitMixIsHonoured) {
  WorldGenOptions o = Options(Layout::kTwoCorridorsLobby, 3, 14);
  o.mix.kitchens = 2;
  o.mix.meeting_rooms = 3;
  o.mix.restrooms = 0;
  auto gen = GenerateWorld(o);
  ASSERT_TRUE(gen.ok()) << gen.status();
  std::map<RoomCategory, int> n;
  for (const Room& r : gen->world.rooms()) ++n[r.category];
  EXPECT_EQ(n[RoomCategory::kKitchen], 2);
  EXPECT_EQ(n[RoomCategory::kMeetingRoom], 3);
  EXPECT_EQ(n[RoomCategory::kRestroom], 0);
  EXPECT_EQ(n[RoomCategory::kPrinterRoom], 1);  // automatic for 14 rooms
  EXPECT_EQ(n[RoomCategory::kStorage], 1);
  EXPECT_EQ(n[RoomCategory::kOffice], 14 - 7);
  EXPECT_THAT(testing::FurnishingProblems(gen->world), IsEmpty());
  // Explicit counts push automatic ones out when they would not fit.
  auto c = ResolveCategoryMix(4, {4, std::nullopt, std::nullopt, std::nullopt, std::nullopt});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(*c, (CategoryCounts{0, 4, 0, 0, 0, 0}));
}

TEST(SimWorldgenTest, BadOptionsAreInvalidArgument) {
  struct Bad {
    const char* what;
    std::function<void(WorldGenOptions&)> change;
    const char* message;
  };
  const Bad bad[] = {
      {"no rooms", [](WorldGenOptions& o) { o.rooms = 0; }, "rooms"},
      {"too many rooms", [](WorldGenOptions& o) { o.rooms = kMaxRooms + 1; }, "rooms"},
      {"negative fraction", [](WorldGenOptions& o) { o.closed_door_fraction = -0.1; }, "closed-doors"},
      {"fraction above 1", [](WorldGenOptions& o) { o.closed_door_fraction = 1.5; }, "closed-doors"},
      {"NaN fraction", [](WorldGenOptions& o) { o.closed_door_fraction = std::nan(""); }, "closed-doors"},
      {"inner above 0.5", [](WorldGenOptions& o) { o.inner_room_fraction = 0.6; }, "inner-rooms"},
      {"negative count", [](WorldGenOptions& o) { o.mix.kitchens = -1; }, "kitchens"},
      {"mix too big", [](WorldGenOptions& o) { o.mix.storage_rooms = 13; }, "only 12"},
      {"bad name", [](WorldGenOptions& o) { o.name = "has space"; }, "name"},
  };
  for (const Bad& b : bad) {
    WorldGenOptions o = Options(Layout::kDoubleLoaded, 1, 12);
    b.change(o);
    auto gen = GenerateWorld(o);
    ASSERT_FALSE(gen.ok()) << b.what;
    EXPECT_EQ(gen.status().code(), absl::StatusCode::kInvalidArgument) << b.what;
    EXPECT_THAT(gen.status().message(), HasSubstr(b.message)) << b.what;
  }
}

// ---- Reproducibility --------------------------------------------------------------

TEST(SimWorldgenTest, SameSeedSameBytesDifferentSeedDifferentWorld) {
  for (Layout layout : kLayouts) {
    WorldGenOptions o = Options(layout, 77, 15);
    o.closed_door_fraction = 0.2;
    auto a = GenerateWorld(o), b = GenerateWorld(o);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(a->yaml, b->yaml);
    // The header holds the command that regenerates it.
    EXPECT_THAT(a->yaml, HasSubstr("\n#   " + RegenerateCommand(o, a->counts) + "\n"));
    o.seed = 78;
    auto c = GenerateWorld(o);
    ASSERT_TRUE(c.ok());
    EXPECT_NE(a->yaml, c->yaml);
    // Different in substance, not just in the name: the geometry differs.
    bool geometry_differs = a->spec.rooms.size() != c->spec.rooms.size();
    for (size_t r = 0; !geometry_differs && r < a->spec.rooms.size(); ++r) {
      geometry_differs = a->spec.rooms[r].polygon != c->spec.rooms[r].polygon ||
                         a->spec.rooms[r].category != c->spec.rooms[r].category;
    }
    EXPECT_TRUE(geometry_differs) << LayoutName(layout);
  }
  // Seeds differ in what they make: over 20 seeds, many distinct floor sizes.
  std::set<std::pair<double, double>> extents;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    auto g = GenerateWorld(Options(Layout::kDoubleLoaded, seed, 10));
    ASSERT_TRUE(g.ok());
    const Box2& b = g->world.bounds();
    extents.insert({b.max.x - b.min.x, b.max.y - b.min.y});
  }
  EXPECT_GE(extents.size(), 15u);
}

TEST(SimWorldgenTest, AppearanceVariesOnlyWhenAsked) {
  WorldGenOptions o = Options(Layout::kDoubleLoaded, 4, 12);
  auto varied = GenerateWorld(o);
  o.vary_appearance = false;
  auto plain = GenerateWorld(o);
  ASSERT_TRUE(varied.ok() && plain.ok());
  int differing = 0;
  for (size_t r = 0; r < plain->world.rooms().size(); ++r) {
    const Room& p = plain->world.rooms()[r];
    EXPECT_EQ(p.appearance, Info(p.category).default_appearance) << p.id;
    const Room& v = varied->world.rooms()[r];
    differing += !(v.appearance == p.appearance);
    EXPECT_EQ(v.polygon, p.polygon);  // appearance has its own stream
    for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(v.appearance.wall_rgb[k] - p.appearance.wall_rgb[k]), 10);
  }
  EXPECT_GE(differing, static_cast<int>(plain->world.rooms().size()) / 2);
  EXPECT_EQ(varied->spec.furniture.size(), plain->spec.furniture.size());
}

// ---- Layout shapes ------------------------------------------------------------------

// Rooms of `w` whose door to a corridor lies on a wall parallel to x / to y.
std::pair<int, int> DoorOrientations(const World& w) {
  int horizontal = 0, vertical = 0;
  for (const Door& d : w.doors()) {
    if (JoinsCirculation(w, d) || !(IsCirculation(w, d.rooms[0]) || IsCirculation(w, d.rooms[1]))) continue;
    (std::fabs(d.jamb_a.y - d.jamb_b.y) < 1e-9 ? horizontal : vertical) += 1;
  }
  return {horizontal, vertical};
}

TEST(SimWorldgenTest, LayoutsHaveTheirShape) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    {
      auto g = GenerateWorld(Options(Layout::kDoubleLoaded, seed, 10));
      ASSERT_TRUE(g.ok());
      const World& w = g->world;
      const Room& corridor = w.rooms()[static_cast<size_t>(w.FindRoom("corridor"))];
      EXPECT_EQ(corridor.polygon.size(), 4u);
      int south = 0, north = 0;
      for (const Room& r : w.rooms()) {
        if (r.category == RoomCategory::kCorridor) continue;
        south += r.bounds.max.y <= corridor.bounds.min.y + 1e-9;
        north += r.bounds.min.y >= corridor.bounds.max.y - 1e-9;
      }
      EXPECT_EQ(south + north, 10);
      EXPECT_GE(south, 3);
      EXPECT_GE(north, 3);
      EXPECT_EQ(DoorOrientations(w).second, 0);
    }
    {
      auto g = GenerateWorld(Options(Layout::kLShaped, seed, 16));
      ASSERT_TRUE(g.ok());
      const World& w = g->world;
      const Room& corridor = w.rooms()[static_cast<size_t>(w.FindRoom("corridor"))];
      EXPECT_EQ(corridor.polygon.size(), 6u);  // an L
      const auto [horizontal, vertical] = DoorOrientations(w);
      EXPECT_GE(horizontal, 3) << "rooms along the first arm";
      EXPECT_GE(vertical, 3) << "rooms along the second arm";
    }
    {
      auto g = GenerateWorld(Options(Layout::kTwoCorridorsLobby, seed, 14));
      ASSERT_TRUE(g.ok());
      const World& w = g->world;
      const int a = w.FindRoom("corridor_a"), b = w.FindRoom("corridor_b"), lobby = w.FindRoom("lobby");
      ASSERT_GE(a, 0);
      ASSERT_GE(b, 0);
      ASSERT_GE(lobby, 0);
      std::map<int, int> rooms_on;  // corridor -> rooms with a door onto it
      std::set<int> lobby_links;
      for (const Door& d : w.doors()) {
        if (JoinsCirculation(w, d)) {
          EXPECT_TRUE(d.rooms[0] == lobby || d.rooms[1] == lobby) << d.id;
          lobby_links.insert(d.rooms[0] == lobby ? d.rooms[1] : d.rooms[0]);
        } else if (IsCirculation(w, d.rooms[0])) {
          ++rooms_on[d.rooms[0]];
        }
      }
      EXPECT_EQ(lobby_links, (std::set<int>{a, b}));
      EXPECT_GE(rooms_on[a], 3);
      EXPECT_GE(rooms_on[b], 3);
      // The corridors are parallel and apart: rooms stand between them.
      const Box2 &ba = w.rooms()[static_cast<size_t>(a)].bounds, &bb = w.rooms()[static_cast<size_t>(b)].bounds;
      EXPECT_GE(bb.min.y - ba.max.y, 8.0);
    }
  }
}

// ---- Use by the benchmark ----------------------------------------------------------

TEST(SimWorldgenTest, ThePapersTargetsCanBePlaced) {
  for (Layout layout : kLayouts) {
    auto g = GenerateWorld(Options(layout, 9, 12));
    ASSERT_TRUE(g.ok());
    std::mt19937_64 rng(1);
    const std::pair<ObjectLabel, std::function<bool(const Room&)>> protocol[] = {
        {ObjectLabel::kCerealBox, [](const Room& r) { return r.category == RoomCategory::kKitchen; }},
        {ObjectLabel::kStapler,
         [](const Room& r) { return r.category == RoomCategory::kOffice || r.category == RoomCategory::kMeetingRoom; }},
        {ObjectLabel::kMug, [](const Room& r) { return r.category != RoomCategory::kCorridor; }},
    };
    for (const auto& [label, rooms] : protocol) {
      for (int trial = 0; trial < 10; ++trial) {
        auto target = SampleObjectPlacement(g->world, label, "target", rooms, rng);
        ASSERT_TRUE(target.ok()) << target.status();
        auto with = WithObjects(g->world, {*target});
        ASSERT_TRUE(with.ok()) << with.status();
      }
    }
  }
}

TEST(SimWorldgenTest, TwoHundredRooms) {
  for (Layout layout : kLayouts) {
    WorldGenOptions o = Options(layout, 2013, kMaxRooms);
    o.closed_door_fraction = 0.1;
    auto g = GenerateWorld(o);
    ASSERT_TRUE(g.ok()) << g.status();
    EXPECT_EQ(g->counts, DefaultCategoryCounts(kMaxRooms));
    EXPECT_THAT(testing::FurnishingProblems(g->world), IsEmpty());
    World opened = g->world;
    for (size_t d = 0; d < opened.doors().size(); ++d) opened.SetDoorOpen(static_cast<int>(d), true);
    EXPECT_EQ(ReachableSet(opened).size(), opened.rooms().size());
  }
}

}  // namespace
}  // namespace avs::sim::worldgen
