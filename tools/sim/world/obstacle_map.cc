#include "tools/sim/world/obstacle_map.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace avs::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxCells = 4e6;

// Box-frame coordinates of a map-frame point (relative to the centre) or direction.
inline Vec2 ToBox(const Obstacle& o, Vec2 v) {
  return {o.cos_yaw * v.x + o.sin_yaw * v.y, -o.sin_yaw * v.x + o.cos_yaw * v.y};
}

// Ray parameter t ≥ 0 of the first intersection with `o`, or -1.
inline double Intersect(const Obstacle& o, Vec2 origin, Vec2 dir) {
  if (!o.is_box) {
    const Vec2 e = o.b - o.a;
    const double denom = Cross(dir, e);
    if (std::fabs(denom) < 1e-14) return -1.0;  // parallel: grazing rays see nothing
    const Vec2 ao = o.a - origin;
    const double t = Cross(ao, e) / denom;
    const double u = Cross(ao, dir) / denom;
    if (t < 0.0 || u < -1e-9 || u > 1.0 + 1e-9) return -1.0;
    return t;
  }
  const Vec2 lo = ToBox(o, origin - o.a);
  const Vec2 ld = ToBox(o, dir);
  double t_near = -kInf, t_far = kInf;
  const double l[2] = {lo.x, lo.y}, d[2] = {ld.x, ld.y}, h[2] = {o.b.x, o.b.y};
  for (int k = 0; k < 2; ++k) {
    if (std::fabs(d[k]) < 1e-15) {
      if (l[k] < -h[k] || l[k] > h[k]) return -1.0;
      continue;
    }
    double t1 = (-h[k] - l[k]) / d[k], t2 = (h[k] - l[k]) / d[k];
    if (t1 > t2) std::swap(t1, t2);
    t_near = std::fmax(t_near, t1);
    t_far = std::fmin(t_far, t2);
  }
  if (t_near > t_far || t_far < 0.0) return -1.0;
  return std::fmax(t_near, 0.0);
}

inline double Distance(const Obstacle& o, Vec2 p) {
  if (!o.is_box) return PointSegmentDistance(p, o.a, o.b);
  const Vec2 q = ToBox(o, p - o.a);
  const double dx = std::fmax(std::fabs(q.x) - o.b.x, 0.0);
  const double dy = std::fmax(std::fabs(q.y) - o.b.y, 0.0);
  return std::hypot(dx, dy);
}

inline Vec2 BoxCorner(const Obstacle& o, double sx, double sy) {
  const Vec2 local{sx * o.b.x, sy * o.b.y};
  return {o.a.x + o.cos_yaw * local.x - o.sin_yaw * local.y,
          o.a.y + o.sin_yaw * local.x + o.cos_yaw * local.y};
}

inline double SegmentDistance(const Obstacle& o, Vec2 a, Vec2 b) {
  if (!o.is_box) return SegmentSegmentDistance(a, b, o.a, o.b);
  const double len = Norm(b - a);
  if (len < 1e-12) return Distance(o, a);
  const double t = Intersect(o, a, (1.0 / len) * (b - a));
  if (t >= 0.0 && t <= len) return 0.0;
  const Vec2 c[4] = {BoxCorner(o, -1, -1), BoxCorner(o, 1, -1), BoxCorner(o, 1, 1), BoxCorner(o, -1, 1)};
  double best = kInf;
  for (int k = 0; k < 4; ++k) best = std::fmin(best, SegmentSegmentDistance(a, b, c[k], c[(k + 1) % 4]));
  return best;
}

}  // namespace

Obstacle Obstacle::Segment(ObstacleKind kind, int32_t source, Vec2 a, Vec2 b, double z_min_m, double z_max_m) {
  Obstacle o;
  o.kind = kind;
  o.is_box = false;
  o.a = a;
  o.b = b;
  o.z_min_m = z_min_m;
  o.z_max_m = z_max_m;
  o.source = source;
  return o;
}

Obstacle Obstacle::Box(ObstacleKind kind, int32_t source, const Pose2& X_map_box, double size_x_m,
                       double size_y_m, double z_min_m, double z_max_m) {
  Obstacle o;
  o.kind = kind;
  o.is_box = true;
  o.a = X_map_box.p;
  o.b = {0.5 * size_x_m, 0.5 * size_y_m};
  o.cos_yaw = std::cos(X_map_box.yaw_rad);
  o.sin_yaw = std::sin(X_map_box.yaw_rad);
  o.z_min_m = z_min_m;
  o.z_max_m = z_max_m;
  o.source = source;
  return o;
}

Box2 Obstacle::Bounds() const {
  Box2 box;
  if (!is_box) {
    box.Extend(a);
    box.Extend(b);
    return box;
  }
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) box.Extend(BoxCorner(*this, sx, sy));
  }
  return box;
}

ObstacleMap::ObstacleMap(std::vector<Obstacle> obstacles, int door_count, const Options& options)
    : obstacles_(std::move(obstacles)),
      door_open_(static_cast<size_t>(door_count), 1),
      cell_m_(options.cell_size_m),
      inv_cell_(1.0 / options.cell_size_m) {
  assert(options.cell_size_m > 0);
  for (const Obstacle& o : obstacles_) {
    const Box2 b = o.Bounds();
    bounds_.Extend(b.min);
    bounds_.Extend(b.max);
    assert(o.kind != ObstacleKind::kDoor || (o.source >= 0 && o.source < door_count));
  }
  if (obstacles_.empty()) return;
  // A small margin keeps obstacles on the outer boundary strictly inside.
  bounds_.min = bounds_.min - Vec2{1e-6, 1e-6};
  bounds_.max = bounds_.max + Vec2{1e-6, 1e-6};
  // Huge worlds get coarser cells rather than unbounded memory.
  const double area = (bounds_.max.x - bounds_.min.x + cell_m_) * (bounds_.max.y - bounds_.min.y + cell_m_);
  if (area / (cell_m_ * cell_m_) > kMaxCells) {
    cell_m_ = std::sqrt(area / kMaxCells);
    inv_cell_ = 1.0 / cell_m_;
  }
  nx_ = std::max(1, static_cast<int>(std::ceil((bounds_.max.x - bounds_.min.x) * inv_cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil((bounds_.max.y - bounds_.min.y) * inv_cell_)));
  bounds_.max = bounds_.min + Vec2{nx_ * cell_m_, ny_ * cell_m_};

  std::vector<int32_t> count(static_cast<size_t>(nx_) * ny_ + 1, 0);
  auto for_cells = [&](const Obstacle& o, auto&& fn) {
    int x0, y0, x1, y1;
    if (!CellRange(o.Bounds(), &x0, &y0, &x1, &y1)) return;
    for (int iy = y0; iy <= y1; ++iy) {
      for (int ix = x0; ix <= x1; ++ix) fn(static_cast<size_t>(iy) * nx_ + ix);
    }
  };
  for (const Obstacle& o : obstacles_) for_cells(o, [&](size_t c) { ++count[c + 1]; });
  for (size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
  cell_start_ = count;
  cell_items_.resize(static_cast<size_t>(count.back()));
  for (size_t i = 0; i < obstacles_.size(); ++i) {
    for_cells(obstacles_[i], [&](size_t c) { cell_items_[static_cast<size_t>(count[c]++)] = static_cast<int32_t>(i); });
  }
}

void ObstacleMap::SetDoorOpen(int door, bool open) { door_open_.at(static_cast<size_t>(door)) = open ? 1 : 0; }

bool ObstacleMap::Active(const Obstacle& o, HeightBand band) const {
  if (o.z_min_m > band.z_max_m || o.z_max_m < band.z_min_m) return false;
  return o.kind != ObstacleKind::kDoor || door_open_[static_cast<size_t>(o.source)] == 0;
}

bool ObstacleMap::CellRange(const Box2& box, int* x0, int* y0, int* x1, int* y1) const {
  if (nx_ == 0 || !box.Overlaps(bounds_)) return false;
  auto cell = [&](double v, double origin, int n) {
    return std::clamp(static_cast<int>(std::floor((v - origin) * inv_cell_)), 0, n - 1);
  };
  *x0 = cell(box.min.x, bounds_.min.x, nx_);
  *x1 = cell(box.max.x, bounds_.min.x, nx_);
  *y0 = cell(box.min.y, bounds_.min.y, ny_);
  *y1 = cell(box.max.y, bounds_.min.y, ny_);
  return true;
}

template <typename Fn>
std::optional<int32_t> ObstacleMap::FirstInBox(const Box2& box, HeightBand band, Fn&& hit) const {
  int x0, y0, x1, y1;
  if (!CellRange(box, &x0, &y0, &x1, &y1)) return std::nullopt;
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      const size_t c = static_cast<size_t>(iy) * nx_ + ix;
      for (int32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        const int32_t i = cell_items_[static_cast<size_t>(k)];
        const Obstacle& o = obstacles_[static_cast<size_t>(i)];
        if (Active(o, band) && hit(o)) return i;
      }
    }
  }
  return std::nullopt;
}

std::optional<RayHit> ObstacleMap::CastRay(Vec2 origin, Vec2 dir, double max_range_m, HeightBand band) const {
  if (nx_ == 0 || !(max_range_m >= 0.0)) return std::nullopt;
  // Clip the ray to the grid.
  double t0 = 0.0, t1 = max_range_m;
  const double o[2] = {origin.x, origin.y}, d[2] = {dir.x, dir.y};
  const double lo[2] = {bounds_.min.x, bounds_.min.y}, hi[2] = {bounds_.max.x, bounds_.max.y};
  for (int k = 0; k < 2; ++k) {
    if (std::fabs(d[k]) < 1e-15) {
      if (o[k] < lo[k] || o[k] > hi[k]) return std::nullopt;
      continue;
    }
    double ta = (lo[k] - o[k]) / d[k], tb = (hi[k] - o[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::fmax(t0, ta);
    t1 = std::fmin(t1, tb);
  }
  if (t0 > t1) return std::nullopt;

  const Vec2 start = origin + t0 * dir;
  int ix = std::clamp(static_cast<int>(std::floor((start.x - lo[0]) * inv_cell_)), 0, nx_ - 1);
  int iy = std::clamp(static_cast<int>(std::floor((start.y - lo[1]) * inv_cell_)), 0, ny_ - 1);
  const int step_x = dir.x > 0 ? 1 : -1;
  const int step_y = dir.y > 0 ? 1 : -1;
  const double dt_x = std::fabs(dir.x) > 1e-15 ? cell_m_ / std::fabs(dir.x) : kInf;
  const double dt_y = std::fabs(dir.y) > 1e-15 ? cell_m_ / std::fabs(dir.y) : kInf;
  double next_x = std::fabs(dir.x) > 1e-15 ? (lo[0] + (ix + (dir.x > 0 ? 1 : 0)) * cell_m_ - origin.x) / dir.x : kInf;
  double next_y = std::fabs(dir.y) > 1e-15 ? (lo[1] + (iy + (dir.y > 0 ? 1 : 0)) * cell_m_ - origin.y) / dir.y : kInf;

  double best = kInf;
  int32_t best_i = -1;
  for (;;) {
    const size_t c = static_cast<size_t>(iy) * nx_ + ix;
    for (int32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
      const int32_t i = cell_items_[static_cast<size_t>(k)];
      const Obstacle& ob = obstacles_[static_cast<size_t>(i)];
      if (!Active(ob, band)) continue;
      const double t = Intersect(ob, origin, dir);
      if (t >= 0.0 && t <= max_range_m && t < best) {
        best = t;
        best_i = i;
      }
    }
    const double t_exit = std::fmin(next_x, next_y);
    if (best <= t_exit || t_exit > t1) break;
    if (next_x < next_y) {
      ix += step_x;
      next_x += dt_x;
      if (ix < 0 || ix >= nx_) break;
    } else {
      iy += step_y;
      next_y += dt_y;
      if (iy < 0 || iy >= ny_) break;
    }
  }
  if (best_i < 0) return std::nullopt;
  return RayHit{best, best_i};
}

bool ObstacleMap::SegmentBlocked(Vec2 a, Vec2 b, HeightBand band) const {
  const double len = Norm(b - a);
  if (len < 1e-12) return CircleCollision(a, 1e-9, band).has_value();
  return CastRay(a, (1.0 / len) * (b - a), len, band).has_value();
}

double ObstacleMap::DistanceToNearest(Vec2 p, HeightBand band, double max_distance_m) const {
  double best = max_distance_m;
  if (nx_ == 0) return best;
  const int cx = static_cast<int>(std::floor((p.x - bounds_.min.x) * inv_cell_));
  const int cy = static_cast<int>(std::floor((p.y - bounds_.min.y) * inv_cell_));
  auto visit = [&](int ix, int iy) {
    if (ix < 0 || ix >= nx_ || iy < 0 || iy >= ny_) return;
    const size_t c = static_cast<size_t>(iy) * nx_ + ix;
    for (int32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
      const Obstacle& o = obstacles_[static_cast<size_t>(cell_items_[static_cast<size_t>(k)])];
      if (Active(o, band)) best = std::fmin(best, Distance(o, p));
    }
  };
  for (int k = 0;; ++k) {
    // Cells in ring k (Chebyshev distance k from p's cell) are at least (k-1) cells away.
    if ((k - 1) * cell_m_ >= best) break;
    if (cx - k < 0 && cx + k >= nx_ && cy - k < 0 && cy + k >= ny_) break;  // ring outside the grid
    if (k == 0) {
      visit(cx, cy);
      continue;
    }
    for (int ix = cx - k; ix <= cx + k; ++ix) {
      visit(ix, cy - k);
      visit(ix, cy + k);
    }
    for (int iy = cy - k + 1; iy <= cy + k - 1; ++iy) {
      visit(cx - k, iy);
      visit(cx + k, iy);
    }
  }
  return best;
}

std::optional<int32_t> ObstacleMap::CircleCollision(Vec2 c, double r, HeightBand band) const {
  Box2 box;
  box.Extend(c - Vec2{r, r});
  box.Extend(c + Vec2{r, r});
  return FirstInBox(box, band, [&](const Obstacle& o) { return Distance(o, c) < r; });
}

std::optional<int32_t> ObstacleMap::CapsuleCollision(Vec2 a, Vec2 b, double r, HeightBand band) const {
  Box2 box;
  box.Extend(a);
  box.Extend(b);
  box.min = box.min - Vec2{r, r};
  box.max = box.max + Vec2{r, r};
  return FirstInBox(box, band, [&](const Obstacle& o) { return SegmentDistance(o, a, b) < r; });
}

}  // namespace avs::sim
