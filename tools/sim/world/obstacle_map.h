// The solid geometry of a world and fast queries on it: 2-D ray casts at a given
// height (the laser), distance to the nearest obstacle, and circle / swept-circle
// (capsule) collision tests (the robot body).
//
// Every obstacle is a vertical prism over a 2-D shape — a segment (walls, door
// leaves; zero thickness) or an oriented rectangle (furniture parts, objects) —
// between heights z_min_m and z_max_m above the floor. A query takes a HeightBand
// and sees only obstacles whose vertical extent overlaps it: a laser at 0.3 m sees
// a desk's legs but not its top; a robot body from 0 to 1.5 m hits the top too.
// Door leaves are present only while their door is closed (SetDoorOpen).
//
// Index: a uniform grid over the map frame (cell_size_m, default 0.5 m, coarser
// if the grid would exceed 4 million cells); each cell lists the obstacles whose
// bounding box touches it. Ray casts walk the grid
// cell by cell (Amanatides & Woo) and stop at the first cell boundary beyond the
// nearest hit, so their cost grows with the range, not the size of the world.
//
// Thread-safety: const queries may run concurrently; SetDoorOpen must not run
// concurrently with anything else. Queries do not allocate.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "tools/sim/world/geometry2d.h"

namespace avs::sim {

// Closed height interval [z_min_m, z_max_m] above the floor.
struct HeightBand {
  double z_min_m = 0.0;
  double z_max_m = 0.0;
  static HeightBand At(double z_m) { return {z_m, z_m}; }
};

enum class ObstacleKind : uint8_t { kWall, kDoor, kFurniture, kObject };

struct Obstacle {
  ObstacleKind kind = ObstacleKind::kWall;
  bool is_box = false;
  // Segment: endpoints a and b. Box: centre a, half extents b (along its axes).
  Vec2 a;
  Vec2 b;
  double cos_yaw = 1.0;  // box orientation in the map frame
  double sin_yaw = 0.0;
  double z_min_m = 0.0;
  double z_max_m = 0.0;
  // Index of what this belongs to: the wall, door, furniture or object (in the
  // World's lists, by kind).
  int32_t source = -1;

  static Obstacle Segment(ObstacleKind kind, int32_t source, Vec2 a, Vec2 b, double z_min_m, double z_max_m);
  static Obstacle Box(ObstacleKind kind, int32_t source, const Pose2& X_map_box, double size_x_m,
                      double size_y_m, double z_min_m, double z_max_m);
  Box2 Bounds() const;
};

struct RayHit {
  double range_m = 0.0;  // distance from the ray origin
  int32_t obstacle = -1; // index into ObstacleMap::obstacles()
};

class ObstacleMap {
 public:
  struct Options {
    double cell_size_m = 0.5;
  };

  ObstacleMap() = default;
  // `door_count` doors, all open until SetDoorOpen(i, false); obstacles of kind
  // kDoor must have sources in [0, door_count).
  ObstacleMap(std::vector<Obstacle> obstacles, int door_count, const Options& options);
  ObstacleMap(std::vector<Obstacle> obstacles, int door_count) : ObstacleMap(std::move(obstacles), door_count, Options{}) {}

  // First obstacle along the ray origin + t·dir, 0 ≤ t ≤ max_range_m, whose
  // vertical extent overlaps `band`. `dir_unit` must have unit length. A ray
  // starting inside a box hits it at range 0.
  std::optional<RayHit> CastRay(Vec2 origin_map, Vec2 dir_unit, double max_range_m, HeightBand band) const;
  // True if the straight segment a→b passes through an obstacle in `band`
  // (line of sight).
  bool SegmentBlocked(Vec2 a_map, Vec2 b_map, HeightBand band) const;
  // Distance from p to the nearest obstacle in `band`, or max_distance_m if none
  // is closer. 0 inside a box.
  double DistanceToNearest(Vec2 p_map, HeightBand band, double max_distance_m) const;
  // The index of an obstacle in `band` closer than radius_m to the centre, if any.
  std::optional<int32_t> CircleCollision(Vec2 center_map, double radius_m, HeightBand band) const;
  // The same for a disc swept along a→b (a capsule).
  std::optional<int32_t> CapsuleCollision(Vec2 a_map, Vec2 b_map, double radius_m, HeightBand band) const;

  void SetDoorOpen(int door, bool open);
  bool door_open(int door) const { return door_open_[static_cast<size_t>(door)] != 0; }

  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  const Box2& bounds() const { return bounds_; }
  double cell_size_m() const { return cell_m_; }

 private:
  bool Active(const Obstacle& o, HeightBand band) const;
  // Cells [x0,x1]×[y0,y1] (clamped) overlapping `box`.
  bool CellRange(const Box2& box, int* x0, int* y0, int* x1, int* y1) const;
  template <typename Fn>
  std::optional<int32_t> FirstInBox(const Box2& box, HeightBand band, Fn&& hit) const;

  std::vector<Obstacle> obstacles_;
  std::vector<char> door_open_;
  Box2 bounds_;
  double cell_m_ = 0.5;
  double inv_cell_ = 2.0;
  int nx_ = 0;
  int ny_ = 0;
  std::vector<int32_t> cell_start_;  // CSR: cell c holds items [cell_start_[c], cell_start_[c+1])
  std::vector<int32_t> cell_items_;
};

}  // namespace avs::sim
