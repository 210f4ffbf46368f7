// The observations mapping consumes, as plain structs mirroring the wire
// contract (protos/avs/v1/telemetry.proto LaserScan and Odometry; the service
// converts), their validation, and the conversion of a scan into points.
//
// Range semantics follow sensor_msgs/LaserScan and REP-117: ray i points at
// angle_min_rad + i·angle_increment_rad in the laser frame; +inf, or a finite
// value above range_max_m, means no return within range (free space along the
// ray, nothing occupied); -inf, or a value below range_min_m, means too close to
// measure (the ray is ignored). NaN is not a valid range: the scan is rejected.
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "offboard/mapping/geometry.h"

namespace avs::offboard::mapping {

// Wheel odometry: pose of base_link in odom at stamp_s (robot clock, seconds).
struct OdometrySample {
  double stamp_s = 0.0;
  Pose2 X_odom_base;
};

// One planar laser scan, stamped at its first ray (scans are treated as
// instantaneous: no motion de-skewing).
struct LaserScanSample {
  double stamp_s = 0.0;
  Pose2 X_base_laser;  // where the laser sits on the robot
  double angle_min_rad = 0.0;
  double angle_max_rad = 0.0;  // angle of the last ray
  double angle_increment_rad = 0.0;
  double range_min_m = 0.0;
  double range_max_m = 0.0;
  std::vector<float> ranges_m;
};

// A scan with more rays than this is rejected outright.
inline constexpr int kMaxScanRays = 100000;

// OK, or InvalidArgument saying what is wrong: non-finite stamp, pose or
// parameters; NaN ranges; a non-positive or inverted range interval; a zero
// angle increment or a field of view beyond a full turn; a ray count that does
// not match the angles (within one ray), or that differs from `expected_rays`
// when that is positive.
absl::Status ValidateScan(const LaserScanSample& scan, int expected_rays = 0);

// A scan's rays as points in the base frame.
struct ScanPoints {
  // Ends of the rays with a return.
  std::vector<Vec2> hits_base;
  // Ends of the rays without one, at min(no_return_clear_m, range_max_m) from the laser.
  std::vector<Vec2> no_return_base;
};

// Classifies every ray of a valid scan (see the header comment).
ScanPoints ScanToPoints(const LaserScanSample& scan, double no_return_clear_m);

}  // namespace avs::offboard::mapping
