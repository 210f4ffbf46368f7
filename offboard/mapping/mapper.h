// One robot's 2-D mapping session (DESIGN.md §3 step 2): consumes timestamped
// odometry and laser scans, corrects the odometry pose by scan-to-map matching
// (scan_matcher.h), integrates accepted scans into the occupancy grid
// (occupancy_grid.h) and publishes map→odom (REP-105: X_map_odom, the pose of
// odom in map, such that X_map_base = X_map_odom · X_odom_base).
//
// Per scan: the odometry pose at the scan stamp is interpolated from the
// buffered odometry; the prediction X_map_odom · X_odom_base (the last corrected
// pose moved by the odometry delta) seeds the matcher; a match moves X_map_odom
// so that the corrected pose becomes X_map_base; the scan is then inserted at
// the corrected pose, subject to the motion filter. A rejected match (low
// score) leaves X_map_odom alone and inserts nothing, so a bad pose never
// corrupts the map. A scan that does not overlap the map yet (the first scan,
// or a robot in unexplored space) is inserted at the prediction.
//
// The matcher's prior is that of an extended Kalman filter on X_map_base with
// scan matching as the measurement (Thrun, Burgard & Fox, "Probabilistic
// Robotics", §3.3, §7.4): the covariance after the last scan is propagated
// through the odometry increment and grown by the odometry noise over it
// (OdometryUncertainty); its inverse, in units of match_residual_stddev_m²,
// weighs the prediction against the scan, and the scan's Gauss–Newton Hessian
// updates it. Where the scan pins a direction down the prior hardly matters;
// where it cannot (along a corridor) the prior holds the pose, but loosens as
// odometry error would accumulate, so weak evidence (a door jamb) still corrects
// it over a few scans. match_residual_stddev_m (5 cm) is deliberately larger
// than the laser's noise: scan points are not independent measurements of the
// pose (map errors are shared between neighbouring points), and counting them
// as such would make the filter overconfident and stiff.
//
// Inputs are validated: non-finite values, malformed scans (ray counts that do
// not match the angles, or differ from the first accepted scan's), stamps that
// do not increase, and scans without odometry at their stamp are rejected with a
// Status and counted in stats(); nothing else changes. Never aborts on input.
//
// Pure: time is the stamps; no clock, no threads, no I/O. Not thread-safe.
#pragma once

#include <cstdint>
#include <deque>
#include <numbers>
#include <optional>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "offboard/mapping/geometry.h"
#include "offboard/mapping/laser_scan.h"
#include "offboard/mapping/occupancy_grid.h"
#include "offboard/mapping/scan_matcher.h"

namespace avs::offboard::mapping {

// How uncertain wheel odometry is, for the matcher's prior (see the header).
// Defaults match the simulator's robot (tools/sim/world/diff_drive.h).
struct OdometryUncertainty {
  // Random walk: 1σ error accumulated over one metre of travel.
  double distance_stddev_m_per_sqrt_m = 0.02;
  double heading_stddev_rad_per_sqrt_m = 1.0 * std::numbers::pi / 180.0;
  // Added per scan whatever the motion (timing, vibration, unmodelled slip).
  double min_stddev_m = 0.002;
  double min_stddev_rad = 0.002;
};

struct MapperOptions {
  GridOptions grid;
  ScanMatcherOptions matcher;
  // The matcher's prior: odometry uncertainty, the assumed standard deviation
  // of one scan point's residual (larger: trust scans less against
  // odometry), and the uncertainty of initial_X_map_odom.
  OdometryUncertainty odometry;
  double match_residual_stddev_m = 0.05;
  double initial_stddev_m = 0.02;
  double initial_stddev_rad = 0.01;
  // map→odom before the first correction (e.g. the robot's start pose in a
  // known map; identity makes the map frame the odom frame).
  Pose2 initial_X_map_odom;
  // Rays without a return clear free space this far (and never beyond range_max).
  double no_return_clear_m = 4.0;
  // Odometry kept for interpolation at scan stamps.
  double odometry_history_s = 10.0;
  // A scan newer than the newest odometry by at most this uses the newest pose.
  double max_odometry_lag_s = 0.25;
  // false: localisation only (the map, e.g. a loaded one, is never changed).
  bool update_map = true;
  // Motion filter: a matched scan is inserted only once the robot has moved
  // this far or turned this much since the last inserted scan (every scan when
  // both are 0). Fewer insertions mean fewer chances for small matching errors
  // to be written into the map and picked up by the next match (the drift of
  // incremental scan-to-map matching grows with the number of insertions, not
  // of scans); Cartographer's motion filter does the same.
  double insert_min_travel_m = 0.4;
  double insert_min_turn_rad = 10.0 * std::numbers::pi / 180.0;
};

absl::Status ValidateMapperOptions(const MapperOptions& options);

// Counters of everything the mapper accepted or refused.
struct MapperStats {
  uint64_t odometry_accepted = 0;
  uint64_t odometry_rejected_invalid = 0;       // non-finite stamp or pose
  uint64_t odometry_rejected_out_of_order = 0;  // stamp not after the previous one
  uint64_t scans_processed = 0;
  uint64_t scans_rejected_invalid = 0;  // ValidateScan failed
  uint64_t scans_rejected_out_of_order = 0;
  uint64_t scans_rejected_no_odometry = 0;  // no odometry at the scan stamp
  uint64_t scans_rejected_map_extent = 0;   // insertion would exceed max_extent_m
  uint64_t matches_accepted = 0;
  uint64_t matches_rejected_low_score = 0;
  uint64_t matches_skipped_no_overlap = 0;
  uint64_t scans_inserted = 0;
  uint64_t scans_not_inserted_motion_filter = 0;  // matched, but the robot had barely moved
};

// The transform to publish: pose of odom in map, as of the scan at stamp_s.
struct MapToOdom {
  double stamp_s = 0.0;
  Pose2 X_map_odom;
};

struct ScanUpdate {
  double stamp_s = 0.0;
  Pose2 X_odom_base;           // odometry at the scan stamp
  Pose2 X_map_base_predicted;  // before correction
  Pose2 X_map_base;            // after correction (= predicted unless matched)
  // Covariance of X_map_base (x m, y m, yaw rad; map frame, row-major).
  Matrix3 covariance{};
  MapToOdom map_to_odom;  // after this scan
  MatchResult match;
  bool inserted = false;
};

// Inserts a scan taken at X_map_base into `grid` (rays from the laser at
// p_base_laser, points from ScanToPoints). Errors as OccupancyGrid::InsertRays.
absl::Status InsertScan(const Pose2& X_map_base, Vec2 p_base_laser, const ScanPoints& points, OccupancyGrid* grid);

class Mapper {
 public:
  // An empty map.
  static absl::StatusOr<Mapper> Create(const MapperOptions& options);
  // Starts from an existing map (the "known map" condition); its resolution
  // overrides options.grid.resolution_m.
  static absl::StatusOr<Mapper> Create(const MapperOptions& options, OccupancyGrid map);

  // Stamps must increase strictly.
  absl::Status AddOdometry(const OdometrySample& odometry);
  // Stamps must increase strictly. Errors: InvalidArgument (malformed scan),
  // OutOfRange (stamp not after the previous scan, or older than the buffered
  // odometry), FailedPrecondition (no odometry near the stamp), and OutOfRange
  // from the grid when the map would exceed its extent (the pose correction of
  // that scan is kept).
  absl::StatusOr<ScanUpdate> AddScan(const LaserScanSample& scan);

  const MapToOdom& map_to_odom() const { return map_to_odom_; }
  // X_map_odom · newest odometry; nullopt before any odometry.
  std::optional<Pose2> LatestX_map_base() const;
  const OccupancyGrid& grid() const { return grid_; }
  const MapperStats& stats() const { return stats_; }
  const MapperOptions& options() const { return options_; }

 private:
  Mapper(const MapperOptions& options, OccupancyGrid grid, ScanMatcher matcher);
  absl::StatusOr<Pose2> OdometryAt(double stamp_s) const;

  MapperOptions options_;
  OccupancyGrid grid_;
  ScanMatcher matcher_;
  std::deque<OdometrySample> odometry_;
  std::optional<double> last_scan_stamp_s_;
  int expected_rays_ = 0;  // latched from the first accepted scan
  MapToOdom map_to_odom_;
  std::optional<Pose2> last_inserted_X_map_base_;
  // The filter's state: odometry at the last processed scan and the
  // covariance of X_map_base then.
  std::optional<Pose2> last_X_odom_base_;
  Matrix3 covariance_{};
  MapperStats stats_;
};

}  // namespace avs::offboard::mapping
