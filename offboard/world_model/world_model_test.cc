#include "offboard/world_model/world_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <utility>
#include <tuple>

#include "offboard/views/target_distribution.h"
#include "offboard/views/view_planner.h"
#include "offboard/world_model/map_export.h"
#include "offboard/world_model/sim_telemetry.h"

namespace avs::offboard::world_model {
namespace {

using testing::SimDrive;
using testing::SimDriveOptions;
using testing::Stamp;

// The simulated robot (odometry noise on) drives corridor → kitchen in
// three_rooms; its telemetry, as avs-onboard would send it, feeds the model.
class WorldModelTest : public ::testing::Test {
 protected:
  void SetUp() override { Start(/*cameras=*/false); }

  void Start(bool cameras, const WorldModelOptions& options = {}) {
    SimDriveOptions o;
    o.cameras = cameras;
    auto drive = SimDrive::Create(o);
    ASSERT_TRUE(drive.ok()) << drive.status();
    drive_ = std::move(*drive);
    auto knowledge = knowledge::LoadKnowledge();
    ASSERT_TRUE(knowledge.ok()) << knowledge.status();
    auto model = WorldModel::Create(options, std::move(*knowledge));
    ASSERT_TRUE(model.ok()) << model.status();
    model_ = std::make_unique<WorldModel>(std::move(*model));
  }

  // Drives to `goal` (world frame, ground truth steering) at 0.4 m/s.
  void DriveTo(double gx, double gy) {
    drive_->DriveTo(gx, gy, [&](const avs::v1::Telemetry& t) {
      auto result = model_->Add(t);
      ASSERT_TRUE(result.ok()) << result.status();
      if (result->has_value()) ++corrections_;
    });
  }
  double Now() const { return drive_->stamp_s(); }

  std::unique_ptr<SimDrive> drive_;
  std::unique_ptr<WorldModel> model_;
  int corrections_ = 0;
};

TEST_F(WorldModelTest, TelemetryBecomesAPlaceMapWithRoomsDoorsAndBeliefs) {
  DriveTo(7.5, 5.0);
  DriveTo(7.5, 2.8);
  DriveTo(8.2, 1.5);
  const avs::v1::PlaceMap& map = model_->place_map();
  EXPECT_GE(model_->stats().scans, 150u);
  EXPECT_GT(model_->stats().scans_matched, model_->stats().scans / 2);
  EXPECT_GT(corrections_, 0) << "map->odom corrections for the robot";
  ASSERT_GE(map.places_size(), 8);
  ASSERT_EQ(map.rooms_size(), 2) << map.DebugString();
  bool kitchen_door = false;
  for (const auto& d : map.doors()) {
    // The map frame is the odom frame at the start (1, 5) facing +x: the kitchen door (7.5, 4) is at (6.5, -1).
    kitchen_door |= std::hypot(d.pose().x() - 6.5, d.pose().y() + 1.0) < 0.35 && d.probability() >= 0.5;
  }
  EXPECT_TRUE(kitchen_door);
  for (const auto& room : map.rooms()) {
    double sum = 0;
    for (const auto& c : room.category()) sum += c.probability();
    EXPECT_NEAR(sum, 1.0, 1e-6) << "room " << room.id();
    EXPECT_GT(room.objects_size(), 0);
  }
  ASSERT_GT(map.placeholders_size(), 0);
  for (const auto& h : map.placeholders()) {
    EXPECT_GE(h.new_room_probability(), 0.0);
    EXPECT_LE(h.new_room_probability(), 1.0);
    EXPECT_GT(h.new_room_category_size(), 0);
  }
}

// Same rooms, cells and outlines.
void ExpectSameRegions(const RoomRegions& got, const RoomRegions& want, const mapping::OccupancyGrid& grid) {
  ASSERT_EQ(got.regions().size(), want.regions().size());
  for (size_t i = 0; i < want.regions().size(); ++i) {
    const RoomRegion& a = got.regions()[i];
    const RoomRegion& b = want.regions()[i];
    EXPECT_EQ(a.room_id, b.room_id);
    EXPECT_EQ(a.cell_count, b.cell_count);
    EXPECT_EQ(a.cells.min, b.cells.min);
    EXPECT_EQ(a.cells.max, b.cells.max);
    EXPECT_EQ(a.outline, b.outline);
  }
  const mapping::CellBox& box = grid.bounds();
  for (int y = box.min.y; y < box.max.y; ++y) {
    for (int x = box.min.x; x < box.max.x; ++x) {
      const mapping::Vec2 p = grid.CellCenter({x, y});
      ASSERT_EQ(got.RoomAt(p), want.RoomAt(p)) << x << ", " << y;
    }
  }
}

TEST_F(WorldModelTest, RoomRegionsKeptWhileNothingChangedAreThoseComputedFromScratch) {
  // Every refresh's regions against RoomRegions::Compute on the model's grid and place
  // map: while the robot drives (recomputed) and while it stands still scanning the
  // same scene (the states settle and the regions are kept).
  uint64_t updates = 0;
  avs::v1::Telemetry last_odometry, last_scan;
  auto check = [&](const avs::v1::Telemetry& t) {
    auto result = model_->Add(t);
    ASSERT_TRUE(result.ok()) << result.status();
    if (t.has_odometry()) last_odometry = t;
    if (t.has_laser_scan()) last_scan = t;
    if (model_->stats().place_map_updates == updates) return;
    updates = model_->stats().place_map_updates;
    absl::StatusOr<RoomRegions> fresh = RoomRegions::Compute(model_->mapper().grid(), model_->places());
    ASSERT_TRUE(fresh.ok()) << fresh.status();
    ExpectSameRegions(model_->room_regions(), *fresh, model_->mapper().grid());
  };
  drive_->DriveTo(7.5, 5.0, check);
  drive_->DriveTo(7.5, 2.8, check);
  const uint64_t reused_driving = model_->stats().room_regions_reused;
  const uint64_t updates_driving = model_->stats().place_map_updates;
  ASSERT_TRUE(last_odometry.has_odometry() && last_scan.has_laser_scan());
  const double t0 = Now();
  for (int k = 1; k <= 300; ++k) {  // 30 s standing still
    avs::v1::Telemetry odometry = last_odometry, scan = last_scan;
    *odometry.mutable_odometry()->mutable_header()->mutable_stamp() = Stamp(t0 + 0.1 * k);
    *scan.mutable_laser_scan()->mutable_header()->mutable_stamp() = Stamp(t0 + 0.1 * k);
    check(odometry);
    check(scan);
  }
  EXPECT_LT(reused_driving, updates_driving) << "driving into new space changes the grid's states";
  EXPECT_GT(model_->stats().room_regions_reused, reused_driving) << "standing still, the states settle";
}

TEST_F(WorldModelTest, MalformedAndOutOfOrderTelemetryIsRejectedAndCounted) {
  DriveTo(3.0, 5.0);
  const uint64_t scans = model_->stats().scans;
  avs::v1::Telemetry nan;
  nan.mutable_odometry()->mutable_pose()->set_x(std::nan(""));
  EXPECT_FALSE(model_->Add(nan).ok());
  avs::v1::Telemetry old;
  *old.mutable_odometry()->mutable_header()->mutable_stamp() = Stamp(1.7e9 + 0.5);  // before the last
  EXPECT_FALSE(model_->Add(old).ok());
  avs::v1::Telemetry empty_scan;
  *empty_scan.mutable_laser_scan()->mutable_header()->mutable_stamp() = Stamp(Now() + 1);
  EXPECT_FALSE(model_->Add(empty_scan).ok());
  EXPECT_EQ(model_->stats().rejected, 3u);
  EXPECT_EQ(model_->stats().scans, scans);
}

// World (three_rooms) to map frame: the map is the odom frame at the start pose (1, 5, 0).
mapping::Vec2 ToMap(double wx, double wy) { return {wx - 1.0, wy - 5.0}; }

int64_t RoomOfPlaceNear(const WorldModel& model, double wx, double wy) {
  const mapping::Vec2 p = ToMap(wx, wy);
  const place_map::Place* best = nullptr;
  for (const place_map::Place& place : model.places().places()) {
    if (best == nullptr || mapping::Norm(place.position - p) < mapping::Norm(best->position - p)) best = &place;
  }
  return best == nullptr ? -1 : best->room_id;
}

using Points = std::vector<std::pair<double, double>>;
using KeySet = std::set<std::tuple<int, int, int>>;
KeySet OccupiedKeys(const octomap::OcTree& tree) {
  octomap::OcTree expanded(tree);
  expanded.expand();
  KeySet out;
  for (auto it = expanded.begin_leafs(), end = expanded.end_leafs(); it != end; ++it) {
    if (expanded.isNodeOccupied(*it)) out.insert({it.getKey()[0], it.getKey()[1], it.getKey()[2]});
  }
  return out;
}

// Occupied cells of `tree` whose centres lie in the world-frame box.
int OccupiedIn(const octomap::OcTree& tree, double wx0, double wy0, double wx1, double wy1, double z0, double z1) {
  int n = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const mapping::Vec2 lo = ToMap(wx0, wy0), hi = ToMap(wx1, wy1);
    if (it.getX() >= lo.x && it.getX() <= hi.x && it.getY() >= lo.y && it.getY() <= hi.y && it.getZ() >= z0 &&
        it.getZ() <= z1) {
      ++n;
    }
  }
  return n;
}

class WorldModelDepthTest : public WorldModelTest {
 protected:
  void SetUp() override { Start(/*cameras=*/true); }
};

TEST_F(WorldModelDepthTest, DepthPointsBecomeRoomOcTreesInsideRoomBounds) {
  DriveTo(7.5, 5.0);
  DriveTo(7.5, 2.8);
  DriveTo(8.2, 1.5);
  const WorldModelStats& stats = model_->stats();
  EXPECT_GE(stats.depth_frames, 150u);
  EXPECT_GT(stats.depth_frames_integrated, 50u);
  EXPECT_LT(stats.depth_frames_integrated, stats.depth_frames) << "the motion filter skips frames while turning slowly";
  EXPECT_EQ(stats.rejected, 0u);
  ASSERT_NE(model_->octree(), nullptr);

  const int64_t kitchen = RoomOfPlaceNear(*model_, 8.2, 1.5), corridor = RoomOfPlaceNear(*model_, 3.0, 5.0);
  ASSERT_NE(kitchen, corridor);
  // Room bounds: the kitchen's contain its interior and the counter top, not the corridor.
  auto kitchen_bounds = model_->RoomBoundsOf(kitchen);
  auto corridor_bounds = model_->RoomBoundsOf(corridor);
  ASSERT_TRUE(kitchen_bounds.ok()) << kitchen_bounds.status();
  ASSERT_TRUE(corridor_bounds.ok()) << corridor_bounds.status();
  ASSERT_TRUE(views::ValidateRoomBounds(*kitchen_bounds).ok());
  for (const auto& [wx, wy] : Points{{8.0, 2.0}, {6.5, 1.2}, {8.5, 3.5}, {7.0, 3.6}, {7.0, 0.3}, {8.5, 0.8}}) {
    const mapping::Vec2 p = ToMap(wx, wy);
    EXPECT_TRUE(kitchen_bounds->ContainsXY(p.x, p.y)) << wx << ", " << wy;
    EXPECT_FALSE(corridor_bounds->ContainsXY(p.x, p.y)) << wx << ", " << wy;
  }
  for (const auto& [wx, wy] : Points{{3.0, 5.0}, {7.5, 5.0}, {7.5, 4.5}, {10.0, 5.2}, {1.5, 4.6}}) {
    const mapping::Vec2 p = ToMap(wx, wy);
    EXPECT_FALSE(kitchen_bounds->ContainsXY(p.x, p.y)) << wx << ", " << wy;
    EXPECT_TRUE(corridor_bounds->ContainsXY(p.x, p.y)) << wx << ", " << wy;
  }
  EXPECT_EQ(model_->RoomBoundsOf(9999).status().code(), absl::StatusCode::kNotFound);

  // Room trees: the kitchen's holds the counter top (0.9 m, x 4.5-7.5, y 0-0.6) and the
  // table top (0.75 m, x 5.4-6.6, y 2.1-2.9), nothing of the corridor; the corridor's holds
  // its walls and nothing of the kitchen.
  const octomap::OcTree* kitchen_tree = model_->RoomOcTree(kitchen);
  const octomap::OcTree* corridor_tree = model_->RoomOcTree(corridor);
  ASSERT_NE(kitchen_tree, nullptr);
  ASSERT_NE(corridor_tree, nullptr);
  EXPECT_EQ(model_->RoomOcTree(kitchen), kitchen_tree) << "cached while nothing changes";
  EXPECT_EQ(model_->RoomOcTree(9999), nullptr);
  EXPECT_GT(OccupiedIn(*kitchen_tree, 6.4, -0.1, 7.6, 0.7, 0.75, 1.05), 40) << "counter top";
  EXPECT_GT(OccupiedIn(*kitchen_tree, 5.3, 2.0, 6.7, 3.0, 0.6, 0.9), 5) << "table top";
  EXPECT_EQ(OccupiedIn(*kitchen_tree, 0, 4.3, 12, 6.5, -1, 3), 0) << "no corridor cell in the kitchen";
  EXPECT_EQ(OccupiedIn(*corridor_tree, 4.1, 0, 8.9, 3.7, -1, 3), 0) << "no kitchen cell in the corridor";
  EXPECT_GT(OccupiedIn(*corridor_tree, 0, 3.8, 12, 6.3, 0.2, 2.0), 500) << "corridor walls";
  // Every cell of a room tree lies in the room's bounds and height range, and the whole
  // map holds both rooms' cells.
  for (auto it = kitchen_tree->begin_leafs(), end = kitchen_tree->end_leafs(); it != end; ++it) {
    ASSERT_TRUE(kitchen_bounds->ContainsXY(it.getX(), it.getY()) ||
                model_->room_regions().Contains(kitchen, {it.getX(), it.getY()}));
    ASSERT_GE(it.getZ(), kitchen_bounds->z_min_m - 1e-6);
    ASSERT_LE(it.getZ(), kitchen_bounds->z_max_m + 1e-6);
  }
  const KeySet kitchen_cells = OccupiedKeys(*kitchen_tree), all_cells = OccupiedKeys(*model_->octree());
  for (const auto& key : kitchen_cells) ASSERT_TRUE(all_cells.count(key)) << "a room's cells are the map's";

  // The room's grid and bounds are what CALCULATEVIEWS needs (offboard/views, paper §VI-D):
  // the object's probability lies mostly on the kitchen's furniture tops.
  auto distribution = views::SpreadObjectProbability(*kitchen_tree, *kitchen_bounds, 0.6);
  ASSERT_TRUE(distribution.ok()) << distribution.status();
  EXPECT_GT(distribution->WeightOf(views::TargetKind::kSupport), 0.8);
  const mapping::OccupancyGrid& grid = model_->mapper().grid();
  auto plan = views::PlanViews(
      *kitchen_tree, *distribution, *kitchen_bounds, {ToMap(8.2, 1.5).x, ToMap(8.2, 1.5).y, 0.0},
      [&](double x, double y) { return grid.State(grid.CellAt({x, y})) == mapping::CellState::kFree; },
      [](const views::Pose2& a, const views::Pose2& b) { return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m) / 0.4; });
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_FALSE(plan->plan.views.empty());

  // Exports: the kitchen's .bt reads back with exactly its occupied cells; room 0 is the
  // whole map.
  auto exported = model_->ExportOctoMap(kitchen);
  ASSERT_TRUE(exported.ok()) << exported.status();
  EXPECT_EQ(exported->room_id(), static_cast<uint64_t>(kitchen));
  EXPECT_DOUBLE_EQ(exported->resolution_m(), 0.1);
  EXPECT_EQ(exported->occupied_cells(), kitchen_cells.size());
  auto back = OcTreeFromBinary(exported->octomap_binary());
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(OccupiedKeys(**back), kitchen_cells);
  auto whole = model_->ExportOctoMap(0);
  ASSERT_TRUE(whole.ok());
  EXPECT_EQ(whole->occupied_cells(), all_cells.size());
  EXPECT_GT(whole->occupied_cells(), exported->occupied_cells());
  EXPECT_EQ(model_->ExportOctoMap(9999).status().code(), absl::StatusCode::kNotFound);
  auto grid_export = model_->ExportOccupancyGrid();
  ASSERT_TRUE(grid_export.ok());
  EXPECT_TRUE(ValidateOccupancyGrid(*grid_export).ok());
  EXPECT_GT(grid_export->width() * 0.05, 8.0);  // the corridor is 12 m long
}

// depth_obstacles: the kitchen's table top (0.75 m high, x 5.4-6.6, y 2.1-2.9), which the
// laser at 0.3 m sees only as legs, becomes untraversable in the costmap built with the
// model's obstacle cells; the free floor beside it does not. Off (the default): no cells.
TEST_F(WorldModelDepthTest, WithDepthObstaclesTheTableTopTheLaserMissesIsAnObstacle) {
  EXPECT_TRUE(model_->ObstacleCells().empty());
  WorldModelOptions options;
  options.depth_obstacles = true;
  Start(/*cameras=*/true, options);
  DriveTo(7.5, 5.0);
  DriveTo(7.5, 2.8);
  DriveTo(8.2, 1.5);
  const std::vector<mapping::CellIndex>& cells = model_->ObstacleCells();
  ASSERT_FALSE(cells.empty());
  const mapping::OccupancyGrid& grid = model_->mapper().grid();
  EXPECT_EQ(cells, model_->depth_map().ObstacleCells(grid, options.obstacle_min_height_m,
                                                     options.obstacle_max_height_m));
  const mapping::Costmap with = *mapping::Costmap::Build(grid, options.costmap, nullptr, cells);
  const mapping::Costmap without = *mapping::Costmap::Build(grid, options.costmap);
  // Over the table's footprint: cells the laser's costmap lets the robot into that the
  // depth camera's obstacles block (the part of the top the camera saw on the way).
  int newly_blocked = 0, blocked_without = 0, cells_in_footprint = 0;
  for (double wx = 5.45; wx <= 6.55; wx += 0.1) {
    for (double wy = 2.15; wy <= 2.85; wy += 0.1) {
      const mapping::CellIndex c = grid.CellAt(ToMap(wx, wy));
      ++cells_in_footprint;
      blocked_without += !without.Traversable(c);
      newly_blocked += without.Traversable(c) && !with.Traversable(c);
    }
  }
  EXPECT_GE(newly_blocked, 5) << "of " << cells_in_footprint << "; " << blocked_without
                                                    << " blocked by the laser's map alone";
  // Open floor between the table and the corridor stays traversable.
  EXPECT_TRUE(with.Traversable(grid.CellAt(ToMap(7.5, 3.6))));
}

TEST_F(WorldModelDepthTest, RoomOcTreesFollowTheRoomsAsTheyChange) {
  // In the corridor, facing the kitchen door: the camera sees into the kitchen, which has
  // no place, so no room, yet.
  DriveTo(7.5, 5.0);
  DriveTo(7.5, 4.6);
  const int64_t corridor = RoomOfPlaceNear(*model_, 3.0, 5.0);
  ASSERT_EQ(model_->places().rooms().size(), 1u);
  ASSERT_NE(model_->octree(), nullptr);
  const int seen_in_kitchen = OccupiedIn(*model_->octree(), 4.1, 0.0, 8.9, 3.6, -0.2, 2.0);
  EXPECT_GT(seen_in_kitchen, 200) << "kitchen floor and furniture seen through the door";
  // The door into the kitchen is a placeholder's (no place beyond it): what is seen
  // through it is in the map but in no room.
  const octomap::OcTree* corridor_before = model_->RoomOcTree(corridor);
  ASSERT_NE(corridor_before, nullptr);
  EXPECT_EQ(OccupiedIn(*corridor_before, 4.1, 0.0, 8.9, 3.6, -0.2, 2.0), 0);
  EXPECT_TRUE(model_->ExportOctoMap(corridor).ok());
  // Into the kitchen: a door is found, the place map splits, the kitchen gets a room, and
  // what was seen through the door is the kitchen's.
  DriveTo(7.5, 2.8);
  DriveTo(8.2, 1.5);
  ASSERT_EQ(model_->places().rooms().size(), 2u);
  const int64_t kitchen = RoomOfPlaceNear(*model_, 8.2, 1.5);
  const int64_t corridor_now = RoomOfPlaceNear(*model_, 3.0, 5.0);
  ASSERT_NE(kitchen, corridor_now);
  const octomap::OcTree* kitchen_tree = model_->RoomOcTree(kitchen);
  const octomap::OcTree* corridor_tree = model_->RoomOcTree(corridor_now);
  ASSERT_NE(kitchen_tree, nullptr);
  ASSERT_NE(corridor_tree, nullptr);
  EXPECT_GE(OccupiedIn(*kitchen_tree, 4.1, 0.0, 8.9, 3.6, -0.2, 2.0), seen_in_kitchen);
  EXPECT_EQ(OccupiedIn(*corridor_tree, 4.1, 0.0, 8.9, 3.6, -0.2, 2.0), 0);
}

TEST_F(WorldModelTest, MalformedDepthPointsAreRejectedAndCounted) {
  DriveTo(2.0, 5.0);
  auto frame = [&](double dt) {
    avs::v1::Telemetry t;
    avs::v1::DepthPoints* d = t.mutable_depth_points();
    *d->mutable_header()->mutable_stamp() = Stamp(Now() + dt);
    d->mutable_sensor_pose_odom()->mutable_position()->set_z(1.0);
    d->mutable_sensor_pose_odom()->mutable_orientation()->set_w(0.5);
    d->mutable_sensor_pose_odom()->mutable_orientation()->set_x(-0.5);
    d->mutable_sensor_pose_odom()->mutable_orientation()->set_y(0.5);
    d->mutable_sensor_pose_odom()->mutable_orientation()->set_z(-0.5);
    const float xyz[6] = {0.0f, 0.0f, 2.0f, 0.1f, 0.0f, std::nanf("")};
    d->set_points(std::string(reinterpret_cast<const char*>(xyz), sizeof(xyz)));
    d->set_point_count(2);
    d->set_range_max(4.0f);
    return t;
  };
  avs::v1::Telemetry t = frame(0.1);
  t.mutable_depth_points()->set_point_count(3);
  EXPECT_EQ(model_->Add(t).status().code(), absl::StatusCode::kInvalidArgument);
  t = frame(0.1);
  t.mutable_depth_points()->set_range_max(0);
  EXPECT_EQ(model_->Add(t).status().code(), absl::StatusCode::kInvalidArgument);
  t = frame(0.1);
  t.mutable_depth_points()->mutable_sensor_pose_odom()->clear_orientation();
  EXPECT_EQ(model_->Add(t).status().code(), absl::StatusCode::kInvalidArgument);
  t = frame(0.1);
  t.mutable_depth_points()->mutable_sensor_pose_odom()->mutable_position()->set_x(INFINITY);
  EXPECT_EQ(model_->Add(t).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(model_->stats().rejected, 4u);
  EXPECT_EQ(model_->stats().depth_frames, 0u);
  // A NaN point is a missing return, not a malformed frame.
  ASSERT_TRUE(model_->Add(frame(0.1)).ok());
  EXPECT_EQ(model_->stats().depth_frames, 1u);
  EXPECT_EQ(model_->depth_map().stats().points_skipped_non_finite, 1u);
  EXPECT_EQ(model_->Add(frame(0.05)).status().code(), absl::StatusCode::kOutOfRange);
  EXPECT_EQ(model_->stats().rejected, 5u);
  EXPECT_EQ(model_->stats().depth_frames, 1u);
  EXPECT_NE(model_->stats().last_error.find("not after"), std::string::npos) << model_->stats().last_error;
}

}  // namespace
}  // namespace avs::offboard::world_model

namespace avs::offboard::world_model {
namespace {

// The classifiers' shape and size evidence from the laser at each place (§VI-B): fed the same
// drive along the corridor, a model with the trained classifiers is surer that the room the
// robot started in is a corridor than one without, and its places carry the probabilities.
TEST(WorldModelEvidenceTest, PlaceClassifiersMakeTheCorridorACorridor) {
  auto drive = SimDrive::Create({});
  ASSERT_TRUE(drive.ok()) << drive.status();
  auto knowledge = knowledge::LoadKnowledge();
  ASSERT_TRUE(knowledge.ok()) << knowledge.status();
  auto classifiers = place_properties::LoadPlaceClassifiers("offboard/place_properties/models", *knowledge);
  ASSERT_TRUE(classifiers.ok()) << classifiers.status();
  auto with = WorldModel::Create({}, *knowledge, std::move(*classifiers));
  auto without = WorldModel::Create({}, *knowledge);
  ASSERT_TRUE(with.ok() && without.ok());
  for (auto [x, y] : {std::pair{5.0, 5.0}, {9.0, 5.0}, {11.0, 5.0}}) {
    (*drive)->DriveTo(x, y, [&](const avs::v1::Telemetry& t) {
      ASSERT_TRUE(with->Add(t).ok());
      ASSERT_TRUE(without->Add(t).ok());
    });
  }
  auto corridor = [&](const WorldModel& m) {
    const avs::v1::PlaceMap& map = m.place_map();
    EXPECT_GT(map.places_size(), 5);
    const uint64_t room = map.places(0).room_id();
    for (const auto& r : map.rooms()) {
      if (r.id() != room) continue;
      for (const auto& c : r.category()) {
        if (c.category() == "corridor") return c.probability();
      }
    }
    return -1.0;
  };
  const double p_with = corridor(*with), p_without = corridor(*without);
  ::testing::Test::RecordProperty("p_corridor_with_classifiers", std::to_string(p_with));
  ::testing::Test::RecordProperty("p_corridor_without", std::to_string(p_without));
  EXPECT_GT(p_with, 0.5);
  EXPECT_GT(p_with, p_without + 0.1) << "with " << p_with << ", without " << p_without;
  int classified = 0;
  for (const auto& p : with->place_map().places()) classified += p.properties().shape_size() > 0 ? 1 : 0;
  EXPECT_GT(classified, with->place_map().places_size() / 2);
  for (const auto& p : without->place_map().places()) EXPECT_EQ(p.properties().shape_size(), 0);
}


// Paper §VI-B, Fig. 3: a detected landmark object is evidence for its room's category. Two models
// get the same drive corridor → kitchen; one also gets the onboard detector's report of a coffee
// machine on the kitchen counter. Only its kitchen room becomes likely a kitchen, and the count
// goes to that room alone.
TEST(WorldModelLandmarkTest, ACoffeeMachineDetectedInTheKitchenMakesItAKitchen) {
  auto drive = SimDrive::Create({});
  ASSERT_TRUE(drive.ok()) << drive.status();
  auto knowledge = knowledge::LoadKnowledge();
  ASSERT_TRUE(knowledge.ok()) << knowledge.status();
  auto with = WorldModel::Create({}, *knowledge);
  auto without = WorldModel::Create({}, *knowledge);
  ASSERT_TRUE(with.ok() && without.ok());
  auto feed = [&](double x, double y) {
    (*drive)->DriveTo(x, y, [&](const avs::v1::Telemetry& t) {
      ASSERT_TRUE(with->Add(t).ok());
      ASSERT_TRUE(without->Add(t).ok());
    });
  };
  feed(7.5, 5.0);
  feed(7.5, 2.8);
  feed(8.2, 1.5);
  // The map frame is the odom frame at the start (1, 5) facing +x: world (8.3, 2.0) is map (7.3, -3.0).
  avs::v1::Telemetry t;
  *t.mutable_detection()->mutable_header()->mutable_stamp() = Stamp((*drive)->stamp_s());
  t.mutable_detection()->mutable_header()->set_frame_id("map");
  t.mutable_detection()->set_label("coffee_machine");
  t.mutable_detection()->set_confidence(0.9f);
  t.mutable_detection()->mutable_position()->set_x(7.3);
  t.mutable_detection()->mutable_position()->set_y(-3.0);
  t.mutable_detection()->mutable_position()->set_z(1.0);
  ASSERT_TRUE(with->Add(t).ok());
  ASSERT_TRUE(with->Add(t).ok()) << "the same object reported twice";
  feed(8.0, 2.0);  // the next refresh takes the detection in

  auto kitchen_room = [](const WorldModel& m) -> std::optional<int64_t> {
    return m.room_regions().RoomAt({7.3, -3.0});
  };
  auto p_of = [](const WorldModel& m, int64_t room, const std::string& category) {
    for (const auto& r : m.place_map().rooms()) {
      if (static_cast<int64_t>(r.id()) != room) continue;
      for (const auto& c : r.category()) {
        if (c.category() == category) return c.probability();
      }
    }
    return -1.0;
  };
  ASSERT_EQ(with->place_map().rooms_size(), 2) << with->place_map().DebugString();
  std::optional<int64_t> kitchen = kitchen_room(*with);
  ASSERT_TRUE(kitchen.has_value());
  ASSERT_EQ(kitchen_room(*without), kitchen) << "same drive, same rooms";
  int64_t corridor = 0;
  for (const auto& r : with->place_map().rooms()) {
    if (static_cast<int64_t>(r.id()) != *kitchen) corridor = static_cast<int64_t>(r.id());
  }
  EXPECT_EQ(with->Detections(*kitchen, "coffee_machine"), 1);
  EXPECT_EQ(with->Detections(corridor, "coffee_machine"), 0);
  EXPECT_EQ(without->Detections(*kitchen, "coffee_machine"), 0);

  const double p_with = p_of(*with, *kitchen, "kitchen"), p_without = p_of(*without, *kitchen, "kitchen");
  ::testing::Test::RecordProperty("p_kitchen_with_coffee_machine", std::to_string(p_with));
  ::testing::Test::RecordProperty("p_kitchen_without", std::to_string(p_without));
  EXPECT_GT(p_with, 0.5) << "with " << p_with << ", without " << p_without;
  EXPECT_GT(p_with, 2 * p_without) << "with " << p_with << ", without " << p_without;
  // The corridor did not become a kitchen.
  EXPECT_LT(p_of(*with, corridor, "kitchen"), 0.5);
}

}  // namespace
}  // namespace avs::offboard::world_model
