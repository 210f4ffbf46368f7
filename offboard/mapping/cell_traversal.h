// Walks the grid cells a straight segment passes through, in order (Amanatides &
// Woo, "A fast voxel traversal algorithm for ray tracing", Eurographics 1987).
// Used to trace laser rays into the occupancy grid and to check lines of sight
// in the planner. Header-only, allocation-free.
#pragma once

#include <cmath>
#include <cstdlib>
#include <limits>

#include "offboard/mapping/geometry.h"

namespace avs::offboard::mapping {

// Calls visit(cell) for every cell from the one containing `a` to the one
// containing `b`, both inclusive, each step moving to a 4-neighbour; stops early
// when visit returns false. `a` and `b` are in cell units (metres relative to the
// lattice origin divided by the resolution) and must be finite. Returns false if
// the walk was stopped early.
template <typename Visit>
bool TraverseCells(Vec2 a, Vec2 b, Visit&& visit) {
  int x = static_cast<int>(std::floor(a.x));
  int y = static_cast<int>(std::floor(a.y));
  const int x_end = static_cast<int>(std::floor(b.x));
  const int y_end = static_cast<int>(std::floor(b.y));
  const double dx = b.x - a.x, dy = b.y - a.y;
  const int sx = x_end > x ? 1 : -1;
  const int sy = y_end > y ? 1 : -1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Parameter t ∈ [0, 1] along a→b at which the next x / y cell boundary is crossed,
  // and the increment of t per cell.
  const double t_dx = dx != 0.0 ? 1.0 / std::fabs(dx) : kInf;
  const double t_dy = dy != 0.0 ? 1.0 / std::fabs(dy) : kInf;
  double t_x = dx > 0.0 ? (x + 1 - a.x) * t_dx : (dx < 0.0 ? (a.x - x) * t_dx : kInf);
  double t_y = dy > 0.0 ? (y + 1 - a.y) * t_dy : (dy < 0.0 ? (a.y - y) * t_dy : kInf);
  const int steps = std::abs(x_end - x) + std::abs(y_end - y);
  for (int i = 0;; ++i) {
    if (!visit(CellIndex{x, y})) return false;
    if (i == steps) return true;
    // Never step past the end cell along an axis (guards against rounding).
    const bool step_x = y == y_end || (x != x_end && t_x < t_y);
    if (step_x) {
      x += sx;
      t_x += t_dx;
    } else {
      y += sy;
      t_y += t_dy;
    }
  }
}

}  // namespace avs::offboard::mapping
