#include "offboard/views/room_octree.h"

#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::views {
namespace {

bool IsFinite(const octomap::point3d& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

bool IsProbability(double p) { return std::isfinite(p) && p > 0.0 && p < 1.0; }

}  // namespace

absl::Status ValidateOcTreeOptions(const OcTreeOptions& o) {
  if (!std::isfinite(o.resolution_m) || o.resolution_m <= 0.0) {
    return absl::InvalidArgumentError(absl::StrCat("octree: resolution_m must be > 0, got ", o.resolution_m));
  }
  if (!std::isfinite(o.max_range_m) || o.max_range_m <= 0.0) {
    return absl::InvalidArgumentError(absl::StrCat("octree: max_range_m must be > 0, got ", o.max_range_m));
  }
  for (const auto& [p, name] : {std::pair{o.prob_hit, "prob_hit"}, std::pair{o.prob_miss, "prob_miss"},
                                std::pair{o.clamping_min, "clamping_min"}, std::pair{o.clamping_max, "clamping_max"},
                                std::pair{o.occupancy_threshold, "occupancy_threshold"}}) {
    if (!IsProbability(p))
      return absl::InvalidArgumentError(absl::StrCat("octree: ", name, " must be in (0, 1), got ", p));
  }
  if (o.prob_hit <= 0.5 || o.prob_miss >= 0.5) {
    return absl::InvalidArgumentError("octree: need prob_hit > 0.5 > prob_miss");
  }
  if (o.clamping_min >= o.clamping_max) return absl::InvalidArgumentError("octree: need clamping_min < clamping_max");
  return absl::OkStatus();
}

absl::StatusOr<InsertStats> InsertDepthScan(const DepthScan& scan, double max_range_m, octomap::OcTree* tree) {
  if (tree == nullptr) return absl::InvalidArgumentError("depth scan: tree is null");
  if (!IsFinite(scan.sensor_origin_m)) return absl::InvalidArgumentError("depth scan: sensor origin is not finite");
  InsertStats stats;
  octomap::Pointcloud finite;
  finite.reserve(scan.points_m.size());
  for (const octomap::point3d& p : scan.points_m) {
    if (IsFinite(p)) {
      finite.push_back(p);
    } else {
      ++stats.points_skipped_non_finite;
    }
  }
  stats.points_inserted = static_cast<int64_t>(finite.size());
  if (!finite.size()) return stats;
  // discretize = true: beams ending in the same cell are cast once (computeDiscreteUpdate).
  tree->insertPointCloud(finite, scan.sensor_origin_m, max_range_m, /*lazy_eval=*/false, /*discretize=*/true);
  return stats;
}

absl::StatusOr<std::unique_ptr<octomap::OcTree>> BuildRoomOcTree(std::span<const DepthScan> scans,
                                                                 const OcTreeOptions& options, InsertStats* stats) {
  AVS_RETURN_IF_ERROR(ValidateOcTreeOptions(options));
  auto tree = std::make_unique<octomap::OcTree>(options.resolution_m);
  tree->setProbHit(options.prob_hit);
  tree->setProbMiss(options.prob_miss);
  tree->setClampingThresMin(options.clamping_min);
  tree->setClampingThresMax(options.clamping_max);
  tree->setOccupancyThres(options.occupancy_threshold);
  InsertStats total;
  for (size_t i = 0; i < scans.size(); ++i) {
    absl::StatusOr<InsertStats> s = InsertDepthScan(scans[i], options.max_range_m, tree.get());
    if (!s.ok()) return absl::InvalidArgumentError(absl::StrCat("scan ", i, ": ", s.status().message()));
    total.points_inserted += s->points_inserted;
    total.points_skipped_non_finite += s->points_skipped_non_finite;
  }
  if (stats != nullptr) *stats = total;
  if (total.points_inserted == 0) {
    return absl::FailedPreconditionError(
        absl::StrCat("no finite depth point in ", scans.size(), " scan(s): the room's octree would be empty"));
  }
  return tree;
}

}  // namespace avs::offboard::views
