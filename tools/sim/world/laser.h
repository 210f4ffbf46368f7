// Simulated 2-D laser range finder, Hokuyo URG-04LX-like (DESIGN.md §6): 240°
// field of view in 0.36° steps (667 rays), 0.02–5.6 m, 10 Hz, Gaussian range
// noise. A scan is cast in the horizontal plane at the laser's mount height
// (default 0.30 m): it sees walls, closed doors, solid furniture, the legs of
// desks, tables and chairs, and objects that reach down to that height.
//
// Output follows sensor_msgs/LaserScan and REP-117: ranges in the laser frame,
// ray i at angle_min_rad + i·angle_increment_rad counter-clockwise from the
// laser's x axis; +inf where nothing is within range_max_m, -inf where the
// return is closer than range_min_m. Noisy ranges are clamped to
// [range_min_m, range_max_m]. The scan is taken at one instant (no motion
// distortion over the scan period).
//
// Determinism: noise comes from a std::mt19937_64 seeded at construction; the
// same seed, world and poses give the same scans. ScanInto does not allocate
// once `out` has been sized by a first scan. Not thread-safe (owns its RNG);
// use one LaserSim per simulated robot.
#pragma once

#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "tools/sim/world/geometry2d.h"
#include "tools/sim/world/world.h"

namespace avs::sim {

// The laser's pose on the robot: X_base_laser in the plane and its height.
struct LaserMount {
  Pose2 X_base_laser{{0.13, 0.0}, 0.0};
  double z_m = 0.30;
};

struct LaserOptions {
  double fov_rad = 240.0 * std::numbers::pi / 180.0;
  double angle_increment_rad = 0.36 * std::numbers::pi / 180.0;
  double range_min_m = 0.02;
  double range_max_m = 5.6;
  double rate_hz = 10.0;
  double range_noise_stddev_m = 0.01;  // URG-04LX: ±10 mm up to 1 m
  LaserMount mount;
};

struct LaserScan {
  double stamp_s = 0.0;
  double angle_min_rad = 0.0;
  double angle_increment_rad = 0.0;
  double range_min_m = 0.0;
  double range_max_m = 0.0;
  double scan_period_s = 0.0;
  LaserMount mount;            // where the scan was taken from, on the robot
  std::vector<float> ranges_m;

  double AngleRad(size_t i) const { return angle_min_rad + static_cast<double>(i) * angle_increment_rad; }
};

class LaserSim {
 public:
  LaserSim(const LaserOptions& options, uint64_t seed);

  // A scan of `world` with the robot at X_map_base, stamped `stamp_s`.
  LaserScan Scan(const World& world, const Pose2& X_map_base, double stamp_s);
  void ScanInto(const World& world, const Pose2& X_map_base, double stamp_s, LaserScan* out);

  const LaserOptions& options() const { return options_; }
  int num_rays() const { return static_cast<int>(cos_.size()); }
  double period_s() const { return 1.0 / options_.rate_hz; }

 private:
  LaserOptions options_;
  double angle_min_rad_;
  std::vector<double> cos_, sin_;  // of each ray's angle in the laser frame
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_;
};

}  // namespace avs::sim
