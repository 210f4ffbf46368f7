// The mapper on the simulated robot: > 100 m through cas_floor with the
// simulator's default odometry noise and laser, comparing the corrected pose
// and raw odometry against ground truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "offboard/mapping/costmap.h"
#include "offboard/mapping/mapper.h"
#include "offboard/mapping/mapping_test_support.h"
#include "offboard/mapping/path_planner.h"

namespace avs::offboard::mapping {
namespace {

using testing::CasFloor;
using testing::FromSim;
using testing::ToSim;

// A loop from the west end of the corridor east to the kitchen and back west,
// into eleven rooms (doorways are 0.9 m; the robot is 0.5 m across), planned
// from cas_floor.yaml's geometry and checked for clearance below.
std::vector<Vec2> CasFloorRoute() {
  return {
      {5.3, 6.0},  {5.3, 8.2},  {5.6, 10.1},  {5.3, 8.2},   {5.3, 6.0},   // office_02
      {9.8, 6.0},  {9.8, 3.8},  {10.2, 1.9},  {9.8, 3.8},   {9.8, 6.0},   // office_09
      {14.3, 6.0}, {14.3, 4.3}, {18.7, 4.3},  {18.7, 6.0},                // meeting room, through
      {23.3, 6.0}, {23.3, 8.2}, {23.5, 10.1}, {23.3, 8.2},  {23.3, 6.0},  // office_06
      {27.8, 6.0}, {27.8, 8.2}, {28.3, 10.6}, {31.3, 10.7}, {31.3, 7.7},
      {27.8, 7.7}, {27.8, 6.0},                                           // kitchen, around the table
      {32.0, 6.0},                                                        // corridor's east end
      {29.3, 6.0}, {29.3, 3.8}, {30.7, 2.5},  {29.3, 3.8},  {29.3, 6.0},  // office_12
      {20.3, 6.0}, {20.3, 3.8}, {21.7, 2.4},  {20.3, 3.8},  {20.3, 6.0},  // office_10
      {14.3, 6.0}, {14.3, 8.2}, {14.6, 10.1}, {14.3, 8.2},  {14.3, 6.0},  // office_04
      {5.3, 6.0},  {5.3, 3.8},  {6.6, 2.2},   {5.3, 3.8},   {5.3, 6.0},   // office_08
      {0.8, 6.0},  {0.8, 8.2},  {1.8, 9.8},   {0.8, 8.2},   {0.8, 6.0},   // office_01
      {2.5, 6.0},
  };
}

TEST(MapperSimTest, RouteIsClearOfObstacles) {
  const sim::World& world = CasFloor();
  std::vector<Vec2> route = CasFloorRoute();
  route.insert(route.begin(), FromSim(world.robot_start().p));
  for (size_t i = 1; i < route.size(); ++i) {
    EXPECT_FALSE(world.obstacles().CapsuleCollision(ToSim(route[i - 1]), ToSim(route[i]), 0.25 + 0.1, {0.0, 1.5}))
        << "leg " << i << " " << ToString(route[i - 1]) << " -> " << ToString(route[i]);
  }
  EXPECT_GT(testing::PolylineLength(route), 110.0);
}

struct RunResult {
  double distance_m = 0.0;
  double max_error_m = 0.0;
  double max_heading_error_rad = 0.0;
  double max_odometry_error_m = 0.0;
  double min_score = 1.0;
  double final_odometry_error_m = 0.0;
  int collisions = 0;
  int scans = 0;
  bool finished = false;
  MapperStats stats;
  std::optional<OccupancyGrid> map;
};

RunResult DriveAndMap(uint64_t seed) {
  const sim::World& world = CasFloor();
  const sim::Pose2 start = world.robot_start();
  sim::DiffDriveRobot robot(sim::DiffDriveOptions{}, start, seed);  // default odometry noise
  sim::LaserSim laser(sim::LaserOptions{}, seed + 1);
  MapperOptions options;
  // The map frame is the world frame: odom starts at the robot's start pose.
  options.initial_X_map_odom = FromSim(start);
  Mapper mapper = *Mapper::Create(options);
  testing::WaypointFollower follower(CasFloorRoute(), 0.5, 1.0);

  RunResult r;
  constexpr double kDt = 0.01;
  const int steps_per_scan = static_cast<int>(std::lround(laser.period_s() / kDt));
  const Pose2 X_world_odom = FromSim(start);
  double t = 0.0;
  constexpr int kMaxSteps = 100'000;  // 1000 s of simulated time
  for (int step = 0; step < kMaxSteps; ++step) {
    if (!follower.Command(&robot)) {
      r.finished = true;
      break;
    }
    robot.Step(world, kDt);
    t += kDt;
    EXPECT_TRUE(mapper.AddOdometry({t, FromSim(robot.X_odom_base())}).ok());
    const Pose2 truth = FromSim(robot.X_map_base());
    const double odometry_error = Norm((X_world_odom * FromSim(robot.X_odom_base())).p - truth.p);
    r.max_odometry_error_m = std::max(r.max_odometry_error_m, odometry_error);
    r.final_odometry_error_m = odometry_error;
    if (step % steps_per_scan != 0) continue;
    absl::StatusOr<ScanUpdate> update = mapper.AddScan(FromSim(laser.Scan(world, robot.X_map_base(), t)));
    EXPECT_TRUE(update.ok()) << update.status();
    if (!update.ok()) continue;
    ++r.scans;
    if (update->match.outcome == MatchOutcome::kMatched) r.min_score = std::min(r.min_score, update->match.score);
    r.max_error_m = std::max(r.max_error_m, Norm(update->X_map_base.p - truth.p));
    r.max_heading_error_rad =
        std::max(r.max_heading_error_rad, std::fabs(WrapAngle(update->X_map_base.yaw_rad - truth.yaw_rad)));
  }
  r.distance_m = robot.distance_travelled_m();
  r.collisions = robot.collision_count();
  r.stats = mapper.stats();
  r.map = mapper.grid();
  return r;
}

// The seeds of the robot's odometry noise and the laser's range noise: 7 by
// default; AVS_MAPPING_SEEDS="1,2,3" runs (and checks) others too.
std::vector<uint64_t> Seeds() {
  std::vector<uint64_t> seeds;
  const char* env = std::getenv("AVS_MAPPING_SEEDS");
  for (const absl::string_view s : absl::StrSplit(env != nullptr ? env : "7", ',', absl::SkipEmpty())) {
    uint64_t seed = 0;
    if (absl::SimpleAtoi(s, &seed)) seeds.push_back(seed);
  }
  return seeds;
}

TEST(MapperSimTest, CorrectedPoseStaysWithinFifteenCentimetresOverAHundredMetres) {
  for (const uint64_t seed : Seeds()) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const RunResult r = DriveAndMap(seed);
    std::printf(
        "seed %llu: distance %.1f m, %d scans: corrected pose max error %.3f m, max heading error %.2f deg; odometry "
        "max error %.3f m (final %.3f m); matches accepted %llu (lowest score %.3f), low score %llu, no overlap %llu\n",
        static_cast<unsigned long long>(seed), r.distance_m, r.scans, r.max_error_m,
        r.max_heading_error_rad * 180.0 / M_PI, r.max_odometry_error_m, r.final_odometry_error_m,
        static_cast<unsigned long long>(r.stats.matches_accepted), r.min_score,
        static_cast<unsigned long long>(r.stats.matches_rejected_low_score),
        static_cast<unsigned long long>(r.stats.matches_skipped_no_overlap));
    ASSERT_TRUE(r.finished);
    EXPECT_EQ(r.collisions, 0);
    EXPECT_GT(r.distance_m, 100.0);
    EXPECT_LT(r.max_error_m, 0.15);
    // Without the correction the pose would be far off: the test would notice.
    EXPECT_GT(r.max_odometry_error_m, 3 * 0.15);
    EXPECT_LT(r.max_heading_error_rad, 1.5 * M_PI / 180);
    EXPECT_GT(r.stats.matches_accepted, r.stats.scans_processed * 9 / 10);

    // The map it built is good enough to plan on: from the corridor's west end
    // into the kitchen, clear of the real walls and furniture.
    ASSERT_TRUE(r.map.has_value());
    const Costmap costmap = *Costmap::Build(*r.map, CostmapOptions{});
    const absl::StatusOr<Path> path = PlanPath(costmap, {2.5, 6.0}, 0.0, {31.3, 10.7}, PlannerOptions{});
    ASSERT_TRUE(path.ok()) << path.status();
    for (size_t i = 1; i < path->waypoints.size(); ++i) {
      EXPECT_FALSE(CasFloor().obstacles().CapsuleCollision(ToSim(path->waypoints[i - 1]), ToSim(path->waypoints[i]),
                                                           0.25 - 0.1, {0.0, 1.5}))
          << "leg " << i;
    }
  }
}

}  // namespace
}  // namespace avs::offboard::mapping
