// Tests with recorded streams (DESIGN.md §10; issue 5 item 8). The committed recording
// tests/data/recordings/three_rooms.mcap was made by the real avs-onboard on the
// simulated robot in tools/sim/worlds/three_rooms.yaml, driven by avsctl through the
// real avs-server along the corridor and into every room (tools/record/
// record_three_rooms.sh; tests/data/recordings/README.md). Here it is read with our
// MCAP reader, its telemetry decoded and fed to a fresh server-side WorldModel with the
// default knowledge and the committed place classifiers, exactly as the server does.
//
// What the model must make of it comes from the world file, never from an earlier
// run: the rooms the recorded trajectory entered, the doors between them at their true
// positions, the unexplored floor that placeholders must point at, and the world's free
// space for the occupancy grid. The map frame is the robot's odometry frame at its start
// (the world's robot.start, where the recording run started it), so
// X_world_map = robot.start.
//
// Then the same recording, mutated: NaN poses, wrong-sized scans, stamps out of order,
// truncated and garbled bytes. Each is rejected (or, for bytes, fails to decode) and
// counted, the model is left exactly as it was, and the rest of the recording still
// builds the same map as the clean replay.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "google/protobuf/stubs/logging.h"
#include "offboard/world_model/world_model.h"
#include "onboard/app/robot_config.h"
#include "tests/support/telemetry_feed.h"
#include "tools/sim/world/world_file.h"

namespace avs::testing {
namespace {

using offboard::world_model::WorldModel;
namespace mapping = offboard::mapping;

// AVS_RECORDING=FILE.mcap runs the same checks on another recording of the route (a
// fresh one from tools/record/record_three_rooms.sh --out FILE.mcap).
constexpr char kRecording[] = "tests/data/recordings/three_rooms.mcap";
constexpr char kWorld[] = "tools/sim/worlds/three_rooms.yaml";
constexpr char kRobotConfig[] = "firmware_config/robot.yaml";  // the config the recording run used

// Tolerances. Odometry drifts from the map frame by a few tens of centimetres over the
// route, so a room counts as entered only where the trajectory is well inside it.
constexpr double kEnteredMarginM = 0.75;
constexpr double kDoorToleranceM = 0.3;         // a detected door's centre from the true one
constexpr double kDoorWidthToleranceM = 0.25;   // its width from the true one
constexpr double kPlaceBoundaryMarginM = 0.4;   // places this close to a wall or door belong to either room
constexpr double kFreeSpaceMarginM = 0.15;      // floor this far from walls and furniture is "free"

double Seconds(const google::protobuf::Timestamp& t) { return static_cast<double>(t.seconds()) + t.nanos() * 1e-9; }

// The world with its map frame: the robot's odometry frame at the start.
class WorldFrame {
 public:
  explicit WorldFrame(const sim::World& world) : world_(world), X_world_map_(world.robot_start()) {}
  sim::Vec2 ToWorld(mapping::Vec2 p_map) const { return X_world_map_ * sim::Vec2{p_map.x, p_map.y}; }
  mapping::Vec2 ToMap(sim::Vec2 p_world) const {
    const sim::Vec2 p = X_world_map_.Inverse() * p_world;
    return {p.x, p.y};
  }
  // The room containing p (world frame) at least `margin_m` from its boundary, or -1.
  int RoomWellInside(sim::Vec2 p, double margin_m) const {
    const int room = world_.RoomAt(p);
    if (room < 0) return -1;
    return sim::DistanceToBoundary(p, world_.rooms()[room].polygon) >= margin_m ? room : -1;
  }
  bool InsideBuilding(sim::Vec2 p, double tolerance_m) const {
    if (world_.RoomAt(p) >= 0) return true;
    for (const sim::Room& r : world_.rooms()) {
      if (sim::DistanceToBoundary(p, r.polygon) <= tolerance_m) return true;
    }
    return false;
  }
  const sim::World& world() const { return world_; }

 private:
  const sim::World& world_;
  sim::Pose2 X_world_map_;
};

// Feeds recorded messages [begin, end) to `model`. The robot streams from power-up,
// so the recording may open with scans taken before its first odometry message; the
// model rightly refuses those (FailedPrecondition: no pose for them). Any other
// refusal is an error.
absl::Status FeedAll(const std::vector<RecordedTelemetry>& messages, size_t begin, size_t end, WorldModel* model) {
  for (size_t i = begin; i < end; ++i) {
    absl::StatusOr<std::optional<avs::v1::Transform2D>> added = model->Add(messages[i].telemetry);
    if (added.ok()) continue;
    if (added.status().code() == absl::StatusCode::kFailedPrecondition && model->stats().odometry == 0 &&
        messages[i].telemetry.has_laser_scan()) {
      continue;
    }
    return absl::Status(added.status().code(),
                        absl::StrCat("recorded message ", i, " (sequence ", messages[i].telemetry.sequence(),
                                     "): ", added.status().message()));
  }
  return absl::OkStatus();
}

// Scans recorded before the first odometry message.
int ScansBeforeOdometry(const std::vector<RecordedTelemetry>& messages) {
  int n = 0;
  for (const RecordedTelemetry& m : messages) {
    if (m.telemetry.has_odometry()) break;
    n += m.telemetry.has_laser_scan();
  }
  return n;
}

// The recording, the world, the robot config, and the clean replay, shared by the tests.
class RecordedStreamTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const char* override_path = std::getenv("AVS_RECORDING");
    absl::StatusOr<RecordingContents> recording = ReadRecording(override_path ? override_path : kRecording);
    ASSERT_TRUE(recording.ok()) << recording.status();
    recording_ = new RecordingContents(std::move(*recording));
    absl::StatusOr<sim::World> world = sim::LoadWorld(kWorld);
    ASSERT_TRUE(world.ok()) << world.status();
    world_ = new sim::World(std::move(*world));
    absl::StatusOr<onboard::app::RobotConfig> config = onboard::app::LoadRobotConfig(kRobotConfig);
    ASSERT_TRUE(config.ok()) << config.status();
    laser_height_m_ = config->laser_height_m;
  }
  static void TearDownTestSuite() {
    delete replayed_;
    delete world_;
    delete recording_;
    replayed_ = nullptr;
    world_ = nullptr;
    recording_ = nullptr;
  }
  void SetUp() override {
    ASSERT_NE(recording_, nullptr);
    ASSERT_NE(world_, nullptr);
  }

  // A fresh server-side model fed the recording's messages [0, end).
  static std::unique_ptr<WorldModel> ReplayUpTo(size_t end, bool classifiers = true) {
    absl::StatusOr<WorldModel> model = MakeServerWorldModel(classifiers);
    EXPECT_TRUE(model.ok()) << model.status();
    if (!model.ok()) return nullptr;
    auto out = std::make_unique<WorldModel>(std::move(*model));
    const absl::Status fed = FeedAll(telemetry(), 0, end, out.get());
    EXPECT_TRUE(fed.ok()) << fed;
    return fed.ok() ? std::move(out) : nullptr;
  }
  // The whole recording replayed once per test program (ctest runs each case in its
  // own process, so only the cases that use it pay for it).
  static const WorldModel* Replayed() {
    if (replayed_ == nullptr) replayed_ = ReplayUpTo(telemetry().size()).release();
    return replayed_;
  }

  static const std::vector<RecordedTelemetry>& telemetry() { return recording_->telemetry; }

  // World rooms the recorded trajectory entered (in messages [0, end)): an odometry
  // pose (the map frame up to drift) well inside the room.
  static std::set<int> EnteredRooms(size_t end = std::numeric_limits<size_t>::max()) {
    const WorldFrame frame(*world_);
    std::set<int> out;
    for (size_t i = 0; i < std::min(end, telemetry().size()); ++i) {
      const RecordedTelemetry& m = telemetry()[i];
      if (!m.telemetry.has_odometry()) continue;
      const auto& pose = m.telemetry.odometry().pose();
      const int room = frame.RoomWellInside(frame.ToWorld({pose.x(), pose.y()}), kEnteredMarginM);
      if (room >= 0) out.insert(room);
    }
    return out;
  }

  // Index of the first message at or after `fraction` of the recording's duration.
  static size_t IndexAt(double fraction) {
    const auto& t = telemetry();
    const uint64_t at = t.front().log_time_ns +
                        static_cast<uint64_t>(fraction * static_cast<double>(t.back().log_time_ns - t.front().log_time_ns));
    size_t i = 0;
    while (i < t.size() && t[i].log_time_ns < at) ++i;
    return i;
  }

  static RecordingContents* recording_;
  static sim::World* world_;
  static double laser_height_m_;
  static WorldModel* replayed_;
};

RecordingContents* RecordedStreamTest::recording_ = nullptr;
sim::World* RecordedStreamTest::world_ = nullptr;
double RecordedStreamTest::laser_height_m_ = 0;
WorldModel* RecordedStreamTest::replayed_ = nullptr;

// ---------------------------------------------------------------------------
// The recording itself.

TEST_F(RecordedStreamTest, TheRecordingIsACompleteAvsOnboardRunThroughEveryRoom) {
  const RecordingContents& r = *recording_;
  EXPECT_LT(r.file_bytes, uint64_t{3} << 20) << "keep the committed recording small (README: how to regenerate)";
  ASSERT_GT(r.telemetry.size(), 1000u);
  // Nothing dropped: the recorder numbers telemetry 1, 2, 3, ... as the link sends it.
  for (size_t i = 1; i < r.telemetry.size(); ++i) {
    ASSERT_EQ(r.telemetry[i].telemetry.sequence(), r.telemetry[i - 1].telemetry.sequence() + 1) << "message " << i;
  }
  std::map<avs::v1::Telemetry::PayloadCase, int> kinds;
  double first_s = 0, last_s = 0;
  for (const RecordedTelemetry& m : r.telemetry) {
    ++kinds[m.telemetry.payload_case()];
    if (m.telemetry.has_odometry()) {
      const double s = Seconds(m.telemetry.odometry().header().stamp());
      if (first_s == 0) first_s = s;
      last_s = s;
    }
  }
  const double duration_s = last_s - first_s;
  EXPECT_GT(duration_s, 40.0);
  // The shipped rates (firmware_config/robot.yaml): odometry at most 20 Hz (the link
  // samples the loop's 20 Hz status stream, so it comes out somewhat lower), laser
  // 10 Hz; the camera streams thinned by the recording script.
  const double odometry_hz = kinds[avs::v1::Telemetry::kOdometry] / duration_s;
  EXPECT_GT(odometry_hz, 15.0);
  EXPECT_LT(odometry_hz, 20.5);
  EXPECT_NEAR(kinds[avs::v1::Telemetry::kLaserScan] / duration_s, 10.0, 0.5);
  EXPECT_GT(kinds[avs::v1::Telemetry::kDepthPoints], 10);
  EXPECT_GT(kinds[avs::v1::Telemetry::kAppearance], 20);
  // Every leg of the route was a FollowPath that the robot completed.
  ASSERT_FALSE(r.commands.empty());
  ASSERT_EQ(r.results.size(), r.commands.size());
  for (size_t i = 0; i < r.commands.size(); ++i) {
    EXPECT_TRUE(r.commands[i].has_follow_path()) << r.commands[i].DebugString();
    EXPECT_EQ(r.results[i].command_id(), r.commands[i].id());
    EXPECT_EQ(r.results[i].outcome(), avs::v1::COMMAND_OUTCOME_SUCCEEDED) << r.results[i].DebugString();
  }
  EXPECT_GT(r.map_to_odom, 10u) << "the live server corrected the robot's odometry";
  // The route: the corridor and every room of three_rooms.
  EXPECT_EQ(EnteredRooms().size(), world_->rooms().size());
}

// ---------------------------------------------------------------------------
// Replaying it: three_rooms' rooms, doors, placeholders and free space.

TEST_F(RecordedStreamTest, ReplayAcceptsTheRecordingAndMatchesItsScansToTheMap) {
  ASSERT_NE(Replayed(), nullptr);
  const auto& s = Replayed()->stats();
  int odometry = 0, scans = 0;
  for (const RecordedTelemetry& m : telemetry()) {
    odometry += m.telemetry.has_odometry();
    scans += m.telemetry.has_laser_scan();
  }
  const uint64_t early = static_cast<uint64_t>(ScansBeforeOdometry(telemetry()));
  EXPECT_LE(early, 2u) << "the link starts odometry with the laser";
  EXPECT_EQ(s.rejected, early) << s.last_error;
  EXPECT_EQ(s.odometry, static_cast<uint64_t>(odometry));
  EXPECT_EQ(s.scans, static_cast<uint64_t>(scans) - early);
  EXPECT_GT(s.scans_matched, s.scans * 9 / 10);
  EXPECT_GT(s.depth_frames_integrated, 0u);
  EXPECT_GT(s.place_map_updates, 50u);
}

TEST_F(RecordedStreamTest, ReplayYieldsOneRoomPerRoomTheRouteEnteredWithItsCategory) {
  ASSERT_NE(Replayed(), nullptr);
  const WorldFrame frame(*world_);
  const std::set<int> entered = EnteredRooms();
  const avs::v1::PlaceMap& map = Replayed()->place_map();
  EXPECT_EQ(map.rooms_size(), static_cast<int>(entered.size()));
  // Places well inside one world room share a model room; places in different world
  // rooms are in different model rooms.
  std::map<int, std::set<uint64_t>> model_rooms_of;  // world room -> model rooms of its places
  std::map<uint64_t, std::set<int>> world_rooms_of;  // model room -> world rooms of its places
  for (const avs::v1::Place& p : map.places()) {
    const int room = frame.RoomWellInside(frame.ToWorld({p.pose().x(), p.pose().y()}), kPlaceBoundaryMarginM);
    if (room < 0) continue;
    model_rooms_of[room].insert(p.room_id());
    world_rooms_of[p.room_id()].insert(room);
  }
  for (int room : entered) {
    const std::string& id = world_->rooms()[room].id;
    if (model_rooms_of[room].size() != 1) {
      ADD_FAILURE() << id << " is split over " << model_rooms_of[room].size() << " model rooms";
      continue;
    }
    const uint64_t model_room = *model_rooms_of[room].begin();
    EXPECT_EQ(world_rooms_of[model_room].size(), 1u) << id << " shares its model room with another world room";
    // The chain graph with the classifiers' evidence names the room's category.
    for (const avs::v1::Room& r : map.rooms()) {
      if (r.id() != model_room) continue;
      ASSERT_GT(r.category_size(), 0);
      const avs::v1::CategoryProbability* best = &r.category(0);
      for (const auto& c : r.category()) best = c.probability() > best->probability() ? &c : best;
      EXPECT_EQ(best->category(), sim::Name(world_->rooms()[room].category)) << id << ": " << r.ShortDebugString();
    }
  }
}

TEST_F(RecordedStreamTest, ReplayFindsTheDoorsOfTheEnteredRoomsWhereTheyAre) {
  ASSERT_NE(Replayed(), nullptr);
  const WorldFrame frame(*world_);
  const std::set<int> entered = EnteredRooms();
  const avs::v1::PlaceMap& map = Replayed()->place_map();
  const double threshold = Replayed()->places().options().door_room_threshold;
  int expected = 0;
  for (const sim::Door& door : world_->doors()) {
    if (!entered.count(door.rooms[0]) || !entered.count(door.rooms[1])) continue;
    ++expected;
    const mapping::Vec2 at = frame.ToMap(door.center);
    const avs::v1::Door* found = nullptr;
    for (const avs::v1::Door& d : map.doors()) {
      if (std::hypot(d.pose().x() - at.x, d.pose().y() - at.y) < kDoorToleranceM && d.probability() >= threshold) {
        found = &d;
      }
    }
    ASSERT_NE(found, nullptr) << door.id << " at map (" << at.x << ", " << at.y << "): " << map.ShortDebugString();
    EXPECT_NEAR(found->width_m(), door.width_m, kDoorWidthToleranceM) << door.id;
  }
  EXPECT_EQ(expected, static_cast<int>(world_->doors().size()));
  // No door where the world has none (a false door would split a room).
  for (const avs::v1::Door& d : map.doors()) {
    if (d.probability() < threshold) continue;
    double nearest = std::numeric_limits<double>::infinity();
    for (const sim::Door& door : world_->doors()) {
      const mapping::Vec2 at = frame.ToMap(door.center);
      nearest = std::min(nearest, std::hypot(d.pose().x() - at.x, d.pose().y() - at.y));
    }
    EXPECT_LT(nearest, kDoorToleranceM) << "door " << d.id() << " p " << d.probability() << " at map ("
                                        << d.pose().x() << ", " << d.pose().y() << ") is not in the world";
  }
}

// The world's floor on the grid's lattice, compared with the grid.
struct FloorCells {
  std::vector<mapping::CellIndex> cells;  // world free floor (kFreeSpaceMarginM from walls and obstacles)
  std::vector<int> room;                  // its world room
};

FloorCells WorldFloor(const WorldFrame& frame, const mapping::OccupancyGrid& grid, double laser_height_m) {
  FloorCells out;
  const sim::Box2& b = frame.world().bounds();
  const mapping::Vec2 corners[4] = {frame.ToMap(b.min), frame.ToMap(b.max), frame.ToMap({b.min.x, b.max.y}),
                                    frame.ToMap({b.max.x, b.min.y})};
  mapping::CellIndex lo = grid.CellAt(corners[0]), hi = lo;
  for (const mapping::Vec2& c : corners) {
    const mapping::CellIndex k = grid.CellAt(c);
    lo = {std::min(lo.x, k.x), std::min(lo.y, k.y)};
    hi = {std::max(hi.x, k.x), std::max(hi.y, k.y)};
  }
  const sim::HeightBand band = sim::HeightBand::At(laser_height_m);
  for (int y = lo.y; y <= hi.y; ++y) {
    for (int x = lo.x; x <= hi.x; ++x) {
      const sim::Vec2 p = frame.ToWorld(grid.CellCenter({x, y}));
      const int room = frame.RoomWellInside(p, kFreeSpaceMarginM);
      if (room < 0) continue;
      if (frame.world().obstacles().DistanceToNearest(p, band, kFreeSpaceMarginM) < kFreeSpaceMarginM) continue;
      out.cells.push_back({x, y});
      out.room.push_back(room);
    }
  }
  return out;
}

TEST_F(RecordedStreamTest, ReplayedGridIsTheWorldsFreeSpaceAndWalls) {
  ASSERT_NE(Replayed(), nullptr);
  const WorldFrame frame(*world_);
  const mapping::OccupancyGrid& grid = Replayed()->mapper().grid();
  const sim::HeightBand band = sim::HeightBand::At(laser_height_m_);
  const double r = grid.resolution_m();
  int64_t free = 0, free_inside = 0, occupied = 0, occupied_on_obstacle = 0;
  const mapping::CellBox& box = grid.bounds();
  for (int y = box.min.y; y < box.max.y; ++y) {
    for (int x = box.min.x; x < box.max.x; ++x) {
      const mapping::CellState state = grid.State({x, y});
      if (state == mapping::CellState::kUnknown) continue;
      const sim::Vec2 p = frame.ToWorld(grid.CellCenter({x, y}));
      if (state == mapping::CellState::kFree) {
        ++free;
        free_inside += frame.InsideBuilding(p, 1.5 * r);
      } else {
        ++occupied;
        occupied_on_obstacle += frame.world().obstacles().DistanceToNearest(p, band, 1.0) <= 2 * r;
      }
    }
  }
  ASSERT_GT(free, 10000);
  EXPECT_GT(static_cast<double>(free_inside) / free, 0.995) << free - free_inside << " of " << free
                                                           << " free cells lie outside the building";
  EXPECT_GT(static_cast<double>(occupied_on_obstacle) / occupied, 0.97)
      << occupied - occupied_on_obstacle << " of " << occupied << " occupied cells are not on a wall or furniture";
  // Each entered room's floor was seen: nearly all of it is free on the grid (what
  // furniture hides from every pose of the route is the rest).
  const FloorCells floor = WorldFloor(frame, grid, laser_height_m_);
  std::map<int, std::pair<int, int>> seen;  // room -> (free on the grid, floor cells)
  for (size_t i = 0; i < floor.cells.size(); ++i) {
    auto& [f, n] = seen[floor.room[i]];
    ++n;
    f += grid.State(floor.cells[i]) == mapping::CellState::kFree;
  }
  for (int room : EnteredRooms()) {
    const auto [f, n] = seen[room];
    ASSERT_GT(n, 0);
    EXPECT_GT(static_cast<double>(f) / n, 0.95) << world_->rooms()[room].id << ": " << f << " of " << n
                                               << " floor cells seen free";
  }
}

// What a model's placeholders should be, from the world: where its grid left the
// world's space unexplored.
struct PlaceholderCheck {
  std::vector<std::string> misplaced;  // placeholders that look at nothing unexplored
  std::vector<std::string> missing;    // sizeable unexplored regions without a placeholder
  int sizeable_regions = 0;
  int placeholders = 0;
};

PlaceholderCheck CheckPlaceholders(const WorldModel& model, const WorldFrame& frame, double laser_height_m) {
  PlaceholderCheck out;
  const mapping::OccupancyGrid& grid = model.mapper().grid();
  const double r = grid.resolution_m();
  auto seen_free_next_to = [&](mapping::CellIndex c) {
    for (const mapping::CellIndex d : {mapping::CellIndex{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
      if (grid.State({c.x + d.x, c.y + d.y}) == mapping::CellState::kFree) return true;
    }
    return false;
  };
  // (1) Each placeholder looks into space the route left unexplored: cells inside a
  // room (not its walls), never observed, next to floor seen free — however small the
  // pocket (behind a plant, the unseen end of a counter). Cells the laser did observe,
  // with evidence too mixed to call free or occupied (the near side of a wall), are
  // explored; so is everything outside the building.
  auto unexplored_near = [&](mapping::Vec2 p_map, double radius_m) {
    const mapping::CellIndex c = grid.CellAt(p_map);
    const int k = static_cast<int>(std::ceil(radius_m / r));
    for (int dy = -k; dy <= k; ++dy) {
      for (int dx = -k; dx <= k; ++dx) {
        const mapping::CellIndex q{c.x + dx, c.y + dy};
        const mapping::Vec2 q_map = grid.CellCenter(q);
        if (std::hypot(q_map.x - p_map.x, q_map.y - p_map.y) > radius_m) continue;
        if (grid.Observed(q) || !seen_free_next_to(q)) continue;
        if (frame.RoomWellInside(frame.ToWorld(q_map), r) >= 0) return true;
      }
    }
    return false;
  };
  const auto& placeholders = model.places().placeholders();
  out.placeholders = static_cast<int>(placeholders.size());
  for (const auto& h : placeholders) {
    const sim::Vec2 at = frame.ToWorld(h.position), looks = frame.ToWorld(h.frontier_centroid);
    if (!frame.InsideBuilding(at, 0.0) || !unexplored_near(h.frontier_centroid, 0.3)) {
      out.misplaced.push_back(absl::StrFormat(
          "placeholder %d (p(h) %.2f) at world (%.2f, %.2f) looks at (%.2f, %.2f): nothing unexplored in the building "
          "there (a wall seen with mixed evidence, or the outside)",
          h.id, h.open_space_probability, at.x, at.y, looks.x, looks.y));
    }
  }
  // (2) Each sizeable region of unexplored floor (the world's floor, off walls and
  // furniture, that the grid does not know; at least 1 m², seen into along more than
  // twice the frontier minimum width) has a placeholder looking at its edge.
  const FloorCells floor = WorldFloor(frame, grid, laser_height_m);
  std::set<std::pair<int, int>> unexplored;
  for (const mapping::CellIndex& c : floor.cells) {
    if (grid.State(c) == mapping::CellState::kUnknown) unexplored.insert({c.x, c.y});
  }
  const double min_edge_m = 2 * model.places().options().frontiers.min_width_m;
  std::set<std::pair<int, int>> done;
  for (const auto& start : unexplored) {
    if (!done.insert(start).second) continue;
    std::vector<std::pair<int, int>> stack{start};
    std::vector<mapping::Vec2> edge;
    int cells = 0;
    while (!stack.empty()) {
      const auto [x, y] = stack.back();
      stack.pop_back();
      ++cells;
      if (seen_free_next_to({x, y})) edge.push_back(grid.CellCenter({x, y}));
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const std::pair<int, int> n{x + dx, y + dy};
          if (unexplored.count(n) && done.insert(n).second) stack.push_back(n);
        }
      }
    }
    if (cells * r * r < 1.0 || static_cast<double>(edge.size()) * r < min_edge_m) continue;
    ++out.sizeable_regions;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& h : placeholders) {
      for (const mapping::Vec2& e : edge) {
        best = std::min(best, std::hypot(e.x - h.frontier_centroid.x, e.y - h.frontier_centroid.y));
      }
    }
    if (best > 1.0) {
      const sim::Vec2 w = frame.ToWorld(edge.front());
      out.missing.push_back(absl::StrFormat("%.1f m² of unexplored floor seen from near world (%.2f, %.2f)",
                                            cells * r * r, w.x, w.y));
    }
  }
  return out;
}

// Halfway the robot has been in the corridor, office1 and the kitchen, not in office2:
// office2 is unexplored floor the model sees into through its door from the corridor,
// and must hold a placeholder for.
TEST_F(RecordedStreamTest, HalfwayPlaceholdersLookAtTheRoomNotYetVisitedAndNowhereElse) {
  const WorldFrame frame(*world_);
  const size_t half = IndexAt(0.5);
  const int office2 = world_->FindRoom("office2");
  ASSERT_GE(office2, 0);
  ASSERT_FALSE(EnteredRooms(half).count(office2)) << "the route visits office2 last";
  std::unique_ptr<WorldModel> halfway = ReplayUpTo(half);
  ASSERT_NE(halfway, nullptr);
  const PlaceholderCheck check = CheckPlaceholders(*halfway, frame, laser_height_m_);
  EXPECT_GT(check.sizeable_regions, 0);
  EXPECT_GT(check.placeholders, 0);
  for (const std::string& m : check.missing) ADD_FAILURE() << m << " has no placeholder";
  for (const std::string& m : check.misplaced) ADD_FAILURE() << m;
}

// At the end the route has been in every room: what is left unexplored are pockets
// (behind furniture, in corners); wherever a sizeable region is left, a placeholder
// looks at it, and no placeholder looks anywhere else.
TEST_F(RecordedStreamTest, FinalPlaceholdersLookOnlyAtWhatTheRouteLeftUnexplored) {
  ASSERT_NE(Replayed(), nullptr);
  const PlaceholderCheck check = CheckPlaceholders(*Replayed(), WorldFrame(*world_), laser_height_m_);
  for (const std::string& m : check.missing) ADD_FAILURE() << m << " has no placeholder";
  for (const std::string& m : check.misplaced) ADD_FAILURE() << m;
  EXPECT_EQ(Replayed()->place_map().placeholders_size(), check.placeholders);
}

// ---------------------------------------------------------------------------
// Malformed and out-of-order telemetry, made from the recording's own messages.

const RecordedTelemetry* NextOf(const std::vector<RecordedTelemetry>& t, size_t from,
                                avs::v1::Telemetry::PayloadCase kind) {
  for (size_t i = from; i < t.size(); ++i) {
    if (t[i].telemetry.payload_case() == kind) return &t[i];
  }
  return nullptr;
}
const RecordedTelemetry* LastOf(const std::vector<RecordedTelemetry>& t, size_t before,
                                avs::v1::Telemetry::PayloadCase kind) {
  for (size_t i = before; i-- > 0;) {
    if (t[i].telemetry.payload_case() == kind) return &t[i];
  }
  return nullptr;
}

void SetStamp(double s, google::protobuf::Timestamp* t) {
  t->set_seconds(static_cast<int64_t>(std::floor(s)));
  t->set_nanos(static_cast<int32_t>((s - std::floor(s)) * 1e9));
}

TEST_F(RecordedStreamTest, MalformedAndOutOfOrderTelemetryIsRejectedCountedAndChangesNothing) {
  ASSERT_NE(Replayed(), nullptr);
  const auto& t = telemetry();
  const size_t half = IndexAt(0.5);
  std::unique_ptr<WorldModel> replayed = ReplayUpTo(half);
  ASSERT_NE(replayed, nullptr);
  WorldModel& model = *replayed;
  ASSERT_GT(model.place_map().places_size(), 3);

  const RecordedTelemetry* odometry = NextOf(t, half, avs::v1::Telemetry::kOdometry);
  const RecordedTelemetry* scan = NextOf(t, half, avs::v1::Telemetry::kLaserScan);
  const RecordedTelemetry* depth = NextOf(t, half, avs::v1::Telemetry::kDepthPoints);
  const RecordedTelemetry* appearance = NextOf(t, half, avs::v1::Telemetry::kAppearance);
  const RecordedTelemetry* last_scan = LastOf(t, half, avs::v1::Telemetry::kLaserScan);
  const RecordedTelemetry* last_odometry = LastOf(t, half, avs::v1::Telemetry::kOdometry);
  ASSERT_TRUE(odometry && scan && depth && appearance && last_scan && last_odometry);
  const double last_scan_s = Seconds(last_scan->telemetry.laser_scan().header().stamp());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();

  struct Case {
    std::string what;
    avs::v1::Telemetry message;
    absl::StatusCode code;
  };
  std::vector<Case> cases;
  auto add = [&](std::string what, const RecordedTelemetry* from, absl::StatusCode code, auto mutate) {
    avs::v1::Telemetry m = from->telemetry;
    mutate(&m);
    cases.push_back({std::move(what), std::move(m), code});
  };
  using Code = absl::StatusCode;
  add("odometry with a NaN x", odometry, Code::kInvalidArgument,
      [&](avs::v1::Telemetry* m) { m->mutable_odometry()->mutable_pose()->set_x(nan); });
  add("odometry with an infinite yaw", odometry, Code::kInvalidArgument,
      [&](avs::v1::Telemetry* m) { m->mutable_odometry()->mutable_pose()->set_yaw(inf); });
  add("odometry with a NaN velocity", odometry, Code::kInvalidArgument,
      [&](avs::v1::Telemetry* m) { m->mutable_odometry()->set_linear_velocity_mps(nan); });
  add("odometry stamped before the last one", odometry, Code::kOutOfRange, [&](avs::v1::Telemetry* m) {
    *m->mutable_odometry()->mutable_header()->mutable_stamp() = last_odometry->telemetry.odometry().header().stamp();
  });
  add("the last odometry again", last_odometry, Code::kOutOfRange, [](avs::v1::Telemetry*) {});
  add("scan with a NaN range", scan, Code::kInvalidArgument,
      [&](avs::v1::Telemetry* m) { m->mutable_laser_scan()->set_ranges(100, static_cast<float>(nan)); });
  add("scan with a NaN sensor pose", scan, Code::kInvalidArgument,
      [&](avs::v1::Telemetry* m) { m->mutable_laser_scan()->mutable_sensor_pose()->set_yaw(nan); });
  add("scan one ray short", scan, Code::kInvalidArgument,
      [](avs::v1::Telemetry* m) { m->mutable_laser_scan()->mutable_ranges()->RemoveLast(); });
  add("scan one ray long", scan, Code::kInvalidArgument,
      [](avs::v1::Telemetry* m) { m->mutable_laser_scan()->add_ranges(1.0f); });
  add("scan of half the rays over the same angles", scan, Code::kInvalidArgument, [](avs::v1::Telemetry* m) {
    auto* r = m->mutable_laser_scan()->mutable_ranges();
    r->Truncate(r->size() / 2);
  });
  add("scan without rays", scan, Code::kInvalidArgument,
      [](avs::v1::Telemetry* m) { m->mutable_laser_scan()->clear_ranges(); });
  add("scan with range_min above range_max", scan, Code::kInvalidArgument, [](avs::v1::Telemetry* m) {
    m->mutable_laser_scan()->set_range_min(m->laser_scan().range_max() + 1);
  });
  add("scan stamped before the last scan", scan, Code::kOutOfRange, [&](avs::v1::Telemetry* m) {
    SetStamp(last_scan_s - 0.05, m->mutable_laser_scan()->mutable_header()->mutable_stamp());
  });
  add("the last scan again", last_scan, Code::kOutOfRange, [](avs::v1::Telemetry*) {});
  add("depth points with a count that does not match the bytes", depth, Code::kInvalidArgument,
      [](avs::v1::Telemetry* m) { m->mutable_depth_points()->set_point_count(m->depth_points().point_count() + 1); });
  add("depth points with a NaN sensor position", depth, Code::kInvalidArgument, [&](avs::v1::Telemetry* m) {
    m->mutable_depth_points()->mutable_sensor_pose_odom()->mutable_position()->set_z(nan);
  });
  add("depth points with a non-unit orientation", depth, Code::kInvalidArgument, [](avs::v1::Telemetry* m) {
    m->mutable_depth_points()->mutable_sensor_pose_odom()->mutable_orientation()->set_w(3.0);
  });
  add("depth points cut short", depth, Code::kInvalidArgument, [](avs::v1::Telemetry* m) {
    std::string* points = m->mutable_depth_points()->mutable_points();
    points->resize(points->size() - 5);
  });
  add("appearance descriptor of the wrong length", appearance, Code::kInvalidArgument,
      [](avs::v1::Telemetry* m) { m->mutable_appearance()->add_values(0.0f); });
  add("appearance descriptor of an unknown kind", appearance, Code::kInvalidArgument,
      [](avs::v1::Telemetry* m) { m->mutable_appearance()->set_kind("not_a_descriptor"); });
  add("appearance descriptor with a NaN value", appearance, Code::kInvalidArgument,
      [&](avs::v1::Telemetry* m) { m->mutable_appearance()->set_values(0, static_cast<float>(nan)); });
  {
    avs::v1::Telemetry detection;
    detection.set_sequence(odometry->telemetry.sequence());
    auto* d = detection.mutable_detection();
    *d->mutable_header()->mutable_stamp() = odometry->telemetry.odometry().header().stamp();
    d->mutable_header()->set_frame_id("camera_optical");
    d->set_label("monitor");
    d->set_confidence(0.9f);
    cases.push_back({"detection in a frame the server cannot place", detection, Code::kInvalidArgument});
    d->mutable_header()->set_frame_id("odom");
    d->clear_label();
    cases.push_back({"detection without a label", detection, Code::kInvalidArgument});
  }

  const uint64_t early = model.stats().rejected;
  uint64_t rejected = early;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string before = ModelFingerprint(model);
    absl::StatusOr<std::optional<avs::v1::Transform2D>> added = model.Add(c.message);
    ASSERT_FALSE(added.ok());
    EXPECT_EQ(added.status().code(), c.code) << added.status();
    EXPECT_EQ(model.stats().rejected, ++rejected);
    EXPECT_EQ(model.stats().last_error, std::string(added.status().message()));
    EXPECT_EQ(ModelFingerprint(model), before) << "a rejected message changed the model";
  }

  // The recording goes on as if nothing had happened: the same map as the clean replay.
  ASSERT_TRUE(FeedAll(t, half, t.size(), &model).ok());
  EXPECT_EQ(model.stats().rejected, early + cases.size());
  EXPECT_EQ(ModelFingerprint(model), ModelFingerprint(*Replayed()));

}

// A scan with one return farther away than the grid can hold (a garbled range_max and
// range): the model may ignore the far return (a scan the motion filter keeps out of
// the grid) or refuse the scan (OutOfRange from the grid); refused means nothing in the
// model changed — map→odom and the scan clock included — so the genuine scan that
// follows goes in as usual.
TEST_F(RecordedStreamTest, AScanReachingBeyondTheMapIsRefusedWithoutMovingTheMap) {
  const auto& t = telemetry();
  const size_t start = IndexAt(0.3);
  std::unique_ptr<WorldModel> model = ReplayUpTo(start, /*classifiers=*/false);
  ASSERT_NE(model, nullptr);
  const double extent_m = model->mapper().options().grid.max_extent_m;
  int tried = 0;
  for (size_t i = start; i < t.size() && tried < 60; ++i) {
    if (!t[i].telemetry.has_laser_scan()) {
      ASSERT_TRUE(model->Add(t[i].telemetry).ok()) << "recorded message " << i;
      continue;
    }
    ++tried;
    avs::v1::Telemetry far = t[i].telemetry;
    avs::v1::LaserScan* scan = far.mutable_laser_scan();
    scan->set_range_max(static_cast<float>(4 * extent_m));
    scan->set_ranges(scan->ranges_size() / 2, static_cast<float>(2 * extent_m));
    const std::string before = ModelFingerprint(*model);
    absl::StatusOr<std::optional<avs::v1::Transform2D>> added = model->Add(far);
    if (added.ok()) continue;  // the far return was ignored; the scan took the genuine one's place
    EXPECT_EQ(added.status().code(), absl::StatusCode::kOutOfRange) << added.status();
    EXPECT_EQ(ModelFingerprint(*model), before) << "recorded scan " << i << " with a far return was refused ("
                                                << added.status().message() << ") but the model changed";
    added = model->Add(t[i].telemetry);
    EXPECT_TRUE(added.ok()) << "the genuine scan " << i << " after the refused one: " << added.status();
    return;
  }
  ADD_FAILURE() << "no far scan reached the grid in " << tried << " scans";
}

TEST_F(RecordedStreamTest, TruncatedRecordedBytesNeverReachTheModel) {
  const auto& t = telemetry();
  const size_t at = IndexAt(0.2);
  std::unique_ptr<WorldModel> replayed = ReplayUpTo(at, /*classifiers=*/false);
  ASSERT_NE(replayed, nullptr);
  WorldModel& model = *replayed;
  const std::string before = ModelFingerprint(model);
  google::protobuf::LogSilencer quiet;  // protobuf logs every invalid UTF-8 string it meets
  // Every proper prefix of the next message of each kind. A Telemetry is a sequence
  // number and one length-delimited payload, so a prefix either fails to parse or
  // holds no payload at all — which the model must take as nothing.
  FeedCounts counts;
  uint64_t prefixes = 0;
  for (auto kind : {avs::v1::Telemetry::kOdometry, avs::v1::Telemetry::kLaserScan, avs::v1::Telemetry::kDepthPoints,
                    avs::v1::Telemetry::kAppearance, avs::v1::Telemetry::kSafetyState}) {
    const RecordedTelemetry* m = NextOf(t, at, kind);
    ASSERT_NE(m, nullptr) << kind;
    for (size_t n = 0; n < m->bytes.size(); ++n, ++prefixes) {
      avs::v1::Telemetry parsed;
      const bool parses = parsed.ParseFromArray(m->bytes.data(), static_cast<int>(n));
      EXPECT_TRUE(!parses || parsed.payload_case() == avs::v1::Telemetry::PAYLOAD_NOT_SET) << kind << " prefix " << n;
      FeedSerialized(std::string_view(m->bytes).substr(0, n), &model, &counts);
    }
  }
  EXPECT_EQ(counts.accepted + counts.undecodable, prefixes);
  EXPECT_GT(counts.undecodable, prefixes * 9 / 10);
  EXPECT_EQ(counts.rejected, 0u);
  EXPECT_EQ(ModelFingerprint(model), before);
}

TEST_F(RecordedStreamTest, GarbledRecordedBytesAreRejectedOrHarmlessNeverACrash) {
  const auto& t = telemetry();
  const size_t at = IndexAt(0.2);
  std::unique_ptr<WorldModel> replayed = ReplayUpTo(at, /*classifiers=*/false);
  ASSERT_NE(replayed, nullptr);
  WorldModel& model = *replayed;
  // Recorded messages with bytes overwritten, inserted or deleted (seeded), as frames
  // through the same checked feed the fuzz target uses: each rejected one is counted
  // once by the model and changes nothing.
  google::protobuf::LogSilencer quiet;
  std::mt19937 rng(20130501);
  std::string frames;
  uint64_t garbled = 0;
  for (size_t i = at; i < t.size() && garbled < 3000; ++i) {
    const std::string& bytes = t[i].bytes;
    if (bytes.size() < 8) continue;
    for (int k = 0; k < 10; ++k, ++garbled) {
      std::string g = bytes;
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits && !g.empty(); ++e) {
        const size_t pos = rng() % g.size();
        switch (rng() % 3) {
          case 0: g[pos] = static_cast<char>(rng()); break;
          case 1: g.insert(pos, 1, static_cast<char>(rng())); break;
          default: g.erase(pos, 1); break;
        }
      }
      AppendFrame(g, &frames);
    }
  }
  absl::StatusOr<FeedCounts> counts = FeedFramesChecked(frames, &model);
  ASSERT_TRUE(counts.ok()) << counts.status();
  EXPECT_EQ(counts->accepted + counts->undecodable + counts->rejected, garbled);
  EXPECT_EQ(model.stats().rejected, static_cast<uint64_t>(ScansBeforeOdometry(t)) + counts->rejected);
  EXPECT_GT(counts->undecodable, 0u);
  EXPECT_GT(counts->rejected, 0u) << "garbled but parseable messages (stamps, sizes) must be caught by the model";
}

TEST(TelemetryFramesTest, FramesRoundTripAndATruncatedLastFrameKeepsWhatIsLeft) {
  std::string input;
  AppendFrame("abc", &input);
  AppendFrame("", &input);
  AppendFrame(std::string(300, 'x'), &input);
  std::vector<std::string_view> frames = SplitFrames(input);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0], "abc");
  EXPECT_EQ(frames[1], "");
  EXPECT_EQ(frames[2], std::string(300, 'x'));
  frames = SplitFrames(std::string_view(input).substr(0, input.size() - 100));
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[2].size(), 200u);
  EXPECT_TRUE(SplitFrames("abc").empty()) << "fewer than 4 bytes: no frame";
}

}  // namespace
}  // namespace avs::testing
