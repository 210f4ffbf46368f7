#include "offboard/views/target_distribution.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "offboard/views/octree_util.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::views {
namespace {

// Rooms larger than this (e.g. 40 m x 40 m x 1 m at 10 cm) are refused: a room is not a building.
constexpr int64_t kMaxRoomCells = int64_t{1} << 24;

absl::Status RequireNonNegative(double v, const char* name) {
  if (std::isfinite(v) && v >= 0.0) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat("distribution: ", name, " must be finite and >= 0, got ", v));
}

}  // namespace

const char* TargetKindName(TargetKind kind) {
  switch (kind) {
    case TargetKind::kSupport:
      return "support";
    case TargetKind::kFloor:
      return "floor";
    case TargetKind::kOther:
      return "other";
    case TargetKind::kUnknown:
      return "unknown";
  }
  return "?";
}

absl::Status ValidateDistributionOptions(const DistributionOptions& o) {
  for (const auto& [v, name] : {std::pair{o.support_weight, "support_weight"},
                                std::pair{o.floor_weight, "floor_weight"}, std::pair{o.other_weight, "other_weight"}}) {
    AVS_RETURN_IF_ERROR(RequireNonNegative(v, name));
  }
  if (o.support_weight + o.floor_weight + o.other_weight <= 0.0) {
    return absl::InvalidArgumentError("distribution: at least one of the cell weights must be > 0");
  }
  if (!std::isfinite(o.support_min_height_m) || !std::isfinite(o.support_max_height_m) ||
      o.support_max_height_m <= o.support_min_height_m) {
    return absl::InvalidArgumentError("distribution: need finite support_min_height_m < support_max_height_m");
  }
  if (!std::isfinite(o.unknown_mass_fraction) || o.unknown_mass_fraction < 0.0 || o.unknown_mass_fraction >= 1.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("distribution: unknown_mass_fraction must be in [0, 1), got ", o.unknown_mass_fraction));
  }
  if (!std::isfinite(o.unknown_min_height_m) || !std::isfinite(o.unknown_max_height_m) ||
      o.unknown_max_height_m <= o.unknown_min_height_m) {
    return absl::InvalidArgumentError("distribution: need finite unknown_min_height_m < unknown_max_height_m");
  }
  return absl::OkStatus();
}

double TargetDistribution::TotalWeight() const {
  double sum = 0.0;
  for (const TargetCell& c : cells_) sum += c.weight;
  return sum;
}

double TargetDistribution::WeightOf(TargetKind kind) const {
  double sum = 0.0;
  for (const TargetCell& c : cells_) {
    if (c.kind == kind) sum += c.weight;
  }
  return sum;
}

absl::Status TargetDistribution::SetRoomProbability(double p) {
  if (!std::isfinite(p) || p < 0.0 || p > 1.0) {
    return absl::InvalidArgumentError(absl::StrCat("room probability must be in [0, 1], got ", p));
  }
  room_probability_ = p;
  return absl::OkStatus();
}

absl::StatusOr<double> TargetDistribution::ScaleCells(std::span<const uint32_t> indices,
                                                      std::span<const double> miss_probability) {
  if (indices.size() != miss_probability.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("scale cells: ", indices.size(), " indices but ", miss_probability.size(), " miss probabilities"));
  }
  absl::flat_hash_set<uint32_t> seen;
  for (size_t k = 0; k < indices.size(); ++k) {
    if (indices[k] >= cells_.size()) {
      return absl::InvalidArgumentError(
          absl::StrCat("scale cells: index ", indices[k], " out of range (", cells_.size(), " cells)"));
    }
    if (!seen.insert(indices[k]).second) {
      return absl::InvalidArgumentError(absl::StrCat("scale cells: index ", indices[k], " repeated"));
    }
    const double q = miss_probability[k];
    if (!std::isfinite(q) || q < 0.0 || q > 1.0) {
      return absl::InvalidArgumentError(absl::StrCat("scale cells: miss probability must be in [0, 1], got ", q));
    }
  }
  const double before = TotalWeight();
  if (before <= 0.0) return 0.0;
  double removed = 0.0;
  for (size_t k = 0; k < indices.size(); ++k) {
    TargetCell& c = cells_[indices[k]];
    removed += c.weight * (1.0 - miss_probability[k]);
    c.weight *= miss_probability[k];
  }
  const double delta = std::clamp(removed / before, 0.0, 1.0);
  const double remaining = before - removed;
  if (remaining > 1e-15) {
    const double scale = 1.0 / remaining;
    for (TargetCell& c : cells_) c.weight *= scale;
  } else {
    for (TargetCell& c : cells_) c.weight = 0.0;
  }
  searched_fraction_ = std::clamp(1.0 - (1.0 - searched_fraction_) * (1.0 - delta), 0.0, 1.0);
  return delta;
}

absl::StatusOr<TargetDistribution> SpreadObjectProbability(const octomap::OcTree& tree, const RoomBounds& bounds,
                                                           double object_probability,
                                                           const DistributionOptions& options) {
  if (tree.size() == 0) return absl::InvalidArgumentError("distribution: the room's octree is empty");
  AVS_RETURN_IF_ERROR(ValidateRoomBounds(bounds));
  AVS_RETURN_IF_ERROR(ValidateDistributionOptions(options));
  TargetDistribution d;
  AVS_RETURN_IF_ERROR(d.SetRoomProbability(object_probability));
  d.resolution_m_ = tree.getResolution();

  const KeyBox box = RoomKeyBox(tree, bounds);
  if (box.empty()) return absl::InvalidArgumentError("distribution: room bounds lie outside the octree's range");
  const int64_t box_cells =
      int64_t{box.max[0] - box.min[0] + 1} * (box.max[1] - box.min[1] + 1) * (box.max[2] - box.min[2] + 1);
  if (box_cells > kMaxRoomCells) {
    return absl::InvalidArgumentError(
        absl::StrCat("distribution: room bounds span ", box_cells, " cells, more than the limit ", kMaxRoomCells));
  }
  const double res = tree.getResolution();
  const auto in_bounds = [&](const octomap::OcTreeKey& k) {
    const octomap::point3d c = tree.keyToCoord(k);
    return c.z() >= bounds.z_min_m && c.z() <= bounds.z_max_m && bounds.ContainsXY(c.x(), c.y());
  };

  std::vector<TargetCell> occupied;
  double occupied_weight = 0.0;
  ForEachOccupiedCell(tree, box, [&](const octomap::OcTreeKey& key) {
    if (!in_bounds(key)) return;
    TargetCell cell;
    cell.key = key;
    octomap::OcTreeKey above = key;
    above[2] += 1;
    const double top_m = tree.keyToCoord(key[2]) + 0.5 * res;
    double w = options.other_weight;
    cell.kind = TargetKind::kOther;
    cell.aim_key = key;
    if (CellStateAt(tree, above) == CellState::kFree) {
      if (top_m < options.support_min_height_m) {
        cell.kind = TargetKind::kFloor;
        w = options.floor_weight;
        cell.aim_key = above;
      } else if (top_m <= options.support_max_height_m) {
        cell.kind = TargetKind::kSupport;
        w = options.support_weight;
        cell.aim_key = above;
      }
    }
    if (w <= 0.0) return;
    cell.aim_m = tree.keyToCoord(cell.aim_key);
    cell.weight = w;
    occupied_weight += w;
    occupied.push_back(cell);
  });
  if (occupied.empty() || occupied_weight <= 0.0) {
    return absl::FailedPreconditionError(
        "distribution: no occupied cell with positive weight in the room bounds (is the room mapped?)");
  }

  std::vector<TargetCell> unknown;
  if (options.unknown_mass_fraction > 0.0) {
    const double z_top = std::min(bounds.z_max_m, options.unknown_max_height_m);
    for (int kz = box.min[2]; kz <= box.max[2]; ++kz) {
      const double z = tree.keyToCoord(static_cast<octomap::key_type>(kz));
      if (z > z_top) break;
      if (z < options.unknown_min_height_m) continue;
      for (int ky = box.min[1]; ky <= box.max[1]; ++ky) {
        for (int kx = box.min[0]; kx <= box.max[0]; ++kx) {
          const octomap::OcTreeKey key(static_cast<octomap::key_type>(kx), static_cast<octomap::key_type>(ky),
                                       static_cast<octomap::key_type>(kz));
          if (!in_bounds(key) || CellStateAt(tree, key) != CellState::kUnknown) continue;
          TargetCell cell;
          cell.key = cell.aim_key = key;
          cell.aim_m = tree.keyToCoord(key);
          cell.kind = TargetKind::kUnknown;
          unknown.push_back(cell);
        }
      }
    }
  }
  const double unknown_share = unknown.empty() ? 0.0 : options.unknown_mass_fraction;
  const double occupied_scale = (1.0 - unknown_share) / occupied_weight;
  for (TargetCell& c : occupied) c.weight *= occupied_scale;
  const double unknown_each = unknown.empty() ? 0.0 : unknown_share / static_cast<double>(unknown.size());
  for (TargetCell& c : unknown) c.weight = unknown_each;
  d.cells_ = std::move(occupied);
  d.cells_.insert(d.cells_.end(), unknown.begin(), unknown.end());
  return d;
}

}  // namespace avs::offboard::views
