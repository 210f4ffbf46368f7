// Internal to avs::views: small helpers over octomap::OcTree used by the distribution and the
// coverage scorers. Keys are always at the tree's finest level; pruned (coarser) leaves are
// expanded into their finest-level cells.
#pragma once

#include <algorithm>
#include <array>

#include "octomap/OcTree.h"
#include "offboard/views/view_geometry.h"

namespace avs::offboard::views {

enum class CellState : uint8_t { kUnknown, kFree, kOccupied };

inline CellState CellStateAt(const octomap::OcTree& tree, const octomap::OcTreeKey& key) {
  const octomap::OcTreeNode* node = tree.search(key);
  if (node == nullptr) return CellState::kUnknown;
  return tree.isNodeOccupied(node) ? CellState::kOccupied : CellState::kFree;
}

// An inclusive box of finest-level keys; empty when min > max on some axis.
struct KeyBox {
  std::array<int, 3> min{1, 1, 1};
  std::array<int, 3> max{0, 0, 0};

  bool empty() const { return min[0] > max[0] || min[1] > max[1] || min[2] > max[2]; }
  bool Contains(const octomap::OcTreeKey& k) const {
    for (int a = 0; a < 3; ++a) {
      if (k[a] < min[a] || k[a] > max[a]) return false;
    }
    return true;
  }
  void Extend(const octomap::OcTreeKey& k) {
    if (empty()) {
      for (int a = 0; a < 3; ++a) min[a] = max[a] = k[a];
      return;
    }
    for (int a = 0; a < 3; ++a) {
      min[a] = std::min<int>(min[a], k[a]);
      max[a] = std::max<int>(max[a], k[a]);
    }
  }
  // Grows by `cells` on every side; false (and unchanged) if that leaves the key range.
  bool Grow(int cells) {
    for (int a = 0; a < 3; ++a) {
      if (min[a] - cells < 0 || max[a] + cells > 65535) return false;
    }
    for (int a = 0; a < 3; ++a) {
      min[a] -= cells;
      max[a] += cells;
    }
    return true;
  }
};

// Keys of the cells whose centres can lie in the bounds' bounding box; empty if outside the tree.
inline KeyBox RoomKeyBox(const octomap::OcTree& tree, const RoomBounds& bounds) {
  double x0, y0, x1, y1;
  bounds.BoundingBox(&x0, &y0, &x1, &y1);
  octomap::OcTreeKey lo, hi;
  KeyBox box;
  if (!tree.coordToKeyChecked(x0, y0, bounds.z_min_m, lo) || !tree.coordToKeyChecked(x1, y1, bounds.z_max_m, hi)) {
    return box;
  }
  box.Extend(lo);
  box.Extend(hi);
  return box;
}

// Calls fn(key) for every occupied finest-level cell in `box`.
template <typename Fn>
void ForEachOccupiedCell(const octomap::OcTree& tree, const KeyBox& box, Fn&& fn) {
  if (box.empty()) return;
  const octomap::OcTreeKey lo(static_cast<octomap::key_type>(box.min[0]), static_cast<octomap::key_type>(box.min[1]),
                              static_cast<octomap::key_type>(box.min[2]));
  const octomap::OcTreeKey hi(static_cast<octomap::key_type>(box.max[0]), static_cast<octomap::key_type>(box.max[1]),
                              static_cast<octomap::key_type>(box.max[2]));
  const unsigned depth = tree.getTreeDepth();
  for (auto it = tree.begin_leafs_bbx(lo, hi), end = tree.end_leafs_bbx(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    if (it.getDepth() == depth) {
      if (box.Contains(it.getKey())) fn(it.getKey());
      continue;
    }
    const octomap::OcTreeKey base = it.getIndexKey();
    const int span = 1 << (depth - it.getDepth());
    std::array<int, 3> from, to;
    for (int a = 0; a < 3; ++a) {
      from[a] = std::max<int>(base[a], box.min[a]);
      to[a] = std::min<int>(base[a] + span - 1, box.max[a]);
    }
    for (int z = from[2]; z <= to[2]; ++z) {
      for (int y = from[1]; y <= to[1]; ++y) {
        for (int x = from[0]; x <= to[0]; ++x) {
          fn(octomap::OcTreeKey(static_cast<octomap::key_type>(x), static_cast<octomap::key_type>(y),
                                static_cast<octomap::key_type>(z)));
        }
      }
    }
  }
}

}  // namespace avs::offboard::views
