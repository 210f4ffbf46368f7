#include "offboard/mapping/frontiers.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>

#include "absl/strings/str_format.h"

namespace avs::offboard::mapping {
namespace {

constexpr int kDx8[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDy8[8] = {0, 0, 1, -1, 1, -1, 1, -1};

// Extent of the points along their principal axis (largest eigenvector of the
// covariance).
double PrincipalExtent(const std::vector<Vec2>& points, Vec2 centroid) {
  double sxx = 0, sxy = 0, syy = 0;
  for (const Vec2& p : points) {
    const Vec2 d = p - centroid;
    sxx += d.x * d.x;
    sxy += d.x * d.y;
    syy += d.y * d.y;
  }
  const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
  const Vec2 axis{std::cos(angle), std::sin(angle)};
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Vec2& p : points) {
    const double t = Dot(p - centroid, axis);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  return hi - lo;
}

}  // namespace

absl::Status ValidateFrontierOptions(const FrontierOptions& o) {
  if (!std::isfinite(o.min_width_m) || o.min_width_m < 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("frontier options: min_width_m: expected >= 0, got %g", o.min_width_m));
  }
  if (!std::isfinite(o.approach_max_distance_m) || o.approach_max_distance_m < 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("frontier options: approach_max_distance_m: expected >= 0, got %g", o.approach_max_distance_m));
  }
  if (!std::isfinite(o.min_unseen_area_m2) || o.min_unseen_area_m2 < 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("frontier options: min_unseen_area_m2: expected >= 0, got %g", o.min_unseen_area_m2));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<Frontier>> FindFrontiers(const OccupancyGrid& grid, const Costmap& costmap,
                                                    const ReachableCells* reach, const FrontierOptions& o) {
  if (absl::Status s = ValidateFrontierOptions(o); !s.ok()) return s;
  if (costmap.grid_revision() != grid.revision() || !(costmap.bounds().min == grid.bounds().min) ||
      !(costmap.bounds().max == grid.bounds().max)) {
    return absl::FailedPreconditionError("costmap was not built from this grid revision");
  }
  if (reach != nullptr && &reach->costmap() != &costmap) {
    return absl::FailedPreconditionError("travel cost map was not computed on this costmap");
  }
  const CellBox& b = grid.bounds();
  const int w = b.width(), h = b.height();
  const std::vector<CellState>& states = costmap.states();
  auto state = [&](int x, int y) {
    return x < 0 || y < 0 || x >= w || y >= h ? CellState::kUnknown : states[static_cast<size_t>(y * w + x)];
  };
  // What lies beyond a frontier is space the laser never saw. A cell it saw with evidence
  // too mixed to call free or occupied (a wall face on a cell boundary, range noise) is
  // not: it would put placeholders looking into walls.
  auto unseen = [&](int x, int y) { return !grid.Observed({b.min.x + x, b.min.y + y}); };
  std::vector<uint8_t> frontier(static_cast<size_t>(w) * h, 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (state(x, y) != CellState::kFree) continue;
      frontier[static_cast<size_t>(y * w + x)] =
          unseen(x + 1, y) || unseen(x - 1, y) || unseen(x, y + 1) || unseen(x, y - 1);
    }
  }

  std::vector<Frontier> out;
  std::vector<uint8_t> labelled(frontier.size(), 0);
  std::vector<int> stack;
  std::vector<Vec2> points;
  // Approach search scratch: geodesic distance through free cells.
  std::vector<double> dist(frontier.size(), std::numeric_limits<double>::infinity());
  std::vector<int> touched;
  const double r = grid.resolution_m();
  // Enclosed-pocket scratch: unseen cells flood-filled from one cluster.
  const size_t pocket_limit = static_cast<size_t>(std::ceil(o.min_unseen_area_m2 / (r * r)));
  std::vector<uint8_t> in_pocket(frontier.size(), 0);
  std::vector<int> pocket;
  // True if the unseen cells 4-adjacent to `cells` form, with the unseen cells
  // 4-connected to them, fewer than pocket_limit cells, none outside the grid's bounds.
  auto enclosed_small_pocket = [&](const std::vector<CellIndex>& cells) {
    if (pocket_limit == 0) return false;
    pocket.clear();
    bool open_or_large = false;
    auto visit = [&](int x, int y) {
      if (x < 0 || y < 0 || x >= w || y >= h) {
        open_or_large = true;  // beyond what the grid holds: unbounded
        return;
      }
      const int j = y * w + x;
      if (in_pocket[static_cast<size_t>(j)] || !unseen(x, y)) return;
      in_pocket[static_cast<size_t>(j)] = 1;
      pocket.push_back(j);
      if (pocket.size() >= pocket_limit) open_or_large = true;
    };
    for (const CellIndex& c : cells) {
      const int x = c.x - b.min.x, y = c.y - b.min.y;
      for (int k = 0; k < 4 && !open_or_large; ++k) visit(x + kDx8[k], y + kDy8[k]);
    }
    for (size_t next = 0; next < pocket.size() && !open_or_large; ++next) {
      const int x = pocket[next] % w, y = pocket[next] / w;
      for (int k = 0; k < 4 && !open_or_large; ++k) visit(x + kDx8[k], y + kDy8[k]);
    }
    for (int j : pocket) in_pocket[static_cast<size_t>(j)] = 0;
    return !open_or_large;
  };
  for (int start = 0; start < static_cast<int>(frontier.size()); ++start) {
    if (!frontier[static_cast<size_t>(start)] || labelled[static_cast<size_t>(start)]) continue;
    Frontier f;
    points.clear();
    stack = {start};
    labelled[static_cast<size_t>(start)] = 1;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const CellIndex c{b.min.x + i % w, b.min.y + i / w};
      f.cells.push_back(c);
      points.push_back(grid.CellCenter(c));
      for (int k = 0; k < 8; ++k) {
        const int nx = i % w + kDx8[k], ny = i / w + kDy8[k];
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
        const int j = ny * w + nx;
        if (frontier[static_cast<size_t>(j)] && !labelled[static_cast<size_t>(j)]) {
          labelled[static_cast<size_t>(j)] = 1;
          stack.push_back(j);
        }
      }
    }
    f.cell_count = static_cast<int>(f.cells.size());
    for (const Vec2& p : points) f.centroid = f.centroid + (1.0 / f.cell_count) * p;
    f.width_m = PrincipalExtent(points, f.centroid) + r;
    if (f.width_m < o.min_width_m) continue;
    if (enclosed_small_pocket(f.cells)) continue;

    // The cluster cell nearest the centroid seeds a Dijkstra through free cells.
    size_t seed = 0;
    for (size_t k = 1; k < points.size(); ++k) {
      if (Norm(points[k] - f.centroid) < Norm(points[seed] - f.centroid)) seed = k;
    }
    f.approach_point = f.centroid;
    using Entry = std::pair<double, int>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
    const int seed_index = costmap.Index(f.cells[seed]);
    dist[static_cast<size_t>(seed_index)] = 0.0;
    touched = {seed_index};
    open.push({0.0, seed_index});
    while (!open.empty()) {
      const auto [d, i] = open.top();
      open.pop();
      if (d > dist[static_cast<size_t>(i)]) continue;
      const CellIndex c = costmap.CellOf(i);
      const bool reachable = reach == nullptr || reach->Reachable(c);
      if (costmap.Traversable(c) && reachable) {
        f.has_approach = true;
        f.approach_point = costmap.CellCenter(c);
        break;
      }
      for (int k = 0; k < 8; ++k) {
        const int nx = i % w + kDx8[k], ny = i / w + kDy8[k];
        if (state(nx, ny) != CellState::kFree) continue;
        const int j = ny * w + nx;
        const double nd = d + (k >= 4 ? std::sqrt(2.0) : 1.0) * r;
        if (nd > o.approach_max_distance_m || nd >= dist[static_cast<size_t>(j)]) continue;
        dist[static_cast<size_t>(j)] = nd;
        touched.push_back(j);
        open.push({nd, j});
      }
    }
    for (int i : touched) dist[static_cast<size_t>(i)] = std::numeric_limits<double>::infinity();
    out.push_back(std::move(f));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Frontier& a, const Frontier& b) { return a.cell_count > b.cell_count; });
  return out;
}

}  // namespace avs::offboard::mapping
