// Test and benchmark helpers for avs::mapping (compiled into those programs
// only): the shipped cas_floor world, conversions from the simulator's types, a
// ground-truth occupancy grid rasterised from world geometry, and a waypoint
// follower that drives the simulated robot.
#pragma once

#include <vector>

#include "offboard/mapping/geometry.h"
#include "offboard/mapping/laser_scan.h"
#include "offboard/mapping/occupancy_grid.h"
#include "tools/sim/world/diff_drive.h"
#include "tools/sim/world/laser.h"
#include "tools/sim/world/world.h"

namespace avs::offboard::mapping::testing {

// tools/sim/worlds/cas_floor.yaml, loaded once (tests run from the repo root);
// aborts with the loader's message if it cannot be loaded.
const sim::World& CasFloor();

inline Vec2 FromSim(sim::Vec2 p) { return {p.x, p.y}; }
inline Pose2 FromSim(const sim::Pose2& X) { return {FromSim(X.p), X.yaw_rad}; }
inline sim::Vec2 ToSim(Vec2 p) { return {p.x, p.y}; }
LaserScanSample FromSim(const sim::LaserScan& scan);

// The world as a grid: cells within half a diagonal of an obstacle at height
// z_m occupied, other cells inside a room free, the rest unknown.
OccupancyGrid RasterizeWorld(const sim::World& world, const GridOptions& options, double z_m = 0.30);

// Drives a DiffDriveRobot through waypoints using its true pose (the test
// harness's job, not the robot's): turn on the spot towards the next waypoint,
// then drive with proportional heading correction.
class WaypointFollower {
 public:
  WaypointFollower(std::vector<Vec2> waypoints, double speed_mps, double turn_rate_radps)
      : waypoints_(std::move(waypoints)), speed_mps_(speed_mps), turn_rate_radps_(turn_rate_radps) {}
  // Sets the robot's wheel command for this step; false once the last waypoint is reached.
  bool Command(sim::DiffDriveRobot* robot);
  size_t next_waypoint() const { return next_; }

 private:
  std::vector<Vec2> waypoints_;
  double speed_mps_;
  double turn_rate_radps_;
  size_t next_ = 0;
};

// Sum of the leg lengths of a polyline.
double PolylineLength(const std::vector<Vec2>& points);

}  // namespace avs::offboard::mapping::testing
