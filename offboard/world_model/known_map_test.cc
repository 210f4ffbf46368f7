#include "offboard/world_model/known_map.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "offboard/mapping/map_io.h"
#include "offboard/semantics/chain_graph_model.h"
#include "offboard/world_model/map_export.h"
#include "offboard/world_model/sim_telemetry.h"
#include "offboard/world_model/world_model.h"

namespace avs::offboard::world_model {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::SimDrive;
using testing::SimDriveOptions;

// ---- helpers ------------------------------------------------------------------------

// Directories made by this test program; removed at exit unless a test failed.
class TempDirs : public ::testing::Environment {
 public:
  static std::vector<fs::path>& made() {
    static std::vector<fs::path> dirs;
    return dirs;
  }
  void TearDown() override {
    if (::testing::UnitTest::GetInstance()->Failed()) return;  // kept for a look
    for (const fs::path& dir : made()) fs::remove_all(dir);
  }
};
const auto* const kTempDirs = ::testing::AddGlobalTestEnvironment(new TempDirs);

std::string FreshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / absl::StrCat("known_map_", name, "_", getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  TempDirs::made().push_back(dir);
  return dir.string();
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

// Replaces the first occurrence of `from` in the file; fails the test if it is not there.
void Edit(const std::string& path, const std::string& from, const std::string& to) {
  std::string text = ReadText(path);
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << "'" << from << "' not in " << path << ":\n" << text;
  text.replace(at, from.size(), to);
  WriteText(path, text);
}

// 1-based line of the first occurrence of `what` in the file.
int LineOf(const std::string& path, const std::string& what) {
  const std::string text = ReadText(path);
  const size_t at = text.find(what);
  EXPECT_NE(at, std::string::npos) << what;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

// Every cell of either grid: observed alike, log-odds bit for bit, hit means alike.
void ExpectSameGridExactly(const mapping::OccupancyGrid& a, const mapping::OccupancyGrid& b) {
  ASSERT_EQ(a.resolution_m(), b.resolution_m());
  ASSERT_EQ(a.lattice_origin_m(), b.lattice_origin_m());
  const mapping::CellBox& ba = a.bounds();
  const mapping::CellBox& bb = b.bounds();
  int observed = 0, with_mean = 0, differ = 0;
  for (int y = std::min(ba.min.y, bb.min.y); y < std::max(ba.max.y, bb.max.y); ++y) {
    for (int x = std::min(ba.min.x, bb.min.x); x < std::max(ba.max.x, bb.max.x); ++x) {
      const mapping::CellIndex c{x, y};
      const bool same = a.Observed(c) == b.Observed(c) && a.LogOdds(c) == b.LogOdds(c) &&
                        mapping::Norm(a.HitMean(c) - b.HitMean(c)) < 1e-9;
      if (!same && ++differ <= 5) {
        ADD_FAILURE() << "cell (" << x << ", " << y << "): observed " << a.Observed(c) << "/" << b.Observed(c)
                      << " log-odds " << a.LogOdds(c) << "/" << b.LogOdds(c);
      }
      observed += a.Observed(c) ? 1 : 0;
      with_mean += a.HitMean(c) == a.CellCenter(c) ? 0 : 1;
    }
  }
  EXPECT_EQ(differ, 0);
  EXPECT_GT(observed, 500);
  EXPECT_GT(with_mean, 50) << "hit means are part of what must come back";
}

// Cell states alike at every cell centre of `a` (the map_server pair keeps only states).
void ExpectSameStates(const mapping::OccupancyGrid& a, const mapping::OccupancyGrid& b) {
  ASSERT_EQ(a.resolution_m(), b.resolution_m());
  int differ = 0;
  for (int y = a.bounds().min.y; y < a.bounds().max.y; ++y) {
    for (int x = a.bounds().min.x; x < a.bounds().max.x; ++x) {
      const mapping::CellIndex c{x, y};
      if (a.State(c) != b.State(b.CellAt(a.CellCenter(c))) && ++differ <= 5) {
        ADD_FAILURE() << "cell (" << x << ", " << y << ")";
      }
    }
  }
  EXPECT_EQ(differ, 0);
  const auto ca = a.CountStates(), cb = b.CountStates();
  EXPECT_EQ(ca.free, cb.free);
  EXPECT_EQ(ca.occupied, cb.occupied);
}

void ExpectSamePlaces(const place_map::PlaceMap& a, const place_map::PlaceMap& b) {
  ASSERT_EQ(a.places().size(), b.places().size());
  for (size_t i = 0; i < a.places().size(); ++i) {
    EXPECT_EQ(a.places()[i].id, b.places()[i].id);
    EXPECT_EQ(a.places()[i].position, b.places()[i].position);
    EXPECT_EQ(a.places()[i].room_id, b.places()[i].room_id);
  }
  ASSERT_EQ(a.paths().size(), b.paths().size());
  for (size_t i = 0; i < a.paths().size(); ++i) {
    EXPECT_EQ(a.paths()[i].a, b.paths()[i].a);
    EXPECT_EQ(a.paths()[i].b, b.paths()[i].b);
    EXPECT_EQ(a.paths()[i].length_m, b.paths()[i].length_m);
    EXPECT_EQ(a.paths()[i].through_door, b.paths()[i].through_door);
  }
  ASSERT_EQ(a.doors().size(), b.doors().size());
  for (size_t i = 0; i < a.doors().size(); ++i) {
    const place_map::Door &da = a.doors()[i], &db = b.doors()[i];
    EXPECT_EQ(da.id, db.id);
    EXPECT_EQ(da.center, db.center);
    EXPECT_EQ(da.width_m, db.width_m);
    EXPECT_EQ(da.crossing_yaw_rad, db.crossing_yaw_rad);
    EXPECT_EQ(da.probability, db.probability);
    EXPECT_EQ(da.observations, db.observations);
  }
  ASSERT_EQ(a.rooms().size(), b.rooms().size());
  for (size_t i = 0; i < a.rooms().size(); ++i) {
    EXPECT_EQ(a.rooms()[i].id, b.rooms()[i].id);
    EXPECT_EQ(a.rooms()[i].place_ids, b.rooms()[i].place_ids);
  }
}

using LeafMap = std::map<std::tuple<int, int, int, int>, float>;  // key, depth -> log-odds
LeafMap Leaves(const octomap::OcTree& tree, bool occupancy_only = false) {
  LeafMap out;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    out[{it.getKey()[0], it.getKey()[1], it.getKey()[2], static_cast<int>(it.getDepth())}] =
        occupancy_only ? (tree.isNodeOccupied(*it) ? 1.0f : 0.0f) : it->getLogOdds();
  }
  return out;
}

// p(category) per room with no evidence at all: the model's marginals for these rooms,
// their adjacency and no placeholders.
std::map<uint64_t, std::map<std::string, double>> PriorBeliefs(const place_map::PlaceMap& places,
                                                               const knowledge::Knowledge& knowledge) {
  semantics::PlaceMapDescription d;
  for (const place_map::Room& r : places.rooms()) d.rooms.push_back({r.id, {}, {}});
  d.adjacency = places.RoomAdjacency();
  auto model = semantics::ChainGraphModel::Create(knowledge);
  EXPECT_TRUE(model.ok()) << model.status();
  EXPECT_TRUE(model->Update(d).ok());
  std::map<uint64_t, std::map<std::string, double>> out;
  for (const semantics::RoomBelief& b : model->beliefs().rooms) {
    for (size_t c = 0; c < b.category.size(); ++c) out[b.room_id][model->beliefs().categories[c]] = b.category[c];
  }
  return out;
}

std::map<uint64_t, std::map<std::string, double>> Beliefs(const avs::v1::PlaceMap& map) {
  std::map<uint64_t, std::map<std::string, double>> out;
  for (const auto& r : map.rooms()) {
    for (const auto& c : r.category()) out[r.id()][c.category()] = c.probability();
  }
  return out;
}

double MaxDifference(const std::map<uint64_t, std::map<std::string, double>>& a,
                     const std::map<uint64_t, std::map<std::string, double>>& b) {
  double worst = a.size() == b.size() ? 0.0 : 1.0;
  for (const auto& [room, categories] : a) {
    auto it = b.find(room);
    if (it == b.end()) return 1.0;
    for (const auto& [name, p] : categories) {
      auto jt = it->second.find(name);
      worst = std::max(worst, jt == it->second.end() ? 1.0 : std::abs(p - jt->second));
    }
  }
  return worst;
}

// three_rooms with the robot starting elsewhere (world frame).
std::string WorldStartingAt(double x, double y, double yaw) {
  std::string text = ReadText("tools/sim/worlds/three_rooms.yaml");
  const std::string from = "robot: {start: [1.0, 5.0, 0.0]}";
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos);
  text.replace(at, from.size(), absl::StrCat("robot: {start: [", x, ", ", y, ", ", yaw, "]}"));
  const std::string path = FreshDir("world") + "/three_rooms_moved.yaml";
  WriteText(path, text);
  return path;
}

// The first run's map frame is its odom frame at three_rooms' start (1, 5, 0).
mapping::Pose2 WorldToMap(const sim::Pose2& X_world_base) {
  return {{X_world_base.p.x - 1.0, X_world_base.p.y - 5.0}, X_world_base.yaw_rad};
}

// ---- a map from a simulated run -----------------------------------------------------

// Run 1: the simulated robot (odometry noise on) drives along the corridor, into the
// kitchen and back, its telemetry feeding a world model with the place classifiers.
class KnownMapRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto knowledge = knowledge::LoadKnowledge();
    ASSERT_TRUE(knowledge.ok()) << knowledge.status();
    knowledge_ = std::move(*knowledge);
  }

  std::optional<place_properties::PlaceClassifiers> Classifiers() {
    auto classifiers = place_properties::LoadPlaceClassifiers("offboard/place_properties/models", knowledge_);
    EXPECT_TRUE(classifiers.ok()) << classifiers.status();
    if (!classifiers.ok()) return std::nullopt;
    return std::move(*classifiers);
  }

  void RunFirst(bool cameras) {
    SimDriveOptions o;
    o.cameras = cameras;
    auto drive = SimDrive::Create(o);
    ASSERT_TRUE(drive.ok()) << drive.status();
    auto model = WorldModel::Create({}, knowledge_, Classifiers());
    ASSERT_TRUE(model.ok()) << model.status();
    first_ = std::make_unique<WorldModel>(std::move(*model));
    for (auto [x, y] : {std::pair{7.5, 5.0}, {7.5, 2.8}, {8.2, 1.5}, {7.5, 2.8}, {7.5, 5.0}, {10.5, 5.0}}) {
      ASSERT_TRUE((*drive)->DriveTo(x, y, [&](const avs::v1::Telemetry& t) { ASSERT_TRUE(first_->Add(t).ok()); }));
    }
    ASSERT_EQ(first_->places().rooms().size(), 2u) << "corridor and kitchen";
    ASSERT_GE(first_->places().doors().size(), 1u);
    if (cameras) {
      ASSERT_NE(first_->octree(), nullptr);
    }
  }

  knowledge::Knowledge knowledge_;
  std::unique_ptr<WorldModel> first_;
};

TEST_F(KnownMapRunTest, SavedMapLoadsBackCellForCellWithTheSamePlacesAndOcTree) {
  RunFirst(/*cameras=*/true);
  const std::string dir = FreshDir("roundtrip");
  ASSERT_TRUE(first_->SaveKnownMap(dir).ok());
  for (const char* file : {"known_map.yaml", "grid.yaml", "grid.pgm", "grid.logodds", "places.yaml", "octomap.bt",
                           "octomap.ot"}) {
    EXPECT_TRUE(fs::is_regular_file(fs::path(dir) / file)) << file;
  }
  EXPECT_FALSE(fs::exists(fs::path(dir) / "known_map.yaml.partial"));
  // The standard files open with the standard readers.
  auto map_server = mapping::LoadMapServerFiles(dir + "/grid.yaml", {});
  ASSERT_TRUE(map_server.ok()) << map_server.status();
  octomap::OcTree bt(0.1);
  ASSERT_TRUE(bt.readBinary(dir + "/octomap.bt"));
  EXPECT_EQ(bt.size(), first_->octree()->size());
  std::unique_ptr<octomap::AbstractOcTree> ot(octomap::AbstractOcTree::read(dir + "/octomap.ot"));
  ASSERT_NE(ot, nullptr);
  EXPECT_EQ(ot->size(), first_->octree()->size());

  // The archive: exact grid, the same place map, the same 3-D map node for node.
  auto map = LoadKnownMap(dir, WorldModel::KnownMapOptionsFor({}));
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_EQ(map->manifest.version, kKnownMapVersion);
  EXPECT_TRUE(map->grid_exact);
  EXPECT_TRUE(map->octree_exact);
  ExpectSameGridExactly(first_->mapper().grid(), map->grid);
  ASSERT_TRUE(map->places.has_value());
  ExpectSamePlaces(first_->places(), *map->places);
  EXPECT_TRUE(map->places->placeholders().empty()) << "placeholders are recomputed, not archived";
  ASSERT_NE(map->octree, nullptr);
  EXPECT_EQ(map->octree->size(), first_->octree()->size());
  EXPECT_EQ(Leaves(*map->octree), Leaves(*first_->octree()));
  ASSERT_TRUE(map->manifest.X_map_base_at_save.has_value());
  const mapping::Pose2 at_save = *first_->mapper().LatestX_map_base();
  EXPECT_EQ(map->manifest.X_map_base_at_save->p, at_save.p);
  EXPECT_EQ(map->manifest.X_map_base_at_save->yaw_rad, at_save.yaw_rad);
  ASSERT_TRUE(map->manifest.saved_stamp_s.has_value());
  EXPECT_GT(*map->manifest.saved_stamp_s, 1.7e9);

  // The standard files alone, as from another tool: a manifest without the exact ones.
  // The map_server pair quantises each cell to its state (occupied / free / unknown), the
  // .bt each leaf to occupied or free at the clamping bounds: states and nodes equal.
  Edit(dir + "/known_map.yaml", "  log_odds: \"grid.logodds\"\n", "");
  Edit(dir + "/known_map.yaml", "  ot: \"octomap.ot\"\n", "");
  auto standard = LoadKnownMap(dir, WorldModel::KnownMapOptionsFor({}));
  ASSERT_TRUE(standard.ok()) << standard.status();
  EXPECT_FALSE(standard->grid_exact);
  EXPECT_FALSE(standard->octree_exact);
  ExpectSameStates(first_->mapper().grid(), standard->grid);
  ExpectSamePlaces(first_->places(), *standard->places);
  ASSERT_NE(standard->octree, nullptr);
  EXPECT_EQ(standard->octree->size(), first_->octree()->size());
  EXPECT_EQ(Leaves(*standard->octree, true), Leaves(*first_->octree(), true));
  // And a map_server YAML on its own.
  auto alone = LoadMapServerMap(dir + "/grid.yaml", WorldModel::KnownMapOptionsFor({}));
  ASSERT_TRUE(alone.ok()) << alone.status();
  ExpectSameStates(first_->mapper().grid(), alone->grid);
  EXPECT_FALSE(alone->places.has_value());
}

// Run 2 starts where run 1's map frame puts it: beliefs start at the priors, the pose is
// tracked against the loaded map (a wrong start is corrected), and observations — the
// classifiers' evidence — move the beliefs again.
TEST_F(KnownMapRunTest, ASecondRunStartsFromTheMapAtThePriorsAndLocalisesAgainstIt) {
  RunFirst(/*cameras=*/true);
  const std::string dir = FreshDir("second_run");
  ASSERT_TRUE(first_->SaveKnownMap(dir).ok());

  SimDriveOptions o;
  o.world = WorldStartingAt(9.0, 5.0, M_PI);  // in the corridor, facing west
  auto drive = SimDrive::Create(o);
  ASSERT_TRUE(drive.ok()) << drive.status();
  const mapping::Pose2 start = WorldToMap((*drive)->robot().X_map_base());
  KnownMapStart exact{start};
  // 0.43 m and 7° off: beyond the mapper's own window (0.2 m, 5°).
  KnownMapStart wrong{start * mapping::Pose2{{0.35, -0.25}, 0.12}};
  auto a = WorldModel::CreateWithKnownMap({}, knowledge_, Classifiers(), dir, exact);
  auto b = WorldModel::CreateWithKnownMap({}, knowledge_, Classifiers(), dir, wrong);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();

  const auto priors = PriorBeliefs(first_->places(), knowledge_);
  ASSERT_EQ(priors.size(), 2u);
  EXPECT_GT(MaxDifference(Beliefs(first_->place_map()), priors), 0.05)
      << "run 1's beliefs carry its evidence: the check below could fail";
  for (WorldModel* m : {&*a, &*b}) {
    // Before any telemetry: run 1's rooms, doors and places, at the priors.
    const avs::v1::PlaceMap& map = m->place_map();
    EXPECT_EQ(map.places_size(), first_->place_map().places_size());
    EXPECT_EQ(map.doors_size(), first_->place_map().doors_size());
    ASSERT_EQ(map.rooms_size(), 2);
    for (int i = 0; i < map.rooms_size(); ++i) {
      EXPECT_EQ(map.rooms(i).id(), first_->place_map().rooms(i).id());
      EXPECT_EQ(map.rooms(i).place_ids_size(), first_->place_map().rooms(i).place_ids_size());
    }
    EXPECT_LT(MaxDifference(Beliefs(map), priors), 1e-9);
    for (const auto& p : map.places()) EXPECT_EQ(p.properties().shape_size(), 0) << "no evidence carried over";
    ExpectSamePlaces(first_->places(), m->places());
    ExpectSameGridExactly(first_->mapper().grid(), m->mapper().grid());
    ASSERT_NE(m->octree(), nullptr);
    EXPECT_EQ(m->octree()->size(), first_->octree()->size());
    EXPECT_TRUE(m->RoomBoundsOf(map.rooms(0).id()).ok()) << "room extents from the loaded grid at once";
    EXPECT_EQ(m->stats().start_localisation, StartLocalisation::kPending);
  }

  // Drive through known space into the kitchen, the cameras off (the 3-D map stays as loaded).
  double worst_m[2] = {0, 0}, worst_rad[2] = {0, 0};
  for (auto [x, y] : {std::pair{7.5, 5.0}, {7.5, 2.8}, {6.5, 1.5}}) {
    ASSERT_TRUE((*drive)->DriveTo(x, y, [&](const avs::v1::Telemetry& t) {
      WorldModel* models[2] = {&*a, &*b};
      for (int k = 0; k < 2; ++k) {
        ASSERT_TRUE(models[k]->Add(t).ok()) << models[k]->stats().last_error;
        if (!t.has_laser_scan() || models[k]->stats().start_localisation == StartLocalisation::kPending) continue;
        const mapping::Pose2 truth = WorldToMap((*drive)->robot().X_map_base());
        const mapping::Pose2 estimate = *models[k]->mapper().LatestX_map_base();
        worst_m[k] = std::max(worst_m[k], mapping::Norm(estimate.p - truth.p));
        worst_rad[k] = std::max(worst_rad[k], std::abs(mapping::WrapAngle(estimate.yaw_rad - truth.yaw_rad)));
      }
    }));
  }
  ::testing::Test::RecordProperty("worst_error_exact_start_m", std::to_string(worst_m[0]));
  ::testing::Test::RecordProperty("worst_error_wrong_start_m", std::to_string(worst_m[1]));
  EXPECT_EQ(a->stats().start_localisation, StartLocalisation::kMapperWindow);
  EXPECT_LT(a->stats().start_correction_m, 0.05);
  EXPECT_EQ(b->stats().start_localisation, StartLocalisation::kWideSearch) << b->stats().last_error;
  EXPECT_NEAR(b->stats().start_correction_m, std::hypot(0.35, 0.25), 0.08);
  EXPECT_NEAR(b->stats().start_correction_rad, 0.12, 0.03);
  for (int k = 0; k < 2; ++k) {
    const WorldModel& m = k == 0 ? *a : *b;
    EXPECT_LT(worst_m[k], 0.1) << "model " << k;
    EXPECT_LT(worst_rad[k], 0.04) << "model " << k;
    EXPECT_GT(m.stats().scans_matched, m.stats().scans * 9 / 10) << "model " << k;
    // Known space: the same two rooms, hardly any new place.
    ASSERT_EQ(m.places().rooms().size(), 2u) << "model " << k;
    EXPECT_EQ(m.places().rooms()[0].id, first_->places().rooms()[0].id);
    EXPECT_LE(m.places().places().size(), first_->places().places().size() + 3);
    int64_t largest = 0;
    for (const place_map::Place& p : first_->places().places()) largest = std::max(largest, p.id);
    for (const place_map::Place& p : m.places().places()) {
      if (first_->places().FindPlace(p.id) == nullptr) {
        EXPECT_GT(p.id, largest) << "new ids continue after the map's";
      }
    }
    // New scans update the loaded grid.
    const mapping::OccupancyGrid& g = m.mapper().grid();
    int changed = 0;
    for (int y = g.bounds().min.y; y < g.bounds().max.y; ++y) {
      for (int x = g.bounds().min.x; x < g.bounds().max.x; ++x) {
        changed += g.LogOdds({x, y}) != first_->mapper().grid().LogOdds({x, y}) ? 1 : 0;
      }
    }
    EXPECT_GT(changed, 100) << "model " << k;
  }
  // Observations move the beliefs: the classifiers' evidence makes the corridor surer a corridor.
  const int64_t corridor = a->places().FindPlace(first_->places().places().front().id)->room_id;
  const auto now = Beliefs(a->place_map());
  EXPECT_GT(now.at(corridor).at("corridor"), priors.at(corridor).at("corridor") + 0.05);
}

// ---- a small synthetic archive: bad inputs ------------------------------------------

// A 4 m x 3 m room swept by rays, two places either side of a door, a small 3-D map.
class KnownMapFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto grid = mapping::OccupancyGrid::Create({});
    ASSERT_TRUE(grid.ok());
    std::vector<mapping::Vec2> walls;
    for (double t = -2.0; t <= 2.0; t += 0.03) {
      walls.push_back({t, 1.5});
      walls.push_back({t, -1.5});
      if (std::abs(t) <= 1.5) walls.push_back({2.0, t}), walls.push_back({-2.0, t});
    }
    for (mapping::Vec2 origin : {mapping::Vec2{-1, 0}, mapping::Vec2{1, 0}}) {
      ASSERT_TRUE(grid->InsertRays(origin, walls, {}).ok());
    }
    auto places = place_map::PlaceMap::Restore(
        {}, {{1, {-1.0, 0.0}, 0}, {2, {1.0, 0.0}, 0}, {3, {1.0, 1.0}, 0}},
        {{1, 2, 2.0, false}, {2, 3, 1.0, false}}, {{1, {0.0, 0.0}, 0.9, 0.0, 0.9, 3}});
    ASSERT_TRUE(places.ok()) << places.status();
    ASSERT_EQ(places->rooms().size(), 2u) << "the door splits the rooms";
    octomap::OcTree tree(0.1);
    for (double x = -1.5; x <= 1.5; x += 0.1) {
      tree.insertRay({0, 0, 1.0f}, {static_cast<float>(x), 1.4f, 0.5f});
    }
    dir_ = FreshDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    KnownMapContents contents;
    contents.grid = &*grid;
    contents.places = &*places;
    contents.octree = &tree;
    contents.stamp_s = 12.5;
    contents.X_map_base = mapping::Pose2{{1.0, 0.0}, 0.5};
    ASSERT_TRUE(SaveKnownMap(dir_, contents).ok());
    grid_.emplace(std::move(*grid));
    places_.emplace(std::move(*places));
    tree_size_ = tree.size();
  }

  std::string Path(const std::string& file) const { return dir_ + "/" + file; }
  // Load()'s error with `from` replaced by `to` in `file`, which is restored after.
  std::string MessageAfterEdit(const std::string& file, const std::string& from, const std::string& to) const {
    const std::string original = ReadText(file);
    Edit(file, from, to);
    std::string message = Message();
    WriteText(file, original);
    return message;
  }
  absl::Status Load() const { return LoadKnownMap(dir_, {}).status(); }
  std::string Message() const {
    const absl::Status s = Load();
    EXPECT_FALSE(s.ok());
    return std::string(s.message());
  }

  std::string dir_;
  std::optional<mapping::OccupancyGrid> grid_;
  std::optional<place_map::PlaceMap> places_;
  size_t tree_size_ = 0;
};

TEST_F(KnownMapFilesTest, SyntheticArchiveRoundTrips) {
  auto map = LoadKnownMap(dir_, {});
  ASSERT_TRUE(map.ok()) << map.status();
  ExpectSameGridExactly(*grid_, map->grid);
  ExpectSamePlaces(*places_, *map->places);
  EXPECT_EQ(map->octree->size(), tree_size_);
  EXPECT_EQ(*map->manifest.saved_stamp_s, 12.5);
  EXPECT_EQ(map->manifest.X_map_base_at_save->yaw_rad, 0.5);
  // Saving over an archive replaces it.
  KnownMapContents again;
  again.grid = &map->grid;
  ASSERT_TRUE(SaveKnownMap(dir_, again).ok());
  auto replaced = LoadKnownMap(dir_, {});
  ASSERT_TRUE(replaced.ok()) << replaced.status();
  EXPECT_FALSE(replaced->places.has_value()) << "the new manifest names no places.yaml";
  EXPECT_EQ(replaced->octree, nullptr);
}

TEST_F(KnownMapFilesTest, ManifestErrorsNameFileLineAndKey) {
  const std::string manifest = Path("known_map.yaml");
  const std::string original = ReadText(manifest);
  const int version = LineOf(manifest, "version"), places = LineOf(manifest, "places:");
  auto after = [&](const std::string& from, const std::string& to) { return MessageAfterEdit(manifest, from, to); };
  EXPECT_THAT(after("version: 1", "version: 2"),
              HasSubstr(absl::StrCat(manifest, ":", version,
                                     ":10: version: archive format version 2; this program reads version 1")));
  EXPECT_THAT(after("version: 1", "version: 1\ncompression: zstd"),
              HasSubstr(absl::StrCat(manifest, ":", version + 1, ":1: compression: unknown key")));
  EXPECT_THAT(after("format: avs_known_map", "format: octomap"),
              HasSubstr("format: expected 'avs_known_map', got 'octomap'"));
  EXPECT_THAT(after("  map_server: \"grid.yaml\"", "  map_server: [grid.yaml"), HasSubstr("YAML syntax error"));
  EXPECT_THAT(after("  map_server: \"grid.yaml\"\n", ""), HasSubstr("grid.map_server: missing required key"));
  EXPECT_THAT(after("places: \"places.yaml\"", "places: \"pla\\tces.yaml\""),
              HasSubstr("places: a file name must not contain control characters"));
  EXPECT_THAT(after("places: \"places.yaml\"", "places: rooms.yaml"),
              HasSubstr(absl::StrCat(manifest, ":", places, ":9: places: cannot open")));
  Edit(manifest, "places: \"places.yaml\"", "places: rooms.yaml");
  EXPECT_EQ(Load().code(), absl::StatusCode::kNotFound);
  WriteText(manifest, original);
  // An image edited by hand disagrees with the exact grid.
  const std::string pgm = ReadText(Path("grid.pgm"));
  std::string edited = pgm;
  edited[edited.size() / 2] = static_cast<char>(edited[edited.size() / 2] == '\0' ? 254 : 0);
  WriteText(Path("grid.pgm"), edited);
  EXPECT_THAT(Message(), HasSubstr("grid.log_odds: '" + Path("grid.logodds") + "' and the map_server map"));
  EXPECT_THAT(Message(), HasSubstr("1 cells differ"));
  Edit(manifest, "  log_odds: \"grid.logodds\"\n", "");
  EXPECT_TRUE(Load().ok()) << "the edited image alone loads";
  WriteText(manifest, original);
  WriteText(Path("grid.pgm"), pgm);
  ASSERT_TRUE(Load().ok());
  fs::remove(Path("grid.pgm"));
  EXPECT_THAT(Message(), HasSubstr("grid.pgm"));
  fs::remove(Path("grid.yaml"));
  EXPECT_THAT(Message(), HasSubstr("grid.map_server: cannot open"));
  fs::remove(manifest);
  EXPECT_THAT(Message(), HasSubstr("known_map.yaml: cannot open"));
  EXPECT_EQ(Load().code(), absl::StatusCode::kNotFound);
}

TEST_F(KnownMapFilesTest, PlacesErrorsNameFileLineAndKey) {
  const std::string places = Path("places.yaml");
  const std::string original = ReadText(places);
  auto expect = [&](const std::string& from, const std::string& to, const std::string& where_text,
                    const std::string& message) {
    std::string text = original;
    ASSERT_NE(text.find(from), std::string::npos) << from;
    text.replace(text.find(from), from.size(), to);
    const size_t at = text.find(where_text);
    ASSERT_NE(at, std::string::npos) << where_text;
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
    const std::string got = MessageAfterEdit(places, from, to);
    EXPECT_THAT(got, HasSubstr(absl::StrCat(places, ":", line, ":"))) << from << " -> " << to;
    EXPECT_THAT(got, HasSubstr(message));
  };
  expect("observations: 3", "observations: 3, colour: red", "colour", "doors[0].colour: unknown key");
  expect("position: [1, 1]", "position: [1, 40]", "[1, 40]",
         "places[2].position: the place at (1, 40) lies outside the occupancy grid's observed cells");
  expect("center: [0, 0]", "center: [9, 0]", "[9, 0]", "doors[0].center: the door at (9, 0) lies outside");
  expect("{from: 2, to: 3", "{from: 2, to: 7", "to: 7", "paths[1].to: no place 7 in places");
  expect("{id: 3, position", "{id: 2, position", "{id: 2, position: [1, 1]", "places[2].id: duplicate place id 2");
  expect("probability: 0.9", "probability: 1.5", "1.5", "doors[0].probability: expected a number in [0, 1]");
  expect("width_m: 0.9", "width_m: wide", "wide", "doors[0].width_m: expected a finite number, got 'wide'");
  // Rooms that disagree with the doors: place 3 moved into place 1's room.
  expect("place_ids: [2, 3]", "place_ids: [2]", "place_ids: [2]", "the places and doors make a room 2 of places {2, 3}");
  // A place listed in two rooms.
  expect("place_ids: [2, 3]", "place_ids: [1, 2, 3]", "place_ids: [1, 2, 3]", "place 1 is in two rooms");
  // No rooms at all is fine: they are regrouped.
  WriteText(places, original);
  Edit(places, "rooms:\n", "unused:\n");
  EXPECT_THAT(Message(), HasSubstr("unused: unknown key"));
  std::string without_rooms = original.substr(0, original.find("rooms:"));
  WriteText(places, without_rooms);
  auto map = LoadKnownMap(dir_, {});
  ASSERT_TRUE(map.ok()) << map.status();
  ExpectSamePlaces(*places_, *map->places);
}

TEST_F(KnownMapFilesTest, TruncatedOrCorruptedBinaryFilesAreRefusedNamingTheFile) {
  const std::string grid = Path("grid.logodds");
  const std::string bytes = ReadText(grid);
  WriteText(grid, bytes.substr(0, bytes.size() - 100));
  EXPECT_THAT(Message(), HasSubstr(absl::StrCat(grid, ": byte ")));
  EXPECT_THAT(Message(), HasSubstr("truncated"));
  std::string flipped = bytes;
  flipped[200] ^= 0x10;
  WriteText(grid, flipped);
  EXPECT_THAT(Message(), HasSubstr(absl::StrCat(grid, ": byte ", bytes.size() - 8, ": checksum mismatch")));
  std::string newer = bytes;
  newer[8] = 2;
  WriteText(grid, newer);
  EXPECT_THAT(Message(), HasSubstr(absl::StrCat(grid, ": byte 8: version: file format version 2")));
  WriteText(grid, bytes);
  ASSERT_TRUE(Load().ok());

  const std::string ot = Path("octomap.ot");
  const std::string ot_bytes = ReadText(ot);
  WriteText(ot, ot_bytes.substr(0, ot_bytes.size() / 2));
  EXPECT_THAT(Message(), HasSubstr(absl::StrCat(ot, ": byte ")));
  EXPECT_THAT(Message(), HasSubstr("truncated"));
  WriteText(ot, ot_bytes);
  // The .bt alone (as from octomap_server), truncated.
  Edit(Path("known_map.yaml"), "  ot: \"octomap.ot\"\n", "");
  ASSERT_TRUE(Load().ok());
  const std::string bt = Path("octomap.bt");
  const std::string bt_bytes = ReadText(bt);
  WriteText(bt, bt_bytes.substr(0, bt_bytes.size() - 3));
  EXPECT_THAT(Message(), HasSubstr(absl::StrCat(bt, ": byte ")));
  EXPECT_THAT(Message(), HasSubstr("truncated"));
  // A .ot where the manifest says .bt.
  WriteText(bt, ot_bytes);
  EXPECT_THAT(Message(), HasSubstr("octomap.bt: '" + bt + "' is a .ot file, the key wants a .bt"));
  WriteText(bt, bt_bytes);
  // The 3-D map at a resolution other than the depth map's.
  KnownMapOptions fine;
  fine.octree.resolution_m = 0.05;
  EXPECT_THAT(std::string(LoadKnownMap(dir_, fine).status().message()),
              HasSubstr(bt + ": 0.1 m cells; the depth map uses 0.05 m"));
}

TEST_F(KnownMapFilesTest, CreateWithKnownMapRefusesBadStartsAndArchives) {
  auto knowledge = knowledge::LoadKnowledge();
  ASSERT_TRUE(knowledge.ok());
  KnownMapStart start;
  start.X_map_base = {{1.0, 0.0}, 0.0};
  auto ok = WorldModel::CreateWithKnownMap({}, *knowledge, std::nullopt, dir_, start);
  ASSERT_TRUE(ok.ok()) << ok.status();
  EXPECT_EQ(ok->place_map().rooms_size(), 2);
  EXPECT_EQ(ok->place_map().doors_size(), 1);
  EXPECT_EQ(ok->SaveKnownMap(FreshDir("nothing")).code(), absl::StatusCode::kFailedPrecondition)
      << "nothing mapped in this run yet";
  KnownMapStart bad = start;
  bad.X_map_base.p.x = std::nan("");
  EXPECT_EQ(WorldModel::CreateWithKnownMap({}, *knowledge, std::nullopt, dir_, bad).status().code(),
            absl::StatusCode::kInvalidArgument);
  bad = start;
  bad.search_radius_m = -1;
  EXPECT_EQ(WorldModel::CreateWithKnownMap({}, *knowledge, std::nullopt, dir_, bad).status().code(),
            absl::StatusCode::kInvalidArgument);
  WorldModelOptions fine;
  fine.depth.octree.resolution_m = 0.05;
  EXPECT_THAT(std::string(WorldModel::CreateWithKnownMap(fine, *knowledge, std::nullopt, dir_, start).status().message()),
              HasSubstr("octomap.ot: 0.1 m cells"));
  EXPECT_EQ(WorldModel::CreateWithKnownMap({}, *knowledge, std::nullopt, dir_ + "/nope", start).status().code(),
            absl::StatusCode::kNotFound);
}

TEST(KnownMapParseTest, AMapServerMapFromElsewhereStartsAModelWithoutPlaces) {
  // A 3 m x 2 m room drawn by hand in map_server's trinary encoding.
  const std::string dir = FreshDir("foreign");
  mapping::PgmImage image;
  image.width = 60;
  image.height = 40;
  image.pixels.assign(60 * 40, 254);
  for (int x = 0; x < 60; ++x) image.pixels[x] = image.pixels[39 * 60 + x] = 0;
  for (int y = 0; y < 40; ++y) image.pixels[y * 60] = image.pixels[y * 60 + 59] = 0;
  ASSERT_TRUE(mapping::WriteFileBytes(dir + "/room.pgm", mapping::EncodePgm(image)).ok());
  WriteText(dir + "/room.yaml",
            "image: room.pgm\nresolution: 0.05\norigin: [-1.5, -1.0, 0.0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  auto map = LoadMapServerMap(dir + "/room.yaml", {});
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_EQ(map->grid.CountStates().occupied, 2 * 60 + 2 * 38);
  auto knowledge = knowledge::LoadKnowledge();
  ASSERT_TRUE(knowledge.ok());
  auto model = WorldModel::CreateWithKnownMap({}, *knowledge, std::nullopt, std::move(*map), KnownMapStart{});
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ(model->place_map().places_size(), 0);
  EXPECT_EQ(model->octree(), nullptr);
  EXPECT_EQ(model->mapper().grid().CountStates().occupied, 2 * 60 + 2 * 38);
  // A hand-written manifest naming only that pair.
  fs::copy(dir + "/room.pgm", dir + "/grid.pgm");
  WriteText(dir + "/grid.yaml", ReadText(dir + "/room.yaml"));
  Edit(dir + "/grid.yaml", "image: room.pgm", "image: grid.pgm");
  WriteText(dir + "/known_map.yaml", "format: avs_known_map\nversion: 1\ngrid: {map_server: grid.yaml}\n");
  auto archive = LoadKnownMap(dir, {});
  ASSERT_TRUE(archive.ok()) << archive.status();
  EXPECT_FALSE(archive->grid_exact);
  EXPECT_EQ(archive->grid.CountStates().occupied, 2 * 60 + 2 * 38);
}

TEST(PlaceMapRestoreTest, RefusesWhatUpdateCouldNotHaveBuilt) {
  using place_map::Door;
  using place_map::PlaceMap;
  const std::vector<place_map::Place> two = {{1, {0, 0}, 0}, {2, {1, 0}, 0}};
  auto message = [](const absl::StatusOr<PlaceMap>& m) {
    EXPECT_FALSE(m.ok());
    return std::string(m.status().message());
  };
  EXPECT_THAT(message(PlaceMap::Restore({}, {{1, {0, 0}, 0}, {1, {1, 0}, 0}}, {}, {})),
              HasSubstr("places[1]: duplicate id 1"));
  EXPECT_THAT(message(PlaceMap::Restore({}, {{0, {0, 0}, 0}}, {}, {})), HasSubstr("places[0]: id must be > 0"));
  EXPECT_THAT(message(PlaceMap::Restore({}, {{1, {std::nan(""), 0}, 0}}, {}, {})), HasSubstr("non-finite position"));
  EXPECT_THAT(message(PlaceMap::Restore({}, two, {{1, 3, 1.0, false}}, {})), HasSubstr("paths[0]: joins places 1 and 3"));
  EXPECT_THAT(message(PlaceMap::Restore({}, two, {{2, 2, 0.0, false}}, {})), HasSubstr("to itself"));
  EXPECT_THAT(message(PlaceMap::Restore({}, two, {{1, 2, 1.0, false}, {2, 1, 1.0, false}}, {})),
              HasSubstr("paths[1]: a second path between places 1 and 2"));
  EXPECT_THAT(message(PlaceMap::Restore({}, two, {}, {Door{1, {0.5, 0}, 0.0, 0.0, 0.9, 1}})), HasSubstr("width_m"));
  EXPECT_THAT(message(PlaceMap::Restore({}, two, {}, {Door{1, {0.5, 0}, 0.9, 0.0, 1.2, 1}})), HasSubstr("probability"));
  EXPECT_THAT(message(PlaceMap::Restore({}, two, {}, {Door{1, {0.5, 0}, 0.9, 0.0, 0.9, 0}})), HasSubstr("observations"));
  place_map::PlaceMapOptions bad;
  bad.place_spacing_m = -1;
  EXPECT_THAT(message(PlaceMap::Restore(bad, two, {}, {})), HasSubstr("place_spacing_m"));
  // A door on the path splits the rooms; a weak one (a corridor narrowing) does not.
  auto split = PlaceMap::Restore({}, two, {{1, 2, 1.0, false}}, {Door{1, {0.5, 0}, 0.9, 0.0, 0.9, 1}});
  ASSERT_TRUE(split.ok()) << split.status();
  EXPECT_EQ(split->rooms().size(), 2u);
  EXPECT_TRUE(split->paths()[0].through_door);
  EXPECT_EQ(split->RoomAdjacency().size(), 1u);
  auto joined = PlaceMap::Restore({}, two, {{1, 2, 1.0, false}}, {Door{1, {0.5, 0}, 0.9, 0.0, 0.1, 1}});
  ASSERT_TRUE(joined.ok());
  EXPECT_EQ(joined->rooms().size(), 1u);
  EXPECT_TRUE(joined->placeholders().empty());
}

// A room keeps its id when the grouping changes (place_map.h). Four places in a row,
// a door between the second and the third: the room {2, 3, 4} of before has lost
// place 2, the one at its doorway, to room 1 — and is still room 2.
TEST(PlaceMapRestoreTest, RoomsKeepTheirIdsThroughARegrouping) {
  using place_map::Door;
  using place_map::PlaceMap;
  using place_map::Room;
  const std::vector<place_map::Place> row = {{1, {0, 0}, 0}, {2, {1, 0}, 0}, {3, {2, 0}, 0}, {4, {3, 0}, 0}};
  const std::vector<place_map::PlacePath> paths = {{1, 2, 1.0, false}, {2, 3, 1.0, false}, {3, 4, 1.0, false}};
  const std::vector<Door> door_2_3 = {Door{1, {1.5, 0}, 0.9, 0.0, 0.9, 1}};
  auto rooms = [](const PlaceMap& m) {
    std::vector<std::pair<int64_t, std::vector<int64_t>>> out;
    for (const Room& r : m.rooms()) out.push_back({r.id, r.place_ids});
    return out;
  };
  using Rooms = std::vector<std::pair<int64_t, std::vector<int64_t>>>;
  // Without earlier rooms: each room by its smallest place.
  EXPECT_EQ(rooms(*PlaceMap::Restore({}, row, paths, door_2_3)), (Rooms{{1, {1, 2}}, {3, {3, 4}}}));
  // Room 2 was {2, 3, 4}: what is left of it is room 2.
  auto moved = PlaceMap::Restore({}, row, paths, door_2_3, {}, {{1, {1}}, {2, {2, 3, 4}}});
  ASSERT_TRUE(moved.ok()) << moved.status();
  EXPECT_EQ(rooms(*moved), (Rooms{{1, {1, 2}}, {2, {3, 4}}}));
  EXPECT_EQ(moved->FindPlace(3)->room_id, 2);
  EXPECT_EQ(moved->FindPlace(2)->room_id, 1);
  // Rooms that merge keep the id of the one with the most of their places.
  EXPECT_EQ(rooms(*PlaceMap::Restore({}, row, paths, {}, {}, {{1, {1}}, {2, {2}}, {7, {3, 4}}})),
            (Rooms{{7, {1, 2, 3, 4}}}));
  // A group that shares no place takes its smallest place id not in use, or, with
  // none left, a number no place has (new places are numbered after it).
  auto fresh = PlaceMap::Restore({}, {{1, {0, 0}, 0}, {2, {5, 0}, 0}}, {}, {}, {}, {{2, {1}}});
  ASSERT_TRUE(fresh.ok()) << fresh.status();
  EXPECT_EQ(rooms(*fresh), (Rooms{{2, {1}}, {3, {2}}}));
  // Bad earlier rooms are named.
  EXPECT_THAT(std::string(PlaceMap::Restore({}, row, paths, {}, {}, {{0, {1}}}).status().message()),
              HasSubstr("rooms[0]: id must be > 0"));
  EXPECT_THAT(std::string(PlaceMap::Restore({}, row, paths, {}, {}, {{2, {1}}, {2, {3}}}).status().message()),
              HasSubstr("rooms[1]: duplicate id 2"));
  // A saved map whose room ids came through a regrouping loads back with them.
  auto parsed = ParsePlacesFile(PlacesFileText(*moved), "p.yaml", {}, nullptr);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(rooms(*parsed), rooms(*moved));
}

TEST(KnownMapParseTest, ManifestAndPlacesTextReadBackExactly) {
  KnownMapManifest m;
  m.saved_stamp_s = 1.7e9 + 0.123456789;
  m.X_map_base_at_save = mapping::Pose2{{0.1 + 0.2, -1.0 / 3.0}, 2.0943951023931957};
  m.grid_map_server.name = "grid.yaml";
  m.octomap_bt.name = "octomap.bt";
  auto back = ParseKnownMapManifest(KnownMapManifestText(m), "m.yaml");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(*back->saved_stamp_s, *m.saved_stamp_s);
  EXPECT_EQ(back->X_map_base_at_save->p, m.X_map_base_at_save->p);
  EXPECT_EQ(back->X_map_base_at_save->yaw_rad, m.X_map_base_at_save->yaw_rad);
  EXPECT_EQ(back->grid_map_server.name, "grid.yaml");
  EXPECT_THAT(back->grid_map_server.where, HasSubstr("m.yaml:7:15: grid.map_server"));
  EXPECT_FALSE(back->grid_log_odds.present());
  EXPECT_FALSE(back->places.present());
  EXPECT_EQ(back->octomap_bt.name, "octomap.bt");

  auto places = place_map::PlaceMap::Restore({}, {{4, {0.1, 0.7}, 0}, {9, {1.0 / 3.0, -2e-7}, 0}},
                                             {{9, 4, 0.6789, false}}, {}, {{0.3, 1.0 / 7.0}});
  ASSERT_TRUE(places.ok()) << places.status();
  EXPECT_EQ(places->paths()[0].a, 4) << "paths are stored low id first";
  const std::string text = PlacesFileText(*places);
  auto parsed = ParsePlacesFile(text, "p.yaml", {}, nullptr);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  ExpectSamePlaces(*places, *parsed);
  ASSERT_EQ(parsed->dead_ends().size(), 1u);
  EXPECT_EQ(parsed->dead_ends()[0], places->dead_ends()[0]) << "written to 17 digits";
  // Optional on load; a bad entry is named by file, line and key.
  std::string no_dead_ends = text;
  no_dead_ends.replace(no_dead_ends.find("dead_ends:"), no_dead_ends.find("rooms:") - no_dead_ends.find("dead_ends:"), "");
  auto without = ParsePlacesFile(no_dead_ends, "p.yaml", {}, nullptr);
  ASSERT_TRUE(without.ok()) << without.status();
  EXPECT_TRUE(without->dead_ends().empty());
  std::string bad = text;
  bad.replace(bad.find("centroid: ["), std::string("centroid: [").size(), "centroid: [nan, ");
  EXPECT_THAT(std::string(ParsePlacesFile(bad, "p.yaml", {}, nullptr).status().message()),
              ::testing::MatchesRegex(".*p\\.yaml:[0-9]+:[0-9]+: dead_ends\\[0\\]\\.centroid.*"));
  EXPECT_EQ(parsed->rooms().size(), 1u);
  EXPECT_EQ(parsed->rooms()[0].id, 4);
}

}  // namespace
}  // namespace avs::offboard::world_model
