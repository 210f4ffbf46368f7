#include "offboard/mapping/scan_matcher.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace avs::offboard::mapping {
namespace {

// Solves the 3×3 system A x = b; false if A is singular.
bool Solve3(const Matrix3& A, const std::array<double, 3>& b, std::array<double, 3>* x) {
  Matrix3 inverse;
  if (!Invert(A, &inverse)) return false;
  for (int r = 0; r < 3; ++r) (*x)[r] = inverse[3 * r] * b[0] + inverse[3 * r + 1] * b[1] + inverse[3 * r + 2] * b[2];
  return true;
}

double Huber(double r, double delta) {
  const double a = std::fabs(r);
  return a <= delta ? 0.5 * r * r : delta * (a - 0.5 * delta);
}

}  // namespace

const char* MatchOutcomeName(MatchOutcome outcome) {
  switch (outcome) {
    case MatchOutcome::kMatched:
      return "matched";
    case MatchOutcome::kLowScore:
      return "low_score";
    case MatchOutcome::kNoOverlap:
      return "no_overlap";
  }
  return "unknown";
}

absl::Status ValidateScanMatcherOptions(const ScanMatcherOptions& o) {
  auto bad = [](const std::string& field, double v, const std::string& expected) {
    return absl::InvalidArgumentError(
        absl::StrFormat("scan matcher options: %s: expected %s, got %g", field, expected, v));
  };
  if (!std::isfinite(o.linear_window_m) || o.linear_window_m < 0 || o.linear_window_m > 5) {
    return bad("linear_window_m", o.linear_window_m, "a number in [0, 5]");
  }
  if (!std::isfinite(o.angular_window_rad) || o.angular_window_rad < 0 || o.angular_window_rad > std::numbers::pi) {
    return bad("angular_window_rad", o.angular_window_rad, "a number in [0, pi]");
  }
  if (o.branch_depth < 0 || o.branch_depth > 8) return bad("branch_depth", o.branch_depth, "an integer in [0, 8]");
  if (!std::isfinite(o.score_sigma_m) || !(o.score_sigma_m > 0)) return bad("score_sigma_m", o.score_sigma_m, "> 0");
  if (!std::isfinite(o.max_distance_m) || !(o.max_distance_m > 0) || o.max_distance_m > 5) {
    return bad("max_distance_m", o.max_distance_m, "a number in (0, 5]");
  }
  if (!std::isfinite(o.min_score) || o.min_score < 0 || o.min_score > 1)
    return bad("min_score", o.min_score, "a number in [0, 1]");
  if (o.min_points < 1) return bad("min_points", o.min_points, ">= 1");
  if (std::isnan(o.max_range_m) || !(o.max_range_m > 0)) return bad("max_range_m", o.max_range_m, "> 0");
  if (o.max_iterations < 0 || o.max_iterations > 1000)
    return bad("max_iterations", o.max_iterations, "an integer in [0, 1000]");
  if (!std::isfinite(o.huber_delta_m) || !(o.huber_delta_m > 0)) return bad("huber_delta_m", o.huber_delta_m, "> 0");
  if (!std::isfinite(o.translation_prior_weight) || o.translation_prior_weight < 0) {
    return bad("translation_prior_weight", o.translation_prior_weight, ">= 0");
  }
  if (!std::isfinite(o.rotation_prior_weight) || o.rotation_prior_weight < 0) {
    return bad("rotation_prior_weight", o.rotation_prior_weight, ">= 0");
  }
  return absl::OkStatus();
}

absl::StatusOr<ScanMatcher> ScanMatcher::Create(const ScanMatcherOptions& options) {
  if (absl::Status s = ValidateScanMatcherOptions(options); !s.ok()) return s;
  return ScanMatcher(options);
}

double ScanMatcher::Surfel::DistanceTo(Vec2 p, double* beyond_end) const {
  const Vec2 d = p - mean;
  const double along = std::max(0.0, std::fabs(Dot(d, tangent)) - half_length);
  const double across = d.x * tangent.y - d.y * tangent.x;
  *beyond_end = half_length > 0.0 ? along : 0.0;
  return std::sqrt(along * along + across * across);
}

// A surfel per occupied cell: a segment through the cell's hit mean along the
// principal direction of the hit means of the occupied cells within kReach
// cells, when those lie on a line (smaller eigenvalue below 15 % of the
// larger), long enough to reach halfway to its neighbours; else just the mean
// (a post, a corner). Distances to surfels are distances to the surface rather
// than to points a cell or more apart. That matters most on walls seen at a
// grazing angle, whose returns lie farther apart than a cell: measured to the
// points, each new return is drawn to the old return of the same ray one scan
// earlier — i.e. back along the robot's motion — and the robot lags in
// corridors.
void ScanMatcher::BuildSurfels(const OccupancyGrid& grid, CellIndex window_min) {
  const int w = width_, h = height_;
  surfels_.resize(static_cast<size_t>(w) * static_cast<size_t>(h));
  means_.resize(surfels_.size());
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (source_[i]) means_[i] = grid.HitMean({window_min.x + x, window_min.y + y});
    }
  }
  constexpr int kReach = 4;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (!source_[i]) continue;
      Surfel& s = surfels_[i];
      s.mean = means_[i];
      s.tangent = {1.0, 0.0};
      s.half_length = 0.0;
      Vec2 sum;
      int count = 0;
      double sxx = 0, sxy = 0, syy = 0;
      for (int dy = -kReach; dy <= kReach; ++dy) {
        for (int dx = -kReach; dx <= kReach; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
          const size_t j = static_cast<size_t>(ny) * w + nx;
          if (!source_[j]) continue;
          const Vec2 m = means_[j] - s.mean;
          sum = sum + m;
          sxx += m.x * m.x;
          sxy += m.x * m.y;
          syy += m.y * m.y;
          ++count;
        }
      }
      if (count < 3) continue;
      const Vec2 c = (1.0 / count) * sum;
      sxx = sxx / count - c.x * c.x;
      sxy = sxy / count - c.x * c.y;
      syy = syy / count - c.y * c.y;
      const double mid = 0.5 * (sxx + syy), diff = std::hypot(0.5 * (sxx - syy), sxy);
      const double large = mid + diff, small = mid - diff;
      if (!(large > 0) || small > 0.15 * large) continue;
      const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
      s.tangent = {std::cos(angle), std::sin(angle)};
      // Mean spacing of the means along the line.
      double lo = 0.0, hi = 0.0;
      for (int dy = -kReach; dy <= kReach; ++dy) {
        for (int dx = -kReach; dx <= kReach; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= w || ny >= h || !source_[static_cast<size_t>(ny) * w + nx]) continue;
          const double t = Dot(means_[static_cast<size_t>(ny) * w + nx] - s.mean, s.tangent);
          lo = std::min(lo, t);
          hi = std::max(hi, t);
        }
      }
      s.half_length = std::max(0.75 * resolution_m_, 0.6 * (hi - lo) / (count - 1));
    }
  }
}

void ScanMatcher::BuildFields(const OccupancyGrid& grid, CellIndex window_min, int w, int h) {
  width_ = w;
  height_ = h;
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
  source_.assign(n, 0);
  const CellBox& b = grid.bounds();
  const float occupied = static_cast<float>(Logit(grid.options().occupied_probability));
  const std::vector<float>& log_odds = grid.log_odds();
  const std::vector<uint8_t>& observed = grid.observed();
  for (int y = 0; y < h; ++y) {
    const int gy = window_min.y + y;
    if (gy < b.min.y || gy >= b.max.y) continue;
    const int x0 = std::max(0, b.min.x - window_min.x), x1 = std::min(w, b.max.x - window_min.x);
    if (x0 >= x1) continue;
    const size_t row = static_cast<size_t>(grid.Index({window_min.x + x0, gy}));
    for (int x = x0; x < x1; ++x) {
      const size_t g = row + static_cast<size_t>(x - x0);
      source_[static_cast<size_t>(y) * w + x] = observed[g] && log_odds[g] > occupied;  // CellState::kOccupied
    }
  }
  // Nearest occupied cell by centre (one cell of slack for the surfels below).
  const double max_cells = options_.max_distance_m / resolution_m_ + 1.5;
  const float cap_sq = static_cast<float>(max_cells * max_cells);
  transform_.Compute(w, h, source_, cap_sq, &squared_, &nearest_);
  BuildSurfels(grid, window_min);

  const int levels = options_.branch_depth + 1;
  score_levels_.resize(static_cast<size_t>(levels));
  distance_m_.resize(n);
  beyond_end_.assign(n, 0);
  std::vector<float>& s0 = score_levels_[0];
  s0.resize(n);
  const double inv_two_sigma_sq = 1.0 / (2.0 * options_.score_sigma_m * options_.score_sigma_m);
  for (size_t i = 0; i < n; ++i) {
    double d = options_.max_distance_m;
    double beyond = 0.0;
    if (nearest_[i] >= 0 && squared_[i] < cap_sq) {
      // The nearest surfel is on the nearest cell or, close to the surface, one
      // next to it; farther out the nearest cell's own surfel is close enough.
      const int k = nearest_[i];
      const int kx = k % w, ky = k / w;
      const Vec2 c = window_origin_m_ + resolution_m_ * Vec2{static_cast<double>(i % static_cast<size_t>(w)) + 0.5,
                                                             static_cast<double>(i / static_cast<size_t>(w)) + 0.5};
      const int reach = squared_[i] <= 4.0f ? 1 : 0;
      for (int dy = -reach; dy <= reach; ++dy) {
        for (int dx = -reach; dx <= reach; ++dx) {
          const int x = kx + dx, y = ky + dy;
          if (x < 0 || y < 0 || x >= w || y >= h || !source_[static_cast<size_t>(y) * w + x]) continue;
          double b = 0.0;
          const double dk = surfels_[static_cast<size_t>(y) * w + x].DistanceTo(c, &b);
          if (dk < d) {
            d = dk;
            beyond = b;
          }
        }
      }
    }
    distance_m_[i] = static_cast<float>(d);
    beyond_end_[i] = d < options_.max_distance_m && beyond > 0.5 * resolution_m_;
    s0[i] = d >= options_.max_distance_m ? 0.0f : static_cast<float>(std::exp(-d * d * inv_two_sigma_sq));
  }
  // Level h holds the maximum of level 0 over [x, x + 2^h) × [y, y + 2^h), by doubling.
  for (int level = 1; level < levels; ++level) {
    const std::vector<float>& prev = score_levels_[static_cast<size_t>(level - 1)];
    std::vector<float>& cur = score_levels_[static_cast<size_t>(level)];
    cur.resize(n);
    const int s = 1 << (level - 1);
    auto at = [&](int x, int y) { return x < w && y < h ? prev[static_cast<size_t>(y) * w + x] : 0.0f; };
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        cur[static_cast<size_t>(y) * w + x] = std::max({at(x, y), at(x + s, y), at(x, y + s), at(x + s, y + s)});
      }
    }
  }
}

float ScanMatcher::ScoreCandidate(int level, const Candidate& c) const {
  const std::vector<int>& cells = rotated_cells_[static_cast<size_t>(c.rotation)];
  const float* field = score_levels_[static_cast<size_t>(level)].data();
  float sum = 0.0f;
  for (size_t i = 0; i + 1 < cells.size(); i += 2) {
    const int x = cells[i] + c.dx, y = cells[i + 1] + c.dy;
    if (x < 0 || y < 0 || x >= width_ || y >= height_) continue;
    sum += field[static_cast<size_t>(y) * width_ + x];
  }
  return sum;
}

// Hess et al. 2016, Algorithm 3 (DFS branch and bound, children visited best-first).
ScanMatcher::Candidate ScanMatcher::BranchAndBound(int linear_cells) {
  const int top = options_.branch_depth;
  const int step = 1 << top;
  std::vector<Candidate> roots;
  for (int r = 0; r < static_cast<int>(rotated_cells_.size()); ++r) {
    for (int dx = -linear_cells; dx <= linear_cells; dx += step) {
      for (int dy = -linear_cells; dy <= linear_cells; dy += step) {
        Candidate c{r, dx, dy, 0.0f};
        c.score = ScoreCandidate(top, c);
        ++candidates_scored_;
        roots.push_back(c);
      }
    }
  }
  auto by_score = [](const Candidate& a, const Candidate& b) { return a.score > b.score; };
  std::sort(roots.begin(), roots.end(), by_score);
  Candidate best{rotations_, 0, 0, -1.0f};
  std::function<void(const std::vector<Candidate>&, int)> search = [&](const std::vector<Candidate>& list, int level) {
    for (const Candidate& c : list) {
      if (c.score <= best.score) return;  // sorted: nothing later can beat best
      if (level == 0) {
        best = c;
        continue;
      }
      const int half = 1 << (level - 1);
      std::vector<Candidate> children;
      children.reserve(4);
      for (int ox : {0, half}) {
        for (int oy : {0, half}) {
          Candidate child{c.rotation, c.dx + ox, c.dy + oy, 0.0f};
          if (child.dx > linear_cells || child.dy > linear_cells) continue;
          child.score = ScoreCandidate(level - 1, child);
          ++candidates_scored_;
          children.push_back(child);
        }
      }
      std::sort(children.begin(), children.end(), by_score);
      search(children, level - 1);
    }
  };
  search(roots, top);
  return best;
}

double ScanMatcher::DistanceAt(Vec2 p, Vec2* gradient) const {
  // Bicubic (Catmull–Rom) between cell centres; centre of window cell (i, j) is
  // at u = (i, j). Unlike bilinear interpolation this has a unique minimum
  // inside walls two cells thick (a wall on a cell boundary), where the cell
  // values are flat.
  const double ux = (p.x - window_origin_m_.x) / resolution_m_ - 0.5;
  const double uy = (p.y - window_origin_m_.y) / resolution_m_ - 0.5;
  const double fx0 = std::floor(ux), fy0 = std::floor(uy);
  if (!(fx0 >= 1 && fy0 >= 1 && fx0 + 2 < width_ && fy0 + 2 < height_)) {
    *gradient = {};
    return options_.max_distance_m;
  }
  const int i = static_cast<int>(fx0), j = static_cast<int>(fy0);
  const double tx = ux - fx0, ty = uy - fy0;
  // Catmull–Rom weights and their derivatives for offsets -1, 0, 1, 2.
  auto weights = [](double t, double w[4], double dw[4]) {
    const double t2 = t * t, t3 = t2 * t;
    w[0] = 0.5 * (-t3 + 2 * t2 - t);
    w[1] = 0.5 * (3 * t3 - 5 * t2 + 2);
    w[2] = 0.5 * (-3 * t3 + 4 * t2 + t);
    w[3] = 0.5 * (t3 - t2);
    dw[0] = 0.5 * (-3 * t2 + 4 * t - 1);
    dw[1] = 0.5 * (9 * t2 - 10 * t);
    dw[2] = 0.5 * (-9 * t2 + 8 * t + 1);
    dw[3] = 0.5 * (3 * t2 - 2 * t);
  };
  double wx[4], dwx[4], wy[4], dwy[4];
  weights(tx, wx, dwx);
  weights(ty, wy, dwy);
  double value = 0.0, gx = 0.0, gy = 0.0;
  for (int b = 0; b < 4; ++b) {
    const float* row = distance_m_.data() + static_cast<size_t>(j - 1 + b) * width_ + (i - 1);
    double r = 0.0, dr = 0.0;
    for (int a = 0; a < 4; ++a) {
      r += wx[a] * row[a];
      dr += dwx[a] * row[a];
    }
    value += wy[b] * r;
    gx += wy[b] * dr;
    gy += dwy[b] * r;
  }
  gradient->x = gx / resolution_m_;
  gradient->y = gy / resolution_m_;
  return value;
}

double ScanMatcher::ScoreAt(const Pose2& X) const {
  const double inv_two_sigma_sq = 1.0 / (2.0 * options_.score_sigma_m * options_.score_sigma_m);
  double sum = 0.0;
  Vec2 unused;
  for (const Vec2& p : points_) {
    const double d = DistanceAt(X * p, &unused);
    sum += d >= options_.max_distance_m ? 0.0 : std::exp(-d * d * inv_two_sigma_sq);
  }
  return points_.empty() ? 0.0 : sum / static_cast<double>(points_.size());
}

// Levenberg–Marquardt on Σ huber(d(T p_i)) + prior (see the header comment).
double ScanMatcher::Refine(const Pose2& X0, const Matrix3& W, Pose2* X, int* iterations, Matrix3* data_hessian) const {
  const double delta = options_.huber_delta_m;
  // Cost, gradient and Gauss–Newton Hessian at T in one pass over the points.
  struct Linearisation {
    double cost = 0.0;
    Matrix3 H{};
    Matrix3 H_data{};
    std::array<double, 3> g{};
  };
  auto linearise = [&](const Pose2& T, Linearisation* out) {
    *out = {};
    const double c = std::cos(T.yaw_rad), s = std::sin(T.yaw_rad);
    for (const Vec2& p : points_) {
      Vec2 grad;
      const double r = DistanceAt(T * p, &grad);
      out->cost += Huber(r, delta);
      if (grad.x == 0.0 && grad.y == 0.0) continue;
      const double w = std::fabs(r) <= delta ? 1.0 : delta / std::fabs(r);  // IRLS weight of the Huber loss
      const double J[3] = {grad.x, grad.y, grad.x * (-s * p.x - c * p.y) + grad.y * (c * p.x - s * p.y)};
      for (int a = 0; a < 3; ++a) {
        out->g[a] += w * J[a] * r;
        for (int b = 0; b < 3; ++b) out->H[3 * a + b] += w * J[a] * J[b];
      }
    }
    out->H_data = out->H;
    const double d[3] = {T.p.x - X0.p.x, T.p.y - X0.p.y, WrapAngle(T.yaw_rad - X0.yaw_rad)};
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        out->cost += 0.5 * d[a] * W[3 * a + b] * d[b];
        out->g[a] += W[3 * a + b] * d[b];
        out->H[3 * a + b] += W[3 * a + b];
      }
    }
  };
  Linearisation current, next;
  linearise(*X, &current);
  double lambda = 1e-4;
  for (int it = 0; it < options_.max_iterations; ++it) {
    *iterations = it + 1;
    bool improved = false;
    std::array<double, 3> step{};
    while (lambda < 1e8) {
      std::array<double, 9> A = current.H;
      for (int a = 0; a < 3; ++a) A[4 * a] += lambda * current.H[4 * a];
      if (!Solve3(A, {-current.g[0], -current.g[1], -current.g[2]}, &step)) {
        lambda *= 10;
        continue;
      }
      const Pose2 candidate{{X->p.x + step[0], X->p.y + step[1]}, WrapAngle(X->yaw_rad + step[2])};
      linearise(candidate, &next);
      if (next.cost < current.cost) {
        *X = candidate;
        std::swap(current, next);
        lambda = std::max(1e-7, lambda * 0.1);
        improved = true;
        break;
      }
      lambda *= 10;
    }
    // Converged: steps below 0.1 mm and 0.1 mrad.
    if (!improved || (std::hypot(step[0], step[1]) < 1e-4 && std::fabs(step[2]) < 1e-4)) break;
  }
  *data_hessian = current.H_data;
  return current.cost;
}

MatchResult ScanMatcher::Match(const OccupancyGrid& grid, const Pose2& X_pred, const std::vector<Vec2>& points_base) {
  const double wt = options_.translation_prior_weight, wr = options_.rotation_prior_weight;
  return Match(grid, X_pred, Matrix3{wt, 0, 0, 0, wt, 0, 0, 0, wr}, points_base);
}

MatchResult ScanMatcher::Match(const OccupancyGrid& grid, const Pose2& X_pred, const Matrix3& W,
                               const std::vector<Vec2>& points_base) {
  MatchResult result;
  result.X_map_base = X_pred;
  resolution_m_ = grid.resolution_m();
  candidates_scored_ = 0;

  // Range filter and one point per cell (in the base frame), so dense returns
  // near the robot do not outweigh distant structure.
  points_.clear();
  std::vector<std::pair<int64_t, Vec2>> keyed;
  keyed.reserve(points_base.size());
  for (const Vec2& p : points_base) {
    if (!IsFinite(p) || Norm(p) > options_.max_range_m) continue;
    const int64_t kx = static_cast<int64_t>(std::floor(p.x / resolution_m_));
    const int64_t ky = static_cast<int64_t>(std::floor(p.y / resolution_m_));
    keyed.push_back({kx * 1000003 + ky, p});
  }
  std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  // Only points on observed cells at the prediction take part, as one fixed
  // set: the map says nothing about the others (see the header comment).
  double r_max = resolution_m_;
  for (size_t i = 0; i < keyed.size(); ++i) {
    if (i > 0 && keyed[i].first == keyed[i - 1].first) continue;
    ++result.points;
    const Vec2& p = keyed[i].second;
    if (!grid.Observed(grid.CellAt(X_pred * p))) continue;
    points_.push_back(p);
    r_max = std::max(r_max, Norm(p));
  }
  result.points_observed = static_cast<int>(points_.size());
  if (result.points_observed < options_.min_points) return result;

  // Window: the points' bounding box at the prediction, grown by how far any
  // candidate pose moves a point, the pyramid's reach, the field's truncation
  // and the interpolation stencil.
  const int linear_cells = static_cast<int>(std::ceil(options_.linear_window_m / resolution_m_ - 1e-9));
  Vec2 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()}, hi = -lo;
  for (const Vec2& p : points_) {
    const Vec2 q = X_pred * p;
    lo = {std::min(lo.x, q.x), std::min(lo.y, q.y)};
    hi = {std::max(hi.x, q.x), std::max(hi.y, q.y)};
  }
  const double margin = options_.linear_window_m + r_max * std::sin(std::min(options_.angular_window_rad, 1.5)) +
                        ((1 << options_.branch_depth) + 4) * resolution_m_ + options_.max_distance_m;
  const CellIndex need_min = grid.CellAt(lo - Vec2{margin, margin});
  const CellIndex need_max = grid.CellAt(hi + Vec2{margin, margin});
  // The fields depend only on the grid: reuse them while it has not changed
  // (between insertions) and they cover this scan, else build them with room to
  // spare for the next scans.
  const bool reuse = cache_.grid == &grid && cache_.revision == grid.revision() &&
                     cache_.resolution_m == resolution_m_ && need_min.x >= cache_.window_min.x &&
                     need_min.y >= cache_.window_min.y && need_max.x < cache_.window_min.x + width_ &&
                     need_max.y < cache_.window_min.y + height_;
  if (!reuse) {
    const int spare = static_cast<int>(std::ceil(kFieldCacheMarginM / resolution_m_));
    const CellIndex window_min{need_min.x - spare, need_min.y - spare};
    window_origin_m_ = grid.CellCenter(window_min) - Vec2{0.5 * resolution_m_, 0.5 * resolution_m_};
    BuildFields(grid, window_min, need_max.x - window_min.x + 1 + spare, need_max.y - window_min.y + 1 + spare);
    cache_ = {&grid, grid.revision(), resolution_m_, window_min};
    ++fields_built_;
  }
  // Drop points that lie beyond the mapped end of a wall, along it: they are
  // mostly the wall continuing where the map has not seen it yet.
  size_t kept = 0;
  for (const Vec2& p : points_) {
    const Vec2 q = X_pred * p - window_origin_m_;
    const int x = static_cast<int>(std::floor(q.x / resolution_m_));
    const int y = static_cast<int>(std::floor(q.y / resolution_m_));
    if (x >= 0 && y >= 0 && x < width_ && y < height_ && beyond_end_[static_cast<size_t>(y) * width_ + x]) continue;
    points_[kept++] = p;
  }
  points_.resize(kept);
  result.points_observed = static_cast<int>(kept);
  if (result.points_observed < options_.min_points) return result;

  // Rotations: Hess et al. eq. (7), the step that moves the farthest point by one cell.
  angle_step_rad_ = std::acos(std::clamp(1.0 - resolution_m_ * resolution_m_ / (2.0 * r_max * r_max), -1.0, 1.0));
  rotations_ =
      angle_step_rad_ > 0 ? static_cast<int>(std::ceil(options_.angular_window_rad / angle_step_rad_ - 1e-9)) : 0;
  rotated_cells_.resize(static_cast<size_t>(2 * rotations_ + 1));
  for (int k = -rotations_; k <= rotations_; ++k) {
    std::vector<int>& cells = rotated_cells_[static_cast<size_t>(k + rotations_)];
    cells.clear();
    const double yaw = X_pred.yaw_rad + k * angle_step_rad_;
    for (const Vec2& p : points_) {
      const Vec2 q = X_pred.p + Rotate(p, yaw) - window_origin_m_;
      cells.push_back(static_cast<int>(std::floor(q.x / resolution_m_)));
      cells.push_back(static_cast<int>(std::floor(q.y / resolution_m_)));
    }
  }
  const Candidate best = BranchAndBound(linear_cells);
  result.candidates_scored = candidates_scored_;
  const Pose2 X_search{X_pred.p + Vec2{best.dx * resolution_m_, best.dy * resolution_m_},
                       WrapAngle(X_pred.yaw_rad + (best.rotation - rotations_) * angle_step_rad_)};
  Pose2 X_best = X_search;
  double score = ScoreAt(X_search);
  if (options_.refine) {
    // From the search's best cell and from the prediction: the distance field
    // has ripples a cell apart along weakly constrained directions (a corridor),
    // and the prior should decide between them, not the search's tie-breaking.
    Pose2 X_refined = X_search;
    Matrix3 hessian{};
    const double cost_search = Refine(X_pred, W, &X_refined, &result.iterations, &hessian);
    if (best.dx != 0 || best.dy != 0 || best.rotation != rotations_) {
      Pose2 X_from_prediction = X_pred;
      Matrix3 hessian_pred{};
      int iterations_pred = 0;
      const double cost_pred = Refine(X_pred, W, &X_from_prediction, &iterations_pred, &hessian_pred);
      result.iterations += iterations_pred;
      if (cost_pred <= cost_search) {
        X_refined = X_from_prediction;
        hessian = hessian_pred;
      }
    }
    const double refined_score = ScoreAt(X_refined);
    // Keep the continuous optimum unless it clearly scores worse than the search's cell.
    if (refined_score >= score - 0.05) {
      X_best = X_refined;
      score = refined_score;
      result.hessian = hessian;
    }
  }
  result.score = score;
  if (score < options_.min_score) {
    result.outcome = MatchOutcome::kLowScore;
    result.hessian = {};
    return result;
  }
  result.outcome = MatchOutcome::kMatched;
  result.X_map_base = X_best;
  return result;
}

}  // namespace avs::offboard::mapping
