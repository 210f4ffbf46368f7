#include "offboard/mapping/path_planner.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <utility>

#include "absl/strings/str_format.h"
#include "offboard/mapping/cell_traversal.h"

namespace avs::offboard::mapping {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSqrt2 = 1.4142135623730951;

struct Endpoint {
  Vec2 point;      // the waypoint to report
  int index = -1;  // its costmap cell
};

// Resolves a start or goal to a traversable cell (see the header comment).
absl::StatusOr<Endpoint> Resolve(const Costmap& map, Vec2 p, double tolerance_m, const char* what) {
  if (!IsFinite(p)) return absl::InvalidArgumentError(absl::StrFormat("%s is not finite", what));
  const CellIndex c = map.CellAt(p);
  if (!map.bounds().Contains(c)) {
    return absl::OutOfRangeError(absl::StrFormat("%s %s is outside the map", what, ToString(p)));
  }
  if (map.State(c) == CellState::kOccupied) {
    return absl::FailedPreconditionError(absl::StrFormat("%s %s is inside an obstacle", what, ToString(p)));
  }
  if (map.Traversable(c)) return Endpoint{p, map.Index(c)};
  CellIndex moved;
  if (!map.NearestTraversable(p, tolerance_m, &moved)) {
    const bool unknown = map.State(c) == CellState::kUnknown;
    return absl::FailedPreconditionError(absl::StrFormat(
        "%s %s is %s and no traversable cell lies within %g m", what, ToString(p),
        unknown ? "in unknown space"
                : absl::StrFormat("within the robot radius (%g m) of an obstacle", map.options().robot_radius_m),
        tolerance_m));
  }
  return Endpoint{map.CellCenter(moved), map.Index(moved)};
}

// A 4-ary min-heap of (key, cell) ordered as std::pair is, by key and then by
// cell index, so it pops in exactly the order a std::priority_queue of pairs
// would (the searches below settle the same cells with the same parents): its
// shallower tree takes fewer cache-missing levels per pop.
class OpenList {
 public:
  struct Entry {
    double key;
    int32_t index;
  };
  bool empty() const { return heap_.empty(); }
  const Entry& top() const { return heap_.front(); }
  void push(double key, int32_t index) {
    size_t i = heap_.size();
    heap_.push_back({key, index});
    const Entry e = heap_[i];
    while (i > 0) {
      const size_t up = (i - 1) / 4;
      if (!Less(e, heap_[up])) break;
      heap_[i] = heap_[up];
      i = up;
    }
    heap_[i] = e;
  }
  void pop() {
    const Entry last = heap_.back();
    heap_.pop_back();
    const size_t n = heap_.size();
    if (n == 0) return;
    size_t i = 0;
    while (true) {
      const size_t first = 4 * i + 1;
      if (first >= n) break;
      size_t best = first;
      const size_t end = std::min(first + 4, n);
      for (size_t c = first + 1; c < end; ++c) {
        if (Less(heap_[c], heap_[best])) best = c;
      }
      if (!Less(heap_[best], last)) break;
      heap_[i] = heap_[best];
      i = best;
    }
    heap_[i] = last;
  }

 private:
  static bool Less(const Entry& a, const Entry& b) { return a.key < b.key || (!(b.key < a.key) && a.index < b.index); }
  std::vector<Entry> heap_;
};

// The moves both searches make (Search, ReachableCells::Compute): to the 8
// neighbours, the 4 sides first, diagonally only where neither cell beside the
// corner is lethal (no cutting corners).
constexpr int kMoveDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kMoveDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};

// The cell move k takes the robot to from cell (x, y), or -1 where it would
// leave the map or enter or cut past a lethal cell.
int MoveTo(const Costmap& map, int x, int y, int k) {
  const int w = map.bounds().width(), h = map.bounds().height();
  const int nx = x + kMoveDx[k], ny = y + kMoveDy[k];
  if (nx < 0 || ny < 0 || nx >= w || ny >= h) return -1;
  const std::vector<float>& factor = map.factors();
  auto passable = [&](int j) { return factor[static_cast<size_t>(j)] < Costmap::kLethal; };
  const int j = ny * w + nx;
  if (!passable(j) || (k >= 4 && (!passable(y * w + nx) || !passable(ny * w + x)))) return -1;
  return j;
}

// Best-first search over 8-connected cells from `start`: A* towards `goal` with
// the octile heuristic, or Dijkstra over everything when goal < 0. Fills cost
// (seconds) and parent; returns the number of cells settled.
int Search(const Costmap& map, int start, int goal, double inv_speed, double max_cost, std::vector<double>* cost,
           std::vector<int32_t>* parent) {
  const int w = map.bounds().width(), h = map.bounds().height();
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
  cost->assign(n, kInf);
  parent->assign(n, -1);
  std::vector<uint8_t> closed(n, 0);
  const float* factor = map.factors().data();
  double* g = cost->data();
  int32_t* from = parent->data();
  const double r = map.resolution_m();
  const int gx = goal >= 0 ? goal % w : 0, gy = goal >= 0 ? goal / w : 0;
  auto heuristic = [&](int x, int y) {
    if (goal < 0) return 0.0;
    const int dx = std::abs(x - gx), dy = std::abs(y - gy);
    return (std::max(dx, dy) + (kSqrt2 - 1.0) * std::min(dx, dy)) * r * inv_speed;
  };
  OpenList open;
  g[start] = 0.0;
  open.push(heuristic(start % w, start / w), start);
  int settled = 0;
  while (!open.empty()) {
    const int i = open.top().index;
    open.pop();
    if (closed[i]) continue;
    closed[i] = 1;
    ++settled;
    if (i == goal) break;
    const int y = i / w, x = i - y * w;
    const double gi = g[i];
    const double fi = factor[i];
    for (int k = 0; k < 8; ++k) {
      const int j = MoveTo(map, x, y, k);
      if (j < 0 || closed[j]) continue;
      const double fj = factor[j];
      const double step = (k >= 4 ? kSqrt2 : 1.0) * r * 0.5 * (fi + fj) * inv_speed;
      const double gj = gi + step;
      if (gj < g[j] && gj <= max_cost) {
        g[j] = gj;
        from[j] = i;
        open.push(gj + heuristic(x + kMoveDx[k], y + kMoveDy[k]), j);
      }
    }
  }
  return settled;
}

// Factor-weighted length (m) of the straight leg a→b over the cells it crosses;
// +inf if any is lethal.
double LegCost(const Costmap& map, Vec2 a, Vec2 b) {
  const double r = map.resolution_m();
  const Vec2 origin = map.CellCenter(map.bounds().min) - Vec2{0.5 * r, 0.5 * r};
  const Vec2 ua = (1.0 / r) * (a - origin), ub = (1.0 / r) * (b - origin);
  double factor_sum = 0.0;
  int count = 0;
  const CellIndex base = map.bounds().min;
  const bool clear = TraverseCells(ua, ub, [&](CellIndex c) {
    const float f = map.Factor({c.x + base.x, c.y + base.y});
    if (!(f < Costmap::kLethal)) return false;
    factor_sum += f;
    ++count;
    return true;
  });
  if (!clear || count == 0) return kInf;
  return Norm(b - a) * factor_sum / count;
}

Path MakePath(const Costmap& map, const std::vector<int32_t>& parent, const std::vector<double>& cost,
              const Endpoint& start, const Endpoint& goal, std::optional<double> start_yaw, const PlannerOptions& o) {
  Path path;
  std::vector<int> indices;
  for (int i = goal.index; i >= 0; i = parent[static_cast<size_t>(i)]) {
    indices.push_back(i);
    if (i == start.index) break;
  }
  std::reverse(indices.begin(), indices.end());
  for (int i : indices) path.cells.push_back(map.CellOf(i));
  path.search_cost_s = cost[static_cast<size_t>(goal.index)];

  // Factor-weighted length along the cell path up to each cell.
  std::vector<double> along(indices.size(), 0.0);
  for (size_t k = 1; k < indices.size(); ++k) {
    along[k] = along[k - 1] +
               (cost[static_cast<size_t>(indices[k])] - cost[static_cast<size_t>(indices[k - 1])]) * o.max_speed_mps;
  }
  std::vector<size_t> keep = {0};
  if (o.simplify) {
    size_t anchor = 0;
    while (anchor + 1 < indices.size()) {
      size_t best = anchor + 1;
      const Vec2 a = map.CellCenter(path.cells[anchor]);
      for (size_t j = anchor + 2; j < indices.size(); ++j) {
        const double leg = LegCost(map, a, map.CellCenter(path.cells[j]));
        if (!(leg <= (along[j] - along[anchor]) * (1.0 + o.simplify_cost_slack) + 1e-9)) break;
        best = j;
      }
      keep.push_back(best);
      anchor = best;
    }
  } else {
    for (size_t k = 1; k < indices.size(); ++k) keep.push_back(k);
  }
  for (size_t k : keep) path.waypoints.push_back(map.CellCenter(path.cells[k]));
  path.waypoints.front() = start.point;
  if (path.waypoints.size() == 1) {
    path.waypoints.push_back(goal.point);
  } else {
    path.waypoints.back() = goal.point;
  }
  std::optional<double> heading = start_yaw;
  for (size_t k = 1; k < path.waypoints.size(); ++k) {
    const Vec2 d = path.waypoints[k] - path.waypoints[k - 1];
    const double len = Norm(d);
    if (len < 1e-9) continue;
    path.length_m += len;
    const double leg_heading = std::atan2(d.y, d.x);
    if (heading) path.turning_rad += std::fabs(WrapAngle(leg_heading - *heading));
    heading = leg_heading;
  }
  path.time_s = path.length_m / o.max_speed_mps + path.turning_rad / o.max_turn_rate_radps;
  return path;
}

}  // namespace

absl::Status ValidatePlannerOptions(const PlannerOptions& o) {
  auto bad = [](const char* field, double v, const char* expected) {
    return absl::InvalidArgumentError(absl::StrFormat("planner options: %s: expected %s, got %g", field, expected, v));
  };
  if (!std::isfinite(o.max_speed_mps) || !(o.max_speed_mps > 0)) return bad("max_speed_mps", o.max_speed_mps, "> 0");
  if (!std::isfinite(o.max_turn_rate_radps) || !(o.max_turn_rate_radps > 0)) {
    return bad("max_turn_rate_radps", o.max_turn_rate_radps, "> 0");
  }
  if (!std::isfinite(o.start_tolerance_m) || o.start_tolerance_m < 0 || o.start_tolerance_m > 5) {
    return bad("start_tolerance_m", o.start_tolerance_m, "a number in [0, 5]");
  }
  if (!std::isfinite(o.goal_tolerance_m) || o.goal_tolerance_m < 0 || o.goal_tolerance_m > 5) {
    return bad("goal_tolerance_m", o.goal_tolerance_m, "a number in [0, 5]");
  }
  if (!std::isfinite(o.simplify_cost_slack) || o.simplify_cost_slack < 0) {
    return bad("simplify_cost_slack", o.simplify_cost_slack, ">= 0");
  }
  return absl::OkStatus();
}

absl::StatusOr<Path> PlanPath(const Costmap& map, Vec2 start_map, std::optional<double> start_yaw, Vec2 goal_map,
                              const PlannerOptions& o) {
  if (absl::Status s = ValidatePlannerOptions(o); !s.ok()) return s;
  if (start_yaw && !std::isfinite(*start_yaw)) return absl::InvalidArgumentError("start heading is not finite");
  absl::StatusOr<Endpoint> start = Resolve(map, start_map, o.start_tolerance_m, "start");
  if (!start.ok()) return start.status();
  absl::StatusOr<Endpoint> goal = Resolve(map, goal_map, o.goal_tolerance_m, "goal");
  if (!goal.ok()) return goal.status();
  std::vector<double> cost;
  std::vector<int32_t> parent;
  const int settled = Search(map, start->index, goal->index, 1.0 / o.max_speed_mps, kInf, &cost, &parent);
  if (!(cost[static_cast<size_t>(goal->index)] < kInf)) {
    return absl::NotFoundError(absl::StrFormat("no path from %s to %s (%d cells reachable)", ToString(start_map),
                                               ToString(goal_map), settled));
  }
  return MakePath(map, parent, cost, *start, *goal, start_yaw, o);
}

absl::StatusOr<TravelCostMap> TravelCostMap::Compute(const Costmap& map, Vec2 start_map,
                                                     std::optional<double> start_yaw, const PlannerOptions& o,
                                                     double max_cost_s) {
  if (absl::Status s = ValidatePlannerOptions(o); !s.ok()) return s;
  if (start_yaw && !std::isfinite(*start_yaw)) return absl::InvalidArgumentError("start heading is not finite");
  if (std::isnan(max_cost_s) || !(max_cost_s > 0)) return absl::InvalidArgumentError("max_cost_s must be > 0");
  absl::StatusOr<Endpoint> start = Resolve(map, start_map, o.start_tolerance_m, "start");
  if (!start.ok()) return start.status();
  TravelCostMap t;
  t.costmap_ = &map;
  t.options_ = o;
  t.start_map_ = start->point;
  t.start_yaw_rad_ = start_yaw;
  t.start_index_ = start->index;
  t.reached_ = Search(map, start->index, -1, 1.0 / o.max_speed_mps, max_cost_s, &t.cost_s_, &t.parent_);
  return t;
}

absl::StatusOr<ReachableCells> ReachableCells::Compute(const Costmap& map, Vec2 start_map,
                                                       const PlannerOptions& o) {
  if (absl::Status s = ValidatePlannerOptions(o); !s.ok()) return s;
  absl::StatusOr<Endpoint> start = Resolve(map, start_map, o.start_tolerance_m, "start");
  if (!start.ok()) return start.status();
  const int w = map.bounds().width(), h = map.bounds().height();
  ReachableCells out;
  out.costmap_ = &map;
  out.reached_.assign(static_cast<size_t>(w) * static_cast<size_t>(h), 0);
  uint8_t* reached = out.reached_.data();
  std::vector<int32_t> queue{start->index};
  reached[start->index] = 1;
  for (size_t q = 0; q < queue.size(); ++q) {
    const int i = queue[q];
    const int y = i / w, x = i - y * w;
    for (int k = 0; k < 8; ++k) {
      const int j = MoveTo(map, x, y, k);
      if (j < 0 || reached[j]) continue;
      reached[j] = 1;
      queue.push_back(j);
    }
  }
  out.reached_count_ = static_cast<int>(queue.size());
  return out;
}

double TravelCostMap::CostS(CellIndex c) const {
  return costmap_->bounds().Contains(c) ? cost_s_[static_cast<size_t>(costmap_->Index(c))] : kInf;
}

double TravelCostMap::CostS(Vec2 p) const { return IsFinite(p) ? CostS(costmap_->CellAt(p)) : kInf; }

absl::StatusOr<Path> TravelCostMap::PathTo(Vec2 goal_map) const {
  absl::StatusOr<Endpoint> goal = Resolve(*costmap_, goal_map, options_.goal_tolerance_m, "goal");
  if (!goal.ok()) return goal.status();
  if (!(cost_s_[static_cast<size_t>(goal->index)] < kInf)) {
    return absl::NotFoundError(absl::StrFormat("no path from %s to %s", ToString(start_map_), ToString(goal_map)));
  }
  return MakePath(*costmap_, parent_, cost_s_, Endpoint{start_map_, start_index_}, *goal, start_yaw_rad_, options_);
}

}  // namespace avs::offboard::mapping
