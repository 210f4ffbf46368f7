#include "offboard/views/coverage.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <tuple>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"
#include "offboard/views/octree_util.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::views {
namespace {

// Largest dense grid kDenseGrid builds (256 MB of cells).
constexpr int64_t kMaxGridCells = int64_t{1} << 28;

// Targets around a camera position are grouped by direction, so that a view tests only those
// its frustum can reach: kAzimuthBins bins of azimuth x kElevationBins bins of elevation.
constexpr int kAzimuthBins = 32;
constexpr int kElevationBins = 8;
constexpr int kDirectionBins = kAzimuthBins * kElevationBins;

// Bin of the horizontal direction (dx, dy): a monotone, trigonometry-free stand-in for the
// azimuth ("diamond angle", [0, 4) counter-clockwise from +x) cut into kAzimuthBins equal parts.
int AzimuthBin(double dx, double dy) {
  const double l1 = std::abs(dx) + std::abs(dy);
  if (!(l1 > 0.0)) return 0;
  const double p = dy / l1;
  const double diamond = dx >= 0.0 ? (dy >= 0.0 ? p : 4.0 + p) : 2.0 - p;
  return std::min(kAzimuthBins - 1, static_cast<int>(diamond * (kAzimuthBins / 4)));
}

// Bin of a direction's elevation, by its sine in [-1, 1] cut into kElevationBins equal parts.
int ElevationBin(double sin_elevation) {
  return std::clamp(static_cast<int>((sin_elevation + 1.0) * (0.5 * kElevationBins)), 0, kElevationBins - 1);
}

// The direction bins a view's frustum can reach: azimuth bins az_lo..az_hi (wrapping past the
// last bin when az_lo > az_hi), each with elevation bins el_lo..el_hi.
struct BinWindow {
  int az_lo = 0, az_hi = kAzimuthBins - 1;
  int el_lo = 0, el_hi = kElevationBins - 1;
};

// A frustum direction is (1, a, b) in camera coordinates (forward, left, up), |a| <= tan(h/2),
// |b| <= tan(v/2). Its elevation's sine, (sin t + b cos t) / |(1, a, b)|, grows with b as long as
// cos t > tan(v/2) |sin t| and shrinks in magnitude with |a|, so its extremes are at b = ±tan(v/2)
// with a = 0 or ±tan(h/2). Under the same condition the horizontal forward component is at least
// (cos t - tan(v/2) |sin t|) times the depth, so the azimuth is at most
// atan(tan(h/2) / (cos t - tan(v/2) |sin t|)) off the heading. A camera tilted more steeply (its
// frustum holds the vertical) gets every bin.
BinWindow FrustumBins(const View& view, double tan_half_h, double tan_half_v) {
  BinWindow w;
  const double ct = std::cos(view.tilt_rad), st = std::sin(view.tilt_rad);
  const double denominator = ct - tan_half_v * std::abs(st);
  if (denominator <= 1e-6) return w;
  const double centre = 1.0 / std::sqrt(1.0 + tan_half_v * tan_half_v);
  const double corner = 1.0 / std::sqrt(1.0 + tan_half_h * tan_half_h + tan_half_v * tan_half_v);
  const double top = st + tan_half_v * ct, bottom = st - tan_half_v * ct;
  constexpr double kSlack = 1e-9;
  w.el_lo = ElevationBin(std::min(bottom * centre, bottom * corner) - kSlack);
  w.el_hi = ElevationBin(std::max(top * centre, top * corner) + kSlack);
  const double half = std::atan(tan_half_h / denominator) + 1e-6;
  if (half >= 0.5 * kPi) return w;
  w.az_lo = AzimuthBin(std::cos(view.yaw_rad - half), std::sin(view.yaw_rad - half));
  w.az_hi = AzimuthBin(std::cos(view.yaw_rad + half), std::sin(view.yaw_rad + half));
  return w;
}

// Largest free cube (Chebyshev radius, cells) looked for around a camera.
constexpr int kMaxFreeRadius = 12;

// Cells of free margin around the dense grid's content (see DenseOccupancy::Visible).
constexpr int kGridMargin = 3;

// A ray's first occupied voxel counts as an occluder only if the ray enters it this far (in
// cells) before the aim point. The aim is a voxel centre, so the aim voxel itself is entered at
// least half a cell before it: any voxel entered later lies beyond the aim.
constexpr double kBeforeAimCells = 0.25;

// A ray from the camera to an aim point, with the direction normalised in float as castRay does.
struct Ray {
  octomap::point3d origin;
  octomap::point3d direction;  // unit
  double t_aim = 0.0;          // distance to the aim point
};

Ray MakeRay(const octomap::point3d& origin, const octomap::point3d& aim) {
  octomap::point3d d = aim - origin;
  const double length = d.norm();
  if (length > 0.0) d /= static_cast<float>(length);  // point3d::normalized(), one sqrt fewer
  return Ray{origin, d, length};
}

// True if a ray whose first occupied voxel is `hit` (entered at t_enter) still sees the target.
bool SeesTarget(const TargetCell& target, const octomap::OcTreeKey& hit, double t_enter, double t_aim, double res) {
  return hit == target.key || hit == target.aim_key || t_enter >= t_aim - kBeforeAimCells * res;
}

// Ray parameter at which the ray enters the axis-aligned voxel centred at `c`.
double EntryParameter(const Ray& ray, const octomap::point3d& c, double res) {
  double t_enter = -std::numeric_limits<double>::infinity();
  for (unsigned a = 0; a < 3; ++a) {
    const double d = ray.direction(a);
    if (d == 0.0) continue;
    const double t1 = (c(a) - 0.5 * res - ray.origin(a)) / d;
    const double t2 = (c(a) + 0.5 * res - ray.origin(a)) / d;
    t_enter = std::max(t_enter, std::min(t1, t2));
  }
  return t_enter;
}

// (a) The reference: one octomap castRay per target.
bool VisibleByCastRay(const octomap::OcTree& tree, const octomap::point3d& origin, const TargetCell& target) {
  const Ray ray = MakeRay(origin, target.aim_m);
  const double res = tree.getResolution();
  if (ray.t_aim < 1e-9) return true;
  octomap::point3d end;
  // The range bound lies beyond every voxel the ray enters before the aim (their centres are at
  // most sqrt(3)/2 cells from the ray), so castRay cannot stop short of an occluder.
  const bool hit =
      tree.castRay(origin, target.aim_m - origin, end, /*ignoreUnknownCells=*/true, ray.t_aim + std::sqrt(3.0) * res);
  if (!hit) return true;
  return SeesTarget(target, tree.coordToKey(end), EntryParameter(ray, end, res), ray.t_aim, res);
}

// (b) The room's occupancy as a dense array over a key box.
class DenseOccupancy {
 public:
  DenseOccupancy(const octomap::OcTree& tree, const KeyBox& box) : tree_(tree), box_(box) {
    for (int a = 0; a < 3; ++a) dims_[a] = box.max[a] - box.min[a] + 1;
    inv_res_ = 1.0 / tree.getResolution();
    key_offset_ = static_cast<int>(tree.coordToKey(0.0));
    strides_[0] = 1;
    strides_[1] = dims_[0];
    strides_[2] = static_cast<ptrdiff_t>(dims_[0]) * dims_[1];
    occupied_.assign(static_cast<size_t>(dims_[0]) * dims_[1] * dims_[2], 0);
    ForEachOccupiedCell(tree, box, [&](const octomap::OcTreeKey& k) { occupied_[Index(k[0], k[1], k[2])] = 1; });
  }

  int64_t size() const { return static_cast<int64_t>(occupied_.size()); }

  // A camera position for Visible(): its key and the radius (in cells, Chebyshev) of the cube
  // of free cells around it, which every ray from it crosses without looking.
  struct Camera {
    octomap::point3d origin;
    octomap::OcTreeKey key;
    bool in_grid = false;
    int free_radius = 0;
  };

  Camera MakeCamera(const octomap::point3d& origin) const {
    Camera c;
    c.origin = origin;
    c.in_grid = tree_.coordToKeyChecked(origin, c.key) && box_.Contains(c.key);
    if (!c.in_grid || occupied_[Index(c.key[0], c.key[1], c.key[2])]) return c;
    // Grow the cube shell by shell until a shell holds an occupied cell or leaves the grid.
    for (int r = 1; r <= kMaxFreeRadius; ++r) {
      for (int a = 0; a < 3; ++a) {
        if (c.key[a] - r < box_.min[a] || c.key[a] + r > box_.max[a]) return c;
      }
      for (int z = c.key[2] - r; z <= c.key[2] + r; ++z) {
        for (int y = c.key[1] - r; y <= c.key[1] + r; ++y) {
          const bool face = std::abs(z - c.key[2]) == r || std::abs(y - c.key[1]) == r;
          const int x_step = face ? 1 : 2 * r;  // inside the shell only its x faces are new
          for (int x = c.key[0] - r; x <= c.key[0] + r; x += x_step) {
            if (occupied_[Index(x, y, z)]) return c;
          }
        }
      }
      c.free_radius = r;
    }
    return c;
  }

  // The voxel walk of OccupancyOcTreeBase::castRay (same direction vector, same voxel
  // boundaries, same tie-breaking between axes), stopped at the first occupied voxel or once past
  // the aim point. It starts where the ray leaves the camera's free cube: the cells before are
  // known free, and the cells after are those castRay visits; the two can differ only by rounding
  // where a ray grazes a voxel edge (castRay divides by the direction, this multiplies by its
  // reciprocal).
  bool Visible(const Camera& camera, const TargetCell& target, int64_t* cells_visited) const {
    const octomap::point3d& origin = camera.origin;
    const Ray ray = MakeRay(origin, target.aim_m);
    const double res = tree_.getResolution();
    if (ray.t_aim < 1e-9 || !camera.in_grid) return true;
    const double stop_t = ray.t_aim - kBeforeAimCells * res;
    int k[3] = {camera.key[0], camera.key[1], camera.key[2]};
    if (occupied_[Index(k[0], k[1], k[2])]) return SeesTarget(target, camera.key, -1.0, ray.t_aim, res);
    int step[3];
    double inv_d[3];  // 1 / direction, 0 where the direction is 0
    for (unsigned i = 0; i < 3; ++i) {
      const double d = ray.direction(i);
      step[i] = d > 0.0 ? 1 : (d < 0.0 ? -1 : 0);
      inv_d[i] = step[i] != 0 ? 1.0 / d : 0.0;
    }
    if (camera.free_radius > 0) {
      double t_exit = std::numeric_limits<double>::infinity();
      for (unsigned i = 0; i < 3; ++i) {
        if (step[i] == 0) continue;
        const double face =
            tree_.keyToCoord(static_cast<octomap::key_type>(k[i] + step[i] * camera.free_radius)) + step[i] * 0.5 * res;
        t_exit = std::min(t_exit, (face - origin(i)) * inv_d[i]);
      }
      t_exit *= 1.0 - 1e-9;  // stay inside the cube
      if (t_exit >= stop_t) return true;
      // The cell there (an off-by-one from rounding is harmless: the whole cube is free).
      for (unsigned i = 0; i < 3; ++i) {
        const double c = (origin(i) + t_exit * ray.direction(i)) * inv_res_;
        int key = static_cast<int>(c);
        key -= c < key ? 1 : 0;  // floor
        k[i] = std::clamp(key + key_offset_, k[i] - camera.free_radius, k[i] + camera.free_radius);
      }
    }
    size_t index = Index(k[0], k[1], k[2]);
    ptrdiff_t index_step[3];
    double t_max[3];
    double t_delta[3];
    for (unsigned i = 0; i < 3; ++i) {
      index_step[i] = step[i] * strides_[i];
      if (step[i] != 0) {
        double border = tree_.keyToCoord(static_cast<octomap::key_type>(k[i]));
        border += double(step[i] * res * 0.5);
        t_max[i] = (border - origin(i)) * inv_d[i];
        t_delta[i] = res * std::fabs(inv_d[i]);
      } else {
        t_max[i] = std::numeric_limits<double>::max();
        t_delta[i] = std::numeric_limits<double>::max();
      }
    }
    // The walk moves towards the aim on every axis and stops before passing it, so it needs at
    // most the keys' Manhattan distance in steps (plus slack for rounding), and stays within the
    // box, which is grown by kGridMargin around all aims and cameras.
    int steps_left = kGridMargin;
    for (unsigned i = 0; i < 3; ++i) steps_left += std::abs(static_cast<int>(target.aim_key[i]) - k[i]);
    *cells_visited += steps_left;  // corrected on return by what is left
    // Branch-free form of castRay's step (same choice of axis on ties: the first of x, y, z
    // whose t_max is strictly smallest in castRay's comparison order).
    double t0 = t_max[0], t1 = t_max[1], t2 = t_max[2];
    while (steps_left-- > 0) {
      const bool lt01 = t0 < t1;
      const bool x = lt01 & (t0 < t2);
      const bool y = !lt01 & (t1 < t2);
      const bool z = !(x | y);
      const double t_enter = x ? t0 : (y ? t1 : t2);
      if (t_enter >= stop_t) {
        *cells_visited -= steps_left + 1;
        return true;
      }
      k[0] += x ? step[0] : 0;
      k[1] += y ? step[1] : 0;
      k[2] += z ? step[2] : 0;
      index += (x ? index_step[0] : 0) + (y ? index_step[1] : 0) + (z ? index_step[2] : 0);
      t0 += x ? t_delta[0] : 0.0;
      t1 += y ? t_delta[1] : 0.0;
      t2 += z ? t_delta[2] : 0.0;
      if (occupied_[index]) {
        *cells_visited -= steps_left;
        const octomap::OcTreeKey hit(static_cast<octomap::key_type>(k[0]), static_cast<octomap::key_type>(k[1]),
                                     static_cast<octomap::key_type>(k[2]));
        return SeesTarget(target, hit, t_enter, ray.t_aim, res);
      }
    }
    return true;
  }

 private:
  size_t Index(int x, int y, int z) const {
    return (static_cast<size_t>(z - box_.min[2]) * dims_[1] + static_cast<size_t>(y - box_.min[1])) * dims_[0] +
           static_cast<size_t>(x - box_.min[0]);
  }

  const octomap::OcTree& tree_;
  KeyBox box_;
  int dims_[3] = {0, 0, 0};
  double inv_res_ = 10.0;
  int key_offset_ = 0;  // key of coordinate 0 (octomap's tree_max_val)
  ptrdiff_t strides_[3] = {0, 0, 0};
  std::vector<uint8_t> occupied_;
};

absl::Status ValidateInputs(const octomap::OcTree& tree, const TargetDistribution& distribution,
                            std::span<const View> views, const CameraModel& camera) {
  if (views.empty()) return absl::InvalidArgumentError("coverage: no candidate views");
  if (tree.size() == 0) return absl::InvalidArgumentError("coverage: the room's octree is empty");
  if (std::abs(tree.getResolution() - distribution.resolution_m()) > 1e-9) {
    return absl::InvalidArgumentError(absl::StrCat("coverage: octree resolution ", tree.getResolution(),
                                                   " m differs from the distribution's ", distribution.resolution_m(),
                                                   " m"));
  }
  AVS_RETURN_IF_ERROR(ValidateCameraModel(camera));
  for (size_t i = 0; i < views.size(); ++i) {
    AVS_RETURN_IF_ERROR(ValidateView(views[i], absl::StrCat("view ", i)));
    octomap::OcTreeKey key;
    if (!tree.coordToKeyChecked(views[i].x_m, views[i].y_m, views[i].z_m, key)) {
      return absl::InvalidArgumentError(absl::StrCat("view ", i, ": camera position lies outside the octree's range"));
    }
  }
  return absl::OkStatus();
}

octomap::point3d Origin(const View& v) {
  return octomap::point3d(static_cast<float>(v.x_m), static_cast<float>(v.y_m), static_cast<float>(v.z_m));
}

std::vector<uint32_t> ActiveTargets(const TargetDistribution& distribution) {
  std::vector<uint32_t> active;
  const auto cells = distribution.cells();
  for (uint32_t i = 0; i < cells.size(); ++i) {
    if (cells[i].weight > 0.0) active.push_back(i);
  }
  return active;
}

std::vector<ViewCoverage> ScoreNaive(const octomap::OcTree& tree, const TargetDistribution& distribution,
                                     std::span<const View> views, const CameraModel& camera, CoverageStats& stats) {
  const auto cells = distribution.cells();
  const std::vector<uint32_t> active = ActiveTargets(distribution);
  std::vector<ViewCoverage> out(views.size());
  for (size_t v = 0; v < views.size(); ++v) {
    const ViewFrustum frustum(views[v], camera);
    const octomap::point3d origin = Origin(views[v]);
    for (uint32_t i : active) {
      const TargetCell& c = cells[i];
      if (!frustum.Contains(c.aim_m.x(), c.aim_m.y(), c.aim_m.z())) continue;
      ++stats.frustum_targets;
      ++stats.rays_cast;
      if (VisibleByCastRay(tree, origin, c)) {
        out[v].targets.push_back(i);
        out[v].weight += c.weight;
      }
    }
  }
  return out;
}

absl::StatusOr<std::vector<ViewCoverage>> ScoreDense(const octomap::OcTree& tree,
                                                     const TargetDistribution& distribution,
                                                     std::span<const View> views, const CameraModel& camera,
                                                     CoverageStats& stats) {
  const auto cells = distribution.cells();
  const std::vector<uint32_t> active = ActiveTargets(distribution);
  // The grid spans every camera and target; a segment between two points of a box stays in it.
  KeyBox box;
  for (uint32_t i : active) {
    box.Extend(cells[i].key);
    box.Extend(cells[i].aim_key);
  }
  for (const View& v : views) {
    octomap::OcTreeKey k;
    if (tree.coordToKeyChecked(Origin(v), k)) box.Extend(k);
  }
  std::vector<ViewCoverage> out(views.size());
  if (box.empty()) return out;
  if (!box.Grow(kGridMargin)) {
    return absl::InvalidArgumentError("coverage: views or targets lie at the edge of the octree's key range");
  }
  const int64_t cells_needed =
      int64_t{box.max[0] - box.min[0] + 1} * (box.max[1] - box.min[1] + 1) * (box.max[2] - box.min[2] + 1);
  if (cells_needed > kMaxGridCells) {
    return absl::ResourceExhaustedError(absl::StrCat("coverage: views and targets span ", cells_needed,
                                                     " cells, more than the dense grid's limit ", kMaxGridCells));
  }
  const DenseOccupancy grid(tree, box);
  stats.grid_cells += grid.size();

  // Views grouped by camera position, in order of first appearance.
  absl::flat_hash_map<std::tuple<uint64_t, uint64_t, uint64_t>, size_t> group_of;
  std::vector<std::vector<size_t>> groups;
  for (size_t v = 0; v < views.size(); ++v) {
    const auto key = std::make_tuple(std::bit_cast<uint64_t>(views[v].x_m), std::bit_cast<uint64_t>(views[v].y_m),
                                     std::bit_cast<uint64_t>(views[v].z_m));
    auto [it, inserted] = group_of.try_emplace(key, groups.size());
    if (inserted) groups.emplace_back();
    groups[it->second].push_back(v);
  }

  const double min_sq = camera.min_range_m * camera.min_range_m;
  const double max_sq = camera.max_range_m * camera.max_range_m;
  const double tan_half_h = std::tan(0.5 * camera.horizontal_fov_rad);
  const double tan_half_v = tan_half_h / camera.aspect_ratio;
  // Targets within detection range of one camera position, grouped by direction bin, with their
  // offsets from the camera stored alongside for locality.
  struct InRange {
    double dx, dy, dz;  // aim point - camera position
    uint32_t target;
    int8_t visible;  // -1 not yet cast, 0 occluded, 1 visible
  };
  std::vector<InRange> in_range;
  std::vector<uint32_t> near, bin_of, hits;  // scratch
  // The active targets' aim points, compact (the scan over them runs once per camera position).
  std::vector<std::array<double, 3>> aims(active.size());
  for (size_t a = 0; a < active.size(); ++a) {
    const octomap::point3d& p = cells[active[a]].aim_m;
    aims[a] = {p.x(), p.y(), p.z()};
  }
  std::array<uint32_t, kDirectionBins + 1> bin_start{};
  for (const std::vector<size_t>& group : groups) {
    const View& first = views[group.front()];
    // Branch-free compaction: every target is written, the cursor advances only if in range.
    near.resize(active.size());
    size_t n_near = 0;
    for (size_t a = 0; a < active.size(); ++a) {
      const double dx = aims[a][0] - first.x_m, dy = aims[a][1] - first.y_m, dz = aims[a][2] - first.z_m;
      const double r2 = dx * dx + dy * dy + dz * dz;
      near[n_near] = static_cast<uint32_t>(a);
      n_near += static_cast<size_t>((r2 >= min_sq) & (r2 <= max_sq));
    }
    near.resize(n_near);
    // Counting sort by direction bin.
    bin_of.resize(n_near);
    std::array<uint32_t, kDirectionBins + 1> count{};
    for (size_t j = 0; j < n_near; ++j) {
      const auto& aim = aims[near[j]];
      const double dx = aim[0] - first.x_m, dy = aim[1] - first.y_m, dz = aim[2] - first.z_m;
      const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
      bin_of[j] = static_cast<uint32_t>(AzimuthBin(dx, dy) * kElevationBins + ElevationBin(dz / r));
      ++count[bin_of[j] + 1];
    }
    for (int b = 0; b < kDirectionBins; ++b) count[b + 1] += count[b];
    bin_start = count;
    in_range.resize(n_near);
    for (size_t j = 0; j < n_near; ++j) {
      const auto& aim = aims[near[j]];
      in_range[count[bin_of[j]]++] =
          InRange{aim[0] - first.x_m, aim[1] - first.y_m, aim[2] - first.z_m, active[near[j]], -1};
    }

    const DenseOccupancy::Camera cam = grid.MakeCamera(Origin(first));
    for (size_t v : group) {
      const ViewFrustum frustum(views[v], camera);
      const BinWindow window = FrustumBins(views[v], tan_half_h, tan_half_v);
      // Branch-free compaction of the targets in the frustum (in range already; the same
      // arithmetic as ViewFrustum::Contains).
      hits.clear();
      for (int az = window.az_lo;; az = (az + 1) % kAzimuthBins) {
        const uint32_t begin = bin_start[az * kElevationBins + window.el_lo];
        const uint32_t end = bin_start[az * kElevationBins + window.el_hi + 1];
        size_t n = hits.size();
        hits.resize(n + (end - begin));
        for (uint32_t j = begin; j < end; ++j) {
          hits[n] = j;
          n += static_cast<size_t>(frustum.WithinAngles(in_range[j].dx, in_range[j].dy, in_range[j].dz));
        }
        hits.resize(n);
        if (az == window.az_hi) break;
      }
      stats.frustum_targets += static_cast<int64_t>(hits.size());
      ViewCoverage& cov = out[v];
      for (uint32_t j : hits) {
        InRange& e = in_range[j];
        const TargetCell& c = cells[e.target];
        if (e.visible < 0) {
          ++stats.rays_cast;
          e.visible = grid.Visible(cam, c, &stats.cells_visited) ? 1 : 0;
        }
        if (e.visible == 1) {
          cov.targets.push_back(e.target);
          cov.weight += c.weight;
        }
      }
      std::sort(cov.targets.begin(), cov.targets.end());
    }
  }
  return out;
}

}  // namespace

const char* CoverageMethodName(CoverageMethod method) {
  switch (method) {
    case CoverageMethod::kNaiveCastRay:
      return "naive_cast_ray";
    case CoverageMethod::kDenseGrid:
      return "dense_grid";
  }
  return "?";
}

absl::StatusOr<std::vector<ViewCoverage>> ScoreViews(const octomap::OcTree& tree,
                                                     const TargetDistribution& distribution,
                                                     std::span<const View> views, const CameraModel& camera,
                                                     CoverageMethod method, CoverageStats* stats) {
  AVS_RETURN_IF_ERROR(ValidateInputs(tree, distribution, views, camera));
  CoverageStats local;
  CoverageStats& st = stats != nullptr ? *stats : local;
  if (method == CoverageMethod::kNaiveCastRay) return ScoreNaive(tree, distribution, views, camera, st);
  return ScoreDense(tree, distribution, views, camera, st);
}

}  // namespace avs::offboard::views
