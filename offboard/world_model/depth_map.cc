#include "offboard/world_model/depth_map.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <iterator>

#include "absl/strings/str_cat.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::world_model {
namespace {

double Seconds(const google::protobuf::Timestamp& t) { return static_cast<double>(t.seconds()) + t.nanos() * 1e-9; }

// Rotation angle between two orientations, radians in [0, pi].
double AngleBetween(const octomath::Quaternion& a, const octomath::Quaternion& b) {
  const double dot = std::abs(double{a.u()} * b.u() + double{a.x()} * b.x() + double{a.y()} * b.y() +
                              double{a.z()} * b.z());
  return 2.0 * std::acos(std::min(1.0, dot));
}

octomath::Pose6D Lift(const mapping::Pose2& X) {
  return octomath::Pose6D(octomath::Vector3(static_cast<float>(X.p.x), static_cast<float>(X.p.y), 0.0f),
                          octomath::Quaternion(octomath::Vector3(0, 0, 1), X.yaw_rad));
}

}  // namespace

absl::Status ValidateDepthMapOptions(const DepthMapOptions& o) {
  AVS_RETURN_IF_ERROR(views::ValidateOcTreeOptions(o.octree));
  if (o.max_points < 1) return absl::InvalidArgumentError("depth map: max_points must be >= 1");
  if (!std::isfinite(o.quaternion_tolerance) || o.quaternion_tolerance <= 0 || o.quaternion_tolerance >= 0.5) {
    return absl::InvalidArgumentError("depth map: quaternion_tolerance must be in (0, 0.5)");
  }
  for (const auto& [v, name] : {std::pair{o.min_travel_m, "min_travel_m"}, std::pair{o.min_turn_rad, "min_turn_rad"},
                                std::pair{o.max_interval_s, "max_interval_s"}}) {
    if (!std::isfinite(v) || v < 0) {
      return absl::InvalidArgumentError(absl::StrCat("depth map: ", name, " must be finite and >= 0, got ", v));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<float>> UnpackDepthPoints(const avs::v1::DepthPoints& frame) {
  const std::string& bytes = frame.points();
  if (uint64_t{frame.point_count()} * 12 != bytes.size()) {
    return absl::InvalidArgumentError(absl::StrCat("depth points: point_count ", frame.point_count(), " needs ",
                                                   uint64_t{frame.point_count()} * 12, " bytes, got ", bytes.size()));
  }
  std::vector<float> xyz(bytes.size() / 4);
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(xyz.data(), bytes.data(), bytes.size());
  } else {
    for (size_t i = 0; i < xyz.size(); ++i) {
      const auto* b = reinterpret_cast<const unsigned char*>(bytes.data()) + 4 * i;
      const uint32_t v = uint32_t{b[0]} | uint32_t{b[1]} << 8 | uint32_t{b[2]} << 16 | uint32_t{b[3]} << 24;
      xyz[i] = std::bit_cast<float>(v);
    }
  }
  return xyz;
}

absl::StatusOr<DepthMap> DepthMap::Create(const DepthMapOptions& options) {
  AVS_RETURN_IF_ERROR(ValidateDepthMapOptions(options));
  return DepthMap(options);
}

absl::StatusOr<DepthMap> DepthMap::Create(const DepthMapOptions& options, std::unique_ptr<octomap::OcTree> tree) {
  AVS_ASSIGN_OR_RETURN(DepthMap map, Create(options));
  if (tree == nullptr || tree->size() == 0) return map;
  const double want = options.octree.resolution_m, got = tree->getResolution();
  // Files store the resolution in decimal with 6 digits (octomap's header).
  if (!(std::abs(got - want) <= 1e-6 * want)) {
    return absl::InvalidArgumentError(absl::StrCat("depth map: the loaded OcTree has ", got,
                                                   " m cells, the depth map uses ", want, " m (octree.resolution_m)"));
  }
  if (got != want) tree->setResolution(want);
  ApplySensorModel(options.octree, tree.get());
  map.tree_ = std::move(tree);
  map.revision_ = 1;
  return map;
}

void ApplySensorModel(const views::OcTreeOptions& o, octomap::OcTree* tree) {
  tree->setProbHit(o.prob_hit);
  tree->setProbMiss(o.prob_miss);
  tree->setClampingThresMin(o.clamping_min);
  tree->setClampingThresMax(o.clamping_max);
  tree->setOccupancyThres(o.occupancy_threshold);
}

std::unique_ptr<octomap::OcTree> DepthMap::NewTree() const {
  auto tree = std::make_unique<octomap::OcTree>(options_.octree.resolution_m);
  ApplySensorModel(options_.octree, tree.get());
  return tree;
}

absl::StatusOr<DepthFrameOutcome> DepthMap::Add(const avs::v1::DepthPoints& frame, const mapping::Pose2& X_map_odom) {
  const double stamp_s = Seconds(frame.header().stamp());
  if (!std::isfinite(stamp_s)) return absl::InvalidArgumentError("depth points: non-finite stamp");
  if (frame.point_count() > options_.max_points) {
    return absl::InvalidArgumentError(
        absl::StrCat("depth points: ", frame.point_count(), " points, more than the limit ", options_.max_points));
  }
  if (uint64_t{frame.point_count()} * 12 != frame.points().size()) {
    return absl::InvalidArgumentError(absl::StrCat("depth points: point_count ", frame.point_count(), " needs ",
                                                   uint64_t{frame.point_count()} * 12, " bytes, got ",
                                                   frame.points().size()));
  }
  if (!std::isfinite(frame.range_max()) || !(frame.range_max() > 0)) {
    return absl::InvalidArgumentError(absl::StrCat("depth points: range_max must be > 0, got ", frame.range_max()));
  }
  const avs::v1::Vector3& t = frame.sensor_pose_odom().position();
  const avs::v1::Quaternion& q = frame.sensor_pose_odom().orientation();
  const double qn = std::sqrt(q.x() * q.x() + q.y() * q.y() + q.z() * q.z() + q.w() * q.w());
  if (!std::isfinite(t.x()) || !std::isfinite(t.y()) || !std::isfinite(t.z()) || !std::isfinite(qn)) {
    return absl::InvalidArgumentError("depth points: sensor_pose_odom is not finite");
  }
  if (std::abs(qn - 1.0) > options_.quaternion_tolerance) {
    return absl::InvalidArgumentError(
        absl::StrCat("depth points: sensor_pose_odom orientation has norm ", qn, ", not a unit quaternion"));
  }
  if (!mapping::IsFinite(X_map_odom)) return absl::InvalidArgumentError("depth points: map->odom is not finite");
  if (last_stamp_s_ && stamp_s <= *last_stamp_s_) {
    return absl::OutOfRangeError(
        absl::StrCat("depth points: stamp ", stamp_s, " s is not after the previous frame's ", *last_stamp_s_, " s"));
  }
  const octomath::Pose6D X_odom_optical(
      octomath::Vector3(static_cast<float>(t.x()), static_cast<float>(t.y()), static_cast<float>(t.z())),
      octomath::Quaternion(static_cast<float>(q.w() / qn), static_cast<float>(q.x() / qn),
                           static_cast<float>(q.y() / qn), static_cast<float>(q.z() / qn)));
  const octomath::Pose6D X_map_optical = Lift(X_map_odom) * X_odom_optical;

  last_stamp_s_ = stamp_s;
  ++stats_.frames;
  if (last_integrated_pose_ && stamp_s - last_integrated_s_ < options_.max_interval_s &&
      (X_map_optical.trans() - last_integrated_pose_->trans()).norm() < options_.min_travel_m &&
      AngleBetween(X_map_optical.rot(), last_integrated_pose_->rot()) < options_.min_turn_rad) {
    return DepthFrameOutcome::kSkippedNoMotion;
  }
  AVS_ASSIGN_OR_RETURN(std::vector<float> xyz, UnpackDepthPoints(frame));
  views::DepthScan scan;
  scan.sensor_origin_m = X_map_optical.trans();
  scan.points_m.reserve(xyz.size() / 3);
  for (size_t i = 0; i + 2 < xyz.size(); i += 3) {
    // Non-finite points stay non-finite and are skipped by InsertDepthScan.
    scan.points_m.push_back(X_map_optical.transform(octomap::point3d(xyz[i], xyz[i + 1], xyz[i + 2])));
  }
  if (tree_ == nullptr) tree_ = NewTree();
  const double max_range = std::min<double>(frame.range_max(), options_.octree.max_range_m);
  AVS_ASSIGN_OR_RETURN(views::InsertStats inserted, views::InsertDepthScan(scan, max_range, tree_.get()));
  // Where this frame may have changed the map, for TrackedObstacleCells once it is in use:
  // its beams, clipped at max_range, and a cell around them.
  if (tracked_valid_) {
    const octomap::point3d& o = scan.sensor_origin_m;
    double x0 = o.x(), y0 = o.y(), x1 = o.x(), y1 = o.y();
    for (const octomap::point3d& p : scan.points_m) {
      if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) continue;
      const octomap::point3d d = p - o;
      const double n = d.norm();
      const double k = n > max_range ? max_range / n : 1.0;
      const double x = o.x() + k * d.x(), y = o.y() + k * d.y();
      x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
    }
    const double m = 2 * tree_->getResolution();
    mapping::Vec2 lo{x0 - m, y0 - m}, hi{x1 + m, y1 + m};
    if (changed_box_) {
      lo = {std::min(lo.x, changed_box_->first.x), std::min(lo.y, changed_box_->first.y)};
      hi = {std::max(hi.x, changed_box_->second.x), std::max(hi.y, changed_box_->second.y)};
    }
    changed_box_ = std::make_pair(lo, hi);
  }
  ++stats_.frames_integrated;
  stats_.points_inserted += static_cast<uint64_t>(inserted.points_inserted);
  stats_.points_skipped_non_finite += static_cast<uint64_t>(inserted.points_skipped_non_finite);
  last_integrated_pose_ = X_map_optical;
  last_integrated_s_ = stamp_s;
  ++revision_;
  return DepthFrameOutcome::kIntegrated;
}

std::vector<DepthMap::Column> DepthMap::ObstacleColumns(octomap::OcTreeKey lo, octomap::OcTreeKey hi,
                                                        double z_min_m, double z_max_m) const {
  std::vector<Column> out;
  if (tree_ == nullptr || tree_->size() == 0 || !(z_min_m <= z_max_m)) return out;
  octomap::OcTreeKey zlo, zhi;
  if (!tree_->coordToKeyChecked(0.0, 0.0, z_min_m, zlo) || !tree_->coordToKeyChecked(0.0, 0.0, z_max_m, zhi)) {
    return out;
  }
  // Only cells whose centres lie in [z_min_m, z_max_m].
  if (tree_->keyToCoord(zlo[2]) < z_min_m) ++zlo[2];
  if (tree_->keyToCoord(zhi[2]) > z_max_m) --zhi[2];
  if (zlo[2] > zhi[2] || lo[0] > hi[0] || lo[1] > hi[1]) return out;
  lo[2] = zlo[2];
  hi[2] = zhi[2];
  const unsigned depth = tree_->getTreeDepth();
  for (auto it = tree_->begin_leafs_bbx(lo, hi), end = tree_->end_leafs_bbx(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    // A pruned leaf covers span^3 finest cells from its index key; clip them to the box.
    const octomap::OcTreeKey base = it.getDepth() == depth ? it.getKey() : it.getIndexKey();
    const int span = 1 << (depth - it.getDepth());
    for (int ky = std::max<int>(base[1], lo[1]); ky <= std::min<int>(base[1] + span - 1, hi[1]); ++ky) {
      for (int kx = std::max<int>(base[0], lo[0]); kx <= std::min<int>(base[0] + span - 1, hi[0]); ++kx) {
        out.push_back({ky, kx});
      }
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<mapping::CellIndex> DepthMap::ColumnCells(const mapping::OccupancyGrid& grid,
                                                      const std::vector<Column>& columns) const {
  std::vector<mapping::CellIndex> out;
  if (tree_ == nullptr) return out;
  const double res = tree_->getResolution(), g = grid.resolution_m();
  for (const auto& [ky, kx] : columns) {
    // The column's footprint [x_lo, x_lo + res) x [y_lo, y_lo + res): the grid cells whose
    // centres lie in it.
    const double x_lo = tree_->keyToCoord(static_cast<octomap::key_type>(kx)) - 0.5 * res;
    const double y_lo = tree_->keyToCoord(static_cast<octomap::key_type>(ky)) - 0.5 * res;
    const mapping::CellIndex a = grid.CellAt({x_lo + 0.5 * g - 1e-9, y_lo + 0.5 * g - 1e-9});
    const mapping::CellIndex b = grid.CellAt({x_lo + res - 0.5 * g - 1e-9, y_lo + res - 0.5 * g - 1e-9});
    for (int cy = a.y; cy <= b.y; ++cy) {
      for (int cx = a.x; cx <= b.x; ++cx) out.push_back({cx, cy});
    }
  }
  auto before = [](const mapping::CellIndex& p, const mapping::CellIndex& q) {
    return p.y != q.y ? p.y < q.y : p.x < q.x;
  };
  std::sort(out.begin(), out.end(), before);
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool DepthMap::WholeMapKeys(octomap::OcTreeKey* lo, octomap::OcTreeKey* hi) const {
  if (tree_ == nullptr || tree_->size() == 0) return false;
  double x0, y0, z0, x1, y1, z1;
  tree_->getMetricMin(x0, y0, z0);
  tree_->getMetricMax(x1, y1, z1);
  return tree_->coordToKeyChecked(x0, y0, 0.0, *lo) && tree_->coordToKeyChecked(x1, y1, 0.0, *hi);
}

std::vector<mapping::CellIndex> DepthMap::ObstacleCells(const mapping::OccupancyGrid& grid, double z_min_m,
                                                        double z_max_m) const {
  octomap::OcTreeKey lo, hi;
  if (!WholeMapKeys(&lo, &hi)) return {};
  return ColumnCells(grid, ObstacleColumns(lo, hi, z_min_m, z_max_m));
}

const std::vector<mapping::CellIndex>& DepthMap::TrackedObstacleCells(const mapping::OccupancyGrid& grid,
                                                                      double z_min_m, double z_max_m) {
  const mapping::Vec2 origin = grid.lattice_origin_m();
  if (!tracked_valid_ || z_min_m != tracked_z_min_m_ || z_max_m != tracked_z_max_m_ ||
      grid.resolution_m() != tracked_grid_res_m_ || origin.x != tracked_grid_origin_m_.x ||
      origin.y != tracked_grid_origin_m_.y) {
    octomap::OcTreeKey lo, hi;
    tracked_columns_ = WholeMapKeys(&lo, &hi) ? ObstacleColumns(lo, hi, z_min_m, z_max_m) : std::vector<Column>{};
    tracked_cells_ = ColumnCells(grid, tracked_columns_);
    tracked_valid_ = true;
    tracked_z_min_m_ = z_min_m;
    tracked_z_max_m_ = z_max_m;
    tracked_grid_res_m_ = grid.resolution_m();
    tracked_grid_origin_m_ = origin;
    changed_box_.reset();
    return tracked_cells_;
  }
  if (!changed_box_ || tree_ == nullptr) return tracked_cells_;
  octomap::OcTreeKey lo, hi;
  const auto [a, b] = *changed_box_;
  changed_box_.reset();
  if (!tree_->coordToKeyChecked(a.x, a.y, 0.0, lo) || !tree_->coordToKeyChecked(b.x, b.y, 0.0, hi)) {
    tracked_valid_ = false;  // outside the tree's range: read it all next time
    return TrackedObstacleCells(grid, z_min_m, z_max_m);
  }
  // The columns in the box, read again; the others kept.
  std::vector<Column> fresh = ObstacleColumns(lo, hi, z_min_m, z_max_m);
  std::vector<Column> kept;
  kept.reserve(tracked_columns_.size() + fresh.size());
  for (const Column& c : tracked_columns_) {
    const bool inside = c.first >= lo[1] && c.first <= hi[1] && c.second >= lo[0] && c.second <= hi[0];
    if (!inside) kept.push_back(c);
  }
  std::vector<Column> merged;
  merged.reserve(kept.size() + fresh.size());
  std::merge(kept.begin(), kept.end(), fresh.begin(), fresh.end(), std::back_inserter(merged));
  if (merged != tracked_columns_) {
    tracked_columns_ = std::move(merged);
    tracked_cells_ = ColumnCells(grid, tracked_columns_);
  }
  return tracked_cells_;
}

std::unique_ptr<octomap::OcTree> DepthMap::CropRoom(const RoomRegions& regions, int64_t room_id, double z_min_m,
                                                    double z_max_m) const {
  const RoomRegion* region = regions.Find(room_id);
  if (tree_ == nullptr || tree_->size() == 0 || region == nullptr || region->cell_count == 0) return nullptr;
  octomap::OcTreeKey lo, hi;
  if (!tree_->coordToKeyChecked(region->min_m.x, region->min_m.y, z_min_m, lo) ||
      !tree_->coordToKeyChecked(region->max_m.x, region->max_m.y, z_max_m, hi)) {
    return nullptr;
  }
  // Only cells whose centres lie in [z_min_m, z_max_m].
  if (tree_->keyToCoord(lo[2]) < z_min_m) ++lo[2];
  if (tree_->keyToCoord(hi[2]) > z_max_m) --hi[2];
  if (lo[2] > hi[2]) return nullptr;
  std::unique_ptr<octomap::OcTree> room = NewTree();
  const unsigned depth = tree_->getTreeDepth();
  // Column membership is tested once per (x, y) key: a leaf column is usually many cells tall.
  const int nx = hi[0] - lo[0] + 1, ny = hi[1] - lo[1] + 1;
  std::vector<int8_t> column(static_cast<size_t>(nx) * ny, -1);  // -1 unknown, 0 out, 1 in
  auto in_room = [&](int kx, int ky) {
    int8_t& c = column[static_cast<size_t>(ky - lo[1]) * nx + (kx - lo[0])];
    if (c < 0) {
      const double x = tree_->keyToCoord(static_cast<octomap::key_type>(kx));
      const double y = tree_->keyToCoord(static_cast<octomap::key_type>(ky));
      c = regions.Contains(room_id, {x, y}) ? 1 : 0;
    }
    return c == 1;
  };
  bool any = false;
  for (auto it = tree_->begin_leafs_bbx(lo, hi), end = tree_->end_leafs_bbx(); it != end; ++it) {
    const float log_odds = it->getLogOdds();
    // A pruned leaf covers span^3 finest cells from its index key; clip them to the box.
    const octomap::OcTreeKey base = it.getDepth() == depth ? it.getKey() : it.getIndexKey();
    const int span = 1 << (depth - it.getDepth());
    int from[3], to[3];
    for (int a = 0; a < 3; ++a) {
      from[a] = std::max<int>(base[a], lo[a]);
      to[a] = std::min<int>(base[a] + span - 1, hi[a]);
    }
    for (int ky = from[1]; ky <= to[1]; ++ky) {
      for (int kx = from[0]; kx <= to[0]; ++kx) {
        if (!in_room(kx, ky)) continue;
        for (int kz = from[2]; kz <= to[2]; ++kz) {
          room->setNodeValue(octomap::OcTreeKey(static_cast<octomap::key_type>(kx), static_cast<octomap::key_type>(ky),
                                                static_cast<octomap::key_type>(kz)),
                             log_odds, /*lazy_eval=*/true);
          any = true;
        }
      }
    }
  }
  if (!any) return nullptr;
  room->updateInnerOccupancy();
  room->prune();
  return room;
}

}  // namespace avs::offboard::world_model
