// The oracle baseline: its ground-truth costmap (walls, table tops and the
// robot's radius), the views it accepts (in range, clear, facing a face, not
// through walls), the path to the nearest one (no longer than any other view's,
// never shorter than the straight line), and a whole oracle search in
// three_rooms with the real robot and detector.
#include "tools/bench/search/oracle.h"

#include <cmath>
#include <iostream>
#include <memory>
#include <set>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tools/bench/search/trial.h"
#include "tools/sim/world/world_file.h"

namespace avs::bench {
namespace {

namespace mapping = offboard::mapping;
using ::testing::HasSubstr;

double PolylineLength(const std::vector<sim::Vec2>& path) {
  double len = 0;
  for (size_t i = 1; i < path.size(); ++i) len += std::hypot(path[i].x - path[i - 1].x, path[i].y - path[i - 1].y);
  return len;
}

class BenchOracleTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    absl::StatusOr<TrialResources> res = LoadTrialResources("firmware_config/robot.yaml");
    ASSERT_TRUE(res.ok()) << res.status();
    resources_ = new TrialResources(*std::move(res));
    absl::StatusOr<sim::World> world = sim::LoadWorld("tools/sim/worlds/three_rooms.yaml");
    ASSERT_TRUE(world.ok()) << world.status();
    base_ = new std::shared_ptr<const sim::World>(std::make_shared<const sim::World>(*std::move(world)));
    absl::StatusOr<sim::World> with = sim::WithObjects(**base_, {BoxOnKitchenTable()});
    ASSERT_TRUE(with.ok()) << with.status();
    world_ = new sim::World(*std::move(with));
    absl::StatusOr<mapping::Costmap> costmap = GroundTruthCostmap(*world_, resources_->oracle);
    ASSERT_TRUE(costmap.ok()) << costmap.status();
    costmap_ = new mapping::Costmap(*std::move(costmap));
  }
  static void TearDownTestSuite() {
    delete costmap_;
    delete world_;
    delete base_;
    delete resources_;
  }

  static sim::ObjectSpec BoxOnKitchenTable() {
    sim::ObjectSpec box;
    box.id = "target";
    box.label = sim::ObjectLabel::kCerealBox;
    box.on = "k_table";
    box.offset = {0.1, 0.05};
    box.yaw_rad = 0.3;
    return box;
  }
  static int Target() { return world_->FindObject("target"); }
  static bool Lethal(sim::Vec2 p) { return !costmap_->Traversable(costmap_->CellAt({p.x, p.y})); }

  static TrialResources* resources_;
  static std::shared_ptr<const sim::World>* base_;
  static sim::World* world_;
  static mapping::Costmap* costmap_;
};

TrialResources* BenchOracleTest::resources_ = nullptr;
std::shared_ptr<const sim::World>* BenchOracleTest::base_ = nullptr;
sim::World* BenchOracleTest::world_ = nullptr;
mapping::Costmap* BenchOracleTest::costmap_ = nullptr;

TEST_F(BenchOracleTest, GroundTruthCostmapHasWallsTableTopsAndTheRobotsRadius) {
  EXPECT_FALSE(Lethal({1.0, 5.0}));   // the corridor's middle, where the robot starts
  EXPECT_TRUE(Lethal({1.0, 4.0}));    // the corridor's south wall
  EXPECT_TRUE(Lethal({1.0, 4.2}));    // closer to it than the robot's radius (0.25 m)
  EXPECT_FALSE(Lethal({1.0, 4.35}));  // farther
  EXPECT_FALSE(Lethal({7.5, 4.0}));   // the kitchen door's middle is passable
  EXPECT_TRUE(Lethal({6.0, 2.5}));    // under the kitchen table's top (the laser sees only its legs)
  EXPECT_TRUE(Lethal({20.0, 5.0}));   // outside every room
  OracleOptions bad = resources_->oracle;
  bad.grid_resolution_m = 0;
  EXPECT_THAT(std::string(GroundTruthCostmap(*world_, bad).status().message()), HasSubstr("grid_resolution_m"));
}

TEST_F(BenchOracleTest, ViewsSeeAFaceOfTheTargetFromWithinRangeAndWithClearance) {
  const std::vector<OracleView> views =
      ViewsOfTarget(*world_, Target(), resources_->robot.cameras, *costmap_, resources_->oracle);
  ASSERT_GT(views.size(), 20u);
  const sim::Object& box = world_->objects()[static_cast<size_t>(Target())];
  const sim::HeightBand body{0.0, 1.5};
  std::set<ObjectFace> faces;
  for (const OracleView& v : views) {
    EXPECT_LE(v.range_m, resources_->oracle.camera.max_range_m + 1e-9);
    EXPECT_GE(world_->obstacles().DistanceToNearest(v.X_world_base.p, body, 1.0), resources_->oracle.view_clearance_m);
    EXPECT_LE(v.face_angle_rad, resources_->oracle.max_face_angle_rad);
    EXPECT_GE(v.face_area_px2, resources_->oracle.min_face_area_px2);
    EXPECT_EQ(world_->RoomAt(v.X_world_base.p), world_->FindRoom("kitchen"));
    // The camera looks at the box: the robot's heading points at it (pan 0, camera over the base).
    const double bearing = std::atan2(box.X_map_object.p.y - v.p_world_camera[1], box.X_map_object.p.x - v.p_world_camera[0]);
    EXPECT_NEAR(sim::WrapAngle(bearing - v.X_world_base.yaw_rad - v.pan_rad), 0.0, 1e-3);
    EXPECT_LT(v.tilt_rad, 0.0);  // down at a box on a table from 1.4 m
    faces.insert(v.face);
  }
  // From around the table the box shows more than one face (not the narrow sides alone).
  EXPECT_GE(faces.size(), 2u);
  EXPECT_TRUE(faces.count(ObjectFace::kFront) + faces.count(ObjectFace::kBack) > 0);
}

TEST_F(BenchOracleTest, NoViewThroughAWall) {
  // Two rooms with a closed door; a box on a table against their shared wall is
  // within 2 m of much of the other room, which must not count.
  sim::WorldSpec spec;
  spec.name = "two_rooms";
  spec.rooms = {{"a", sim::RoomCategory::kKitchen, {{0, 0}, {4, 0}, {4, 3}, {0, 3}}, {}, {}, {}},
                {"b", sim::RoomCategory::kOffice, {{0, 3}, {4, 3}, {4, 6}, {0, 6}}, {}, {}, {}}};
  spec.doors = {{"d", {"a", "b"}, {3.5, 3.0}, 0.9, false}};
  spec.furniture = {{"t", "a", sim::FurnitureType::kTable, {2.0, 2.45}, {1.0, 0.6, 0.75}, 0.0}};
  sim::ObjectSpec box = BoxOnKitchenTable();
  box.on = "t";
  box.offset = {0.0, 0.1};
  box.yaw_rad = M_PI;  // its front faces the wall (+y)
  spec.objects = {box};
  spec.robot_start = {{1.0, 1.0}, 0.0};
  absl::StatusOr<sim::World> w = sim::BuildWorld(spec);
  ASSERT_TRUE(w.ok()) << w.status();
  absl::StatusOr<mapping::Costmap> costmap = GroundTruthCostmap(*w, resources_->oracle);
  ASSERT_TRUE(costmap.ok());
  const std::vector<OracleView> views =
      ViewsOfTarget(*w, w->FindObject("target"), resources_->robot.cameras, *costmap, resources_->oracle);
  ASSERT_FALSE(views.empty());
  for (const OracleView& v : views) EXPECT_EQ(w->RoomAt(v.X_world_base.p), w->FindRoom("a")) << v.X_world_base.p.y;
  // From room a the front (towards the wall) is not visible; the back is.
  for (const OracleView& v : views) EXPECT_NE(v.face, ObjectFace::kFront);
  // With the door open, the door opening does not make the wall transparent either.
  sim::World open = *w;
  ASSERT_TRUE(open.SetDoorOpen("d", true).ok());
  for (const OracleView& v : ViewsOfTarget(open, open.FindObject("target"), resources_->robot.cameras, *costmap,
                                           resources_->oracle)) {
    if (open.RoomAt(v.X_world_base.p) == open.FindRoom("b")) {
      // Seen from room b only through the doorway: the sight line crosses y = 3 within the opening.
      const double t = (v.p_world_camera[1] - 3.0) / (v.p_world_camera[1] - 2.55);
      const double x = v.p_world_camera[0] + t * (2.0 - v.p_world_camera[0]);
      EXPECT_NEAR(x, 3.5, 0.45 + 0.1);
    }
  }
}

TEST_F(BenchOracleTest, NearestViewHasTheShortestPathAndNoShortcut) {
  const std::vector<OracleView> views =
      ViewsOfTarget(*world_, Target(), resources_->robot.cameras, *costmap_, resources_->oracle);
  const sim::Pose2 start = world_->robot_start();  // the corridor's west end
  absl::StatusOr<OraclePlan> plan = PlanNearestView(*costmap_, views, start, {}, resources_->oracle);
  ASSERT_TRUE(plan.ok()) << plan.status();
  const sim::Vec2 goal = plan->view.X_world_base.p;
  // Never shorter than the straight line, and through the kitchen door (x = 7.5 ± 0.45 at y = 4).
  EXPECT_GE(plan->path.length_m, std::hypot(goal.x - start.p.x, goal.y - start.p.y) - 1e-6);
  bool through_door = false;
  for (size_t i = 1; i < plan->path.waypoints.size(); ++i) {
    const mapping::Vec2 a = plan->path.waypoints[i - 1], b = plan->path.waypoints[i];
    if ((a.y - 4.0) * (b.y - 4.0) <= 0 && a.y != b.y) {
      const double x = a.x + (4.0 - a.y) / (b.y - a.y) * (b.x - a.x);
      through_door = std::abs(x - 7.5) < 0.45;
    }
  }
  EXPECT_TRUE(through_door);
  // No other view is reachable by a markedly shorter path.
  mapping::PlannerOptions po;
  po.max_speed_mps = resources_->oracle.drive_speed_mps;
  po.max_turn_rate_radps = resources_->oracle.turn_rate_radps;
  absl::StatusOr<mapping::TravelCostMap> reach = mapping::TravelCostMap::Compute(*costmap_, {start.p.x, start.p.y}, start.yaw_rad, po);
  ASSERT_TRUE(reach.ok());
  double shortest = INFINITY;
  for (const OracleView& v : views) {
    absl::StatusOr<mapping::Path> p = reach->PathTo({v.X_world_base.p.x, v.X_world_base.p.y});
    if (p.ok()) shortest = std::min(shortest, p->length_m);
  }
  EXPECT_LE(plan->path.length_m, shortest * 1.03 + 1e-9);
  EXPECT_EQ(plan->reachable_views, static_cast<int>(views.size()));  // the kitchen is open
  // Excluding it gives another view, away from it.
  absl::StatusOr<OraclePlan> next = PlanNearestView(*costmap_, views, start, {goal}, resources_->oracle);
  ASSERT_TRUE(next.ok());
  EXPECT_GE(std::hypot(next->view.X_world_base.p.x - goal.x, next->view.X_world_base.p.y - goal.y),
            resources_->oracle.retry_separation_m);
  EXPECT_GE(next->path.length_m, 0.97 * plan->path.length_m);
  // Nothing is reachable once every view was tried.
  std::vector<sim::Vec2> all;
  for (const OracleView& v : views) all.push_back(v.X_world_base.p);
  EXPECT_THAT(std::string(PlanNearestView(*costmap_, views, start, all, resources_->oracle).status().message()),
              HasSubstr("not tried yet is reachable"));
}

// The whole oracle on the quick preset's world: from the corridor's west end to
// the box on the kitchen table, with the simulated robot, its control loop and
// the ORB detector.
TEST_F(BenchOracleTest, OracleSearchFindsTheBoxAlongItsPlannedPath) {
  TrialSpec spec;
  spec.method = Method::kOracle;
  spec.world = "three_rooms";
  spec.base_world = *base_;
  spec.target = "cereal_box";
  spec.start = (*base_)->robot_start();
  spec.placement = BoxOnKitchenTable();
  spec.seed = 7;
  spec.time_limit_s = 300;
  std::vector<std::string> notes;
  const TrialResult r = RunTrial(spec, *resources_, [&](double, const sim::Pose2&, const avs::v1::SearchEvent& e) {
    if (e.has_decision()) notes.push_back(e.decision().trigger());
  });
  std::cout << TrialJsonLine(r).substr(0, 1200) << "...\n";
  for (const std::string& note : notes) std::cout << note << "\n";
  ASSERT_EQ(r.outcome, "FOUND") << r.reason;
  EXPECT_TRUE(r.correct) << r.found_error_m;
  EXPECT_GE(r.views, 1);
  EXPECT_GE(r.decisions, 1);
  ASSERT_FALSE(notes.empty());
  EXPECT_THAT(notes[0], HasSubstr("oracle: view 1"));
  EXPECT_EQ(r.collisions, 0u);
  EXPECT_EQ(r.camera_errors, 0u);
  // A lower bound of any search: at least the straight line to within the
  // detector's range of the box; and it drives (about) the path it planned — the
  // first view's path plus the short last leg of PROCESSVIEW — when the first view
  // confirms.
  const double straight = std::hypot(r.target_position[0] - spec.start.p.x, r.target_position[1] - spec.start.p.y);
  EXPECT_GE(r.trajectory_m, straight - resources_->oracle.camera.max_range_m);
  if (r.views == 1) {
    EXPECT_LT(r.trajectory_m, straight + 4.0);
  }
  // The true trajectory: from the start to near the view, sampled every ~0.1 m.
  ASSERT_GE(r.trajectory.size(), 10u);
  EXPECT_NEAR(r.trajectory.front().x, spec.start.p.x, 0.05);
  EXPECT_NEAR(r.trajectory.front().y, spec.start.p.y, 0.05);
  EXPECT_LE(PolylineLength(r.trajectory), r.trajectory_m + 1e-6);
  EXPECT_GE(PolylineLength(r.trajectory), 0.9 * r.trajectory_m);
  EXPECT_LT(std::hypot(r.trajectory.back().x - r.target_position[0], r.trajectory.back().y - r.target_position[1]),
            resources_->oracle.camera.max_range_m + 0.3);
  // Simulated time: driving at 0.4 m/s, turning and one view, far below the limit.
  EXPECT_LT(r.time_s, r.trajectory_m / 0.4 + 60);
  EXPECT_GT(r.time_s, r.trajectory_m / 0.5);
  EXPECT_THAT(TrialJsonLine(r), HasSubstr("\"method\":\"oracle\""));
  EXPECT_THAT(TrialJsonLine(r), HasSubstr("\"trajectory\":[["));
}

TEST_F(BenchOracleTest, BadInputsFailClearly) {
  OracleOptions bad = resources_->oracle;
  bad.max_views = 0;
  EXPECT_THAT(std::string(ValidateOracleOptions(bad).message()), HasSubstr("max_views"));
  EXPECT_TRUE(ViewsOfTarget(*world_, 999, resources_->robot.cameras, *costmap_, resources_->oracle).empty());
  EXPECT_FALSE(PlanNearestView(*costmap_, {}, world_->robot_start(), {}, resources_->oracle).ok());
  OracleTask task;
  const OracleOutcome out = RunOracle(task, nullptr, resources_->oracle, nullptr, nullptr);
  EXPECT_EQ(out.outcome, "FAILED");
  EXPECT_THAT(out.reason, HasSubstr("needs the world"));
  EXPECT_EQ(ParseMethod("oracle"), Method::kOracle);
  EXPECT_EQ(MethodNames(), "informed, uninformed, frontier, oracle");
}

}  // namespace
}  // namespace avs::bench
