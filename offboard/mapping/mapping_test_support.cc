#include "offboard/mapping/mapping_test_support.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "tools/sim/world/world_file.h"

namespace avs::offboard::mapping::testing {

const sim::World& CasFloor() {
  static const sim::World* world = [] {
    absl::StatusOr<sim::World> w = sim::LoadWorld("tools/sim/worlds/cas_floor.yaml");
    if (!w.ok()) {
      std::fprintf(stderr, "cannot load cas_floor: %s\n", std::string(w.status().message()).c_str());
      std::abort();
    }
    return new sim::World(*std::move(w));
  }();
  return *world;
}

LaserScanSample FromSim(const sim::LaserScan& scan) {
  LaserScanSample s;
  s.stamp_s = scan.stamp_s;
  s.X_base_laser = FromSim(scan.mount.X_base_laser);
  s.angle_min_rad = scan.angle_min_rad;
  s.angle_increment_rad = scan.angle_increment_rad;
  s.angle_max_rad = scan.AngleRad(scan.ranges_m.empty() ? 0 : scan.ranges_m.size() - 1);
  s.range_min_m = scan.range_min_m;
  s.range_max_m = scan.range_max_m;
  s.ranges_m = scan.ranges_m;
  return s;
}

OccupancyGrid RasterizeWorld(const sim::World& world, const GridOptions& options, double z_m) {
  OccupancyGrid grid = *OccupancyGrid::Create(options);
  const double r = options.resolution_m;
  const CellIndex lo = grid.CellAt({world.bounds().min.x - 0.5, world.bounds().min.y - 0.5});
  const CellIndex hi = grid.CellAt({world.bounds().max.x + 0.5, world.bounds().max.y + 0.5});
  const sim::HeightBand band = sim::HeightBand::At(z_m);
  for (int y = lo.y; y <= hi.y; ++y) {
    for (int x = lo.x; x <= hi.x; ++x) {
      const Vec2 c = grid.CellCenter({x, y});
      const double d = world.obstacles().DistanceToNearest(ToSim(c), band, r);
      if (d < 0.5 * r * std::sqrt(2.0)) {
        (void)grid.SetProbability({x, y}, options.max_probability);
      } else if (world.RoomAt(ToSim(c)) >= 0) {
        (void)grid.SetProbability({x, y}, options.min_probability);
      }
    }
  }
  return grid;
}

bool WaypointFollower::Command(sim::DiffDriveRobot* robot) {
  const sim::DiffDriveOptions& o = robot->options();
  const Pose2 X = FromSim(robot->X_map_base());
  while (next_ < waypoints_.size() && Norm(waypoints_[next_] - X.p) < 0.05) ++next_;
  if (next_ >= waypoints_.size()) {
    robot->SetWheelVelocityCommand(0.0, 0.0);
    return false;
  }
  const Vec2 to = waypoints_[next_] - X.p;
  const double heading_error = WrapAngle(std::atan2(to.y, to.x) - X.yaw_rad);
  double v = 0.0;
  double w = std::clamp(3.0 * heading_error, -turn_rate_radps_, turn_rate_radps_);
  if (std::fabs(heading_error) < 0.15) v = std::min(speed_mps_, 1.5 * Norm(to) + 0.05);
  const double half_track = 0.5 * o.track_width_m;
  robot->SetWheelVelocityCommand((v - w * half_track) / o.wheel_radius_m, (v + w * half_track) / o.wheel_radius_m);
  return true;
}

double PolylineLength(const std::vector<Vec2>& points) {
  double length = 0.0;
  for (size_t i = 1; i < points.size(); ++i) length += Norm(points[i] - points[i - 1]);
  return length;
}

}  // namespace avs::offboard::mapping::testing
