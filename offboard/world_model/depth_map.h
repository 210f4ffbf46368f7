// The server's 3-D occupancy map from the robot's depth points (paper §VI-D: a 3-D
// grid of 10 cm cells per room; DESIGN.md §3 step 2; issue 5 item 4).
//
// Design: ONE OcTree for the whole floor, in the map frame, into which every depth
// frame is integrated (views::InsertDepthScan: each beam clears the cells it passes
// and marks its end cell occupied, beams clipped at the frame's range_max). A room's
// OcTree is cropped from it on demand (CropRoom), by the room's region on the grid
// (room_regions.h) and a height range. Why not one tree per room filled as frames
// arrive: a frame's beams cross rooms (through doors, into space that belongs to no
// room yet), and rooms merge, split and grow as doors and places are found, so
// per-room trees would need every frame kept and re-sorted on each such change.
// With one tree, free-space updates are right across room borders, points no
// room holds yet are simply in the tree until a room's region covers them, and a
// room change costs nothing but the next crop. Memory is bounded by the mapped
// volume (no scans are retained): about 10^5 leaves for a 33 m × 12 m floor.
//
// Input (avs.v1.DepthPoints, telemetry.proto): points packed little-endian float32
// x, y, z in camera_optical (z forward, x right, y down), sensor_pose_odom the pose
// of camera_optical in odom at the stamp, range_max the sensor's range. A frame is
// placed in the map with the mapper's current map→odom correction (the one laser
// scans get): X_map_optical = X_map_odom · X_odom_optical, X_map_odom lifted to 3-D
// as a rotation about z. Non-finite points are skipped and counted (sensors report
// "no return" that way).
//
// Motion filter: a frame taken within min_travel_m and min_turn_rad of the last
// integrated one, less than max_interval_s after it, adds nothing new (the camera
// is fixed on the base) and is accepted but not integrated — a robot standing
// still while it processes a view costs nothing.
//
// Pure: no clock, no threads. Not thread-safe.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "avs/v1/telemetry.pb.h"
#include "octomap/OcTree.h"
#include "offboard/mapping/geometry.h"
#include "offboard/mapping/occupancy_grid.h"
#include "offboard/views/room_octree.h"
#include "offboard/world_model/room_regions.h"

namespace avs::offboard::world_model {

struct DepthMapOptions {
  views::OcTreeOptions octree;  // 10 cm cells, beams up to 4 m (and never beyond a frame's range_max)
  uint32_t max_points = 200000;  // larger frames are rejected (the simulator sends <= 4800)
  // |‖q‖ − 1| beyond this rejects a frame's orientation; within it q is normalised.
  double quaternion_tolerance = 1e-3;
  // Motion filter (see the header).
  double min_travel_m = 0.05;
  double min_turn_rad = 0.05;
  double max_interval_s = 2.0;
};
absl::Status ValidateDepthMapOptions(const DepthMapOptions& options);

// Gives `tree` the options' sensor model: hit and miss probabilities, clamping bounds,
// occupancy threshold (not the resolution).
void ApplySensorModel(const views::OcTreeOptions& options, octomap::OcTree* tree);

struct DepthMapStats {
  uint64_t frames = 0;              // accepted
  uint64_t frames_integrated = 0;   // passed the motion filter
  uint64_t points_inserted = 0;
  uint64_t points_skipped_non_finite = 0;
};

// What Add did with one frame.
enum class DepthFrameOutcome { kIntegrated, kSkippedNoMotion };

class DepthMap {
 public:
  static absl::StatusOr<DepthMap> Create(const DepthMapOptions& options);
  // Starts from an existing map (the "known map" condition; known_map.h): `tree` in
  // the map frame, at options.octree's resolution (InvalidArgument otherwise); its
  // sensor model and clamping become the options'. An empty tree or nullptr starts
  // an empty map. New frames are integrated into it as into one built here.
  static absl::StatusOr<DepthMap> Create(const DepthMapOptions& options, std::unique_ptr<octomap::OcTree> tree);

  // Integrates one frame, placed with X_map_odom. Errors (nothing changes):
  // InvalidArgument for a malformed frame (byte count not 12 × point_count, too many
  // points, non-finite or non-unit orientation, range_max not > 0, a non-finite
  // X_map_odom); OutOfRange for a stamp not after the previous frame's.
  absl::StatusOr<DepthFrameOutcome> Add(const avs::v1::DepthPoints& frame, const mapping::Pose2& X_map_odom);

  // The whole map; nullptr before the first integrated frame.
  const octomap::OcTree* tree() const { return tree_.get(); }
  // Changes with every integrated frame.
  uint64_t revision() const { return revision_; }
  // Robot time of the newest accepted frame (nullopt before any).
  std::optional<double> last_stamp_s() const { return last_stamp_s_; }
  const DepthMapStats& stats() const { return stats_; }
  const DepthMapOptions& options() const { return options_; }

  // A new tree holding the cells of the map whose centres lie in room `room_id`'s
  // region (RoomRegions::RoomAt) and in [z_min_m, z_max_m], with their log-odds
  // (same resolution and sensor model). nullptr if the map or the room's region is
  // empty or no mapped cell lies in it.
  std::unique_ptr<octomap::OcTree> CropRoom(const RoomRegions& regions, int64_t room_id, double z_min_m,
                                            double z_max_m) const;

  // The cells of `grid`'s lattice under occupied cells of the map whose centres lie in
  // [z_min_m, z_max_m]: obstacles a body of that height meets, among them what a laser in
  // one plane does not see (table tops, chair seats). A cell of the map covers the grid
  // cells whose centres lie in its footprint. Ascending (y, then x), once each; empty
  // before the first frame or for an empty height range.
  std::vector<mapping::CellIndex> ObstacleCells(const mapping::OccupancyGrid& grid, double z_min_m,
                                                double z_max_m) const;
  // The same cells, kept up to date across calls: the map is read again only where frames
  // were integrated since the previous call (the box their beams span), or everywhere when
  // the heights or the grid's lattice differ from the previous call's. The reference
  // stays valid until the next call.
  const std::vector<mapping::CellIndex>& TrackedObstacleCells(const mapping::OccupancyGrid& grid, double z_min_m,
                                                              double z_max_m);

 private:
  explicit DepthMap(const DepthMapOptions& options) : options_(options) {}
  std::unique_ptr<octomap::OcTree> NewTree() const;

  DepthMapOptions options_;
  std::unique_ptr<octomap::OcTree> tree_;
  uint64_t revision_ = 0;
  std::optional<double> last_stamp_s_;
  // Pose of the last integrated frame, for the motion filter.
  std::optional<octomath::Pose6D> last_integrated_pose_;
  double last_integrated_s_ = 0.0;
  DepthMapStats stats_;

  // The map's (x, y) keys of columns holding an occupied cell in [z_min_m, z_max_m], in the
  // key box [lo, hi] (x, y only), ascending by (y, x).
  using Column = std::pair<int, int>;  // (ky, kx)
  // The key box (x, y) of the whole map; false while it is empty.
  bool WholeMapKeys(octomap::OcTreeKey* lo, octomap::OcTreeKey* hi) const;
  std::vector<Column> ObstacleColumns(octomap::OcTreeKey lo, octomap::OcTreeKey hi, double z_min_m,
                                      double z_max_m) const;
  std::vector<mapping::CellIndex> ColumnCells(const mapping::OccupancyGrid& grid,
                                              const std::vector<Column>& columns) const;
  // TrackedObstacleCells' state: the columns, the box (metric x, y) where frames were
  // integrated since (kept only once tracking is valid: until then the next call reads
  // the whole map), and what the cells were computed for.
  std::vector<Column> tracked_columns_;
  std::vector<mapping::CellIndex> tracked_cells_;
  bool tracked_valid_ = false;
  double tracked_z_min_m_ = 0, tracked_z_max_m_ = 0, tracked_grid_res_m_ = 0;
  mapping::Vec2 tracked_grid_origin_m_;
  std::optional<std::pair<mapping::Vec2, mapping::Vec2>> changed_box_;
};

// The packed points of a frame (12 × point_count little-endian float32 bytes) as
// floats, whatever the host's byte order. InvalidArgument if the sizes disagree.
absl::StatusOr<std::vector<float>> UnpackDepthPoints(const avs::v1::DepthPoints& frame);

}  // namespace avs::offboard::world_model
