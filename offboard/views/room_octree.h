// Building a room's 3-D occupancy map (paper §VI-D: a 3-D grid of 10 cm cells per room;
// DESIGN.md §3 step 2) from depth points with OctoMap. Each scan is integrated with
// octomap::OcTree::insertPointCloud, which marks the cells along every beam free and the end
// cell occupied (occupied wins over free within one scan), so the map knows free space above
// tables as well as the surfaces themselves; cells no beam reached stay unknown.
//
// Depth sensors report "no return" as NaN or infinite coordinates: such points are skipped and
// counted. A non-finite sensor origin is an error. Pure: no threads of our own, no clock.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "octomap/OcTree.h"
#include "octomap/octomap.h"

namespace avs::offboard::views {

// One depth image as points in the map frame, with the sensor's optical centre.
struct DepthScan {
  octomap::point3d sensor_origin_m;
  octomap::Pointcloud points_m;
};

struct OcTreeOptions {
  double resolution_m = 0.1;  // the paper's 10 cm cells
  double max_range_m = 4.0;   // beams are integrated up to this length (Kinect-like 0.5-4 m)
  // Sensor model of OctoMap (probabilities of a hit / a miss and clamping).
  double prob_hit = 0.7;
  double prob_miss = 0.4;
  double clamping_min = 0.12;
  double clamping_max = 0.97;
  double occupancy_threshold = 0.5;
};

struct InsertStats {
  int64_t points_inserted = 0;
  int64_t points_skipped_non_finite = 0;
};

absl::Status ValidateOcTreeOptions(const OcTreeOptions& options);

// Integrates one scan into `tree`. InvalidArgument for a non-finite sensor origin.
absl::StatusOr<InsertStats> InsertDepthScan(const DepthScan& scan, double max_range_m, octomap::OcTree* tree);

// A new tree built from `scans`. InvalidArgument for bad options or a bad scan (naming its
// index); FailedPrecondition if no finite point was inserted at all.
absl::StatusOr<std::unique_ptr<octomap::OcTree>> BuildRoomOcTree(std::span<const DepthScan> scans,
                                                                 const OcTreeOptions& options,
                                                                 InsertStats* stats = nullptr);

}  // namespace avs::offboard::views
