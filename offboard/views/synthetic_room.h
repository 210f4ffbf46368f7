// Synthetic rooms for tests and benchmarks of view planning: axis-aligned boxes (floor, walls
// with door gaps, furniture), a simulated depth camera that ray-casts them exactly and returns
// the points a Kinect-like sensor would (DESIGN.md §6: 57° x 43°, 0.5-4 m), and a survey that
// turns the camera around at several positions, so that the room's OcTree is built the way the
// robot builds it: from depth points with free-space carving (room_octree.h).
//
// Surfaces sit slightly inside voxel layers (floor top at 2 cm, walls' inner faces 1 cm inside the
// polygon) so that each surface lands in one voxel layer, as a real, noisy sensor's would on
// average. Not used by the server; pure.
#pragma once

#include <array>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "offboard/views/candidates.h"
#include "offboard/views/room_octree.h"
#include "offboard/views/view_geometry.h"

namespace avs::offboard::views {

struct Box {
  std::array<double, 3> min{};
  std::array<double, 3> max{};
  std::string label;
};

struct SyntheticRoom {
  RoomBounds bounds;
  std::vector<Box> boxes;      // everything the depth camera sees
  std::vector<Box> furniture;  // the subset standing on the floor, obstacles for the robot

  // A robot of radius `robot_radius_m` fits at (x, y): inside the polygon at least the radius from
  // its edges and clear of every furniture footprint by the radius.
  bool Reachable(double x_m, double y_m, double robot_radius_m = 0.25) const;
  // Reachable() as the candidate sampler's predicate; the room must outlive it.
  ReachableFn Reachability(double robot_radius_m = 0.25) const;
};

// Floor and 2.6 m walls around the rectangle [x0, x1] x [y0, y1] (bounds z from -0.1 to the wall
// height). `door_gaps` are [from, to] intervals along the south wall (y = y0) left open.
SyntheticRoom MakeRectangularRoom(double x0, double y0, double x1, double y1, double wall_height_m = 2.6,
                                  std::span<const std::array<double, 2>> south_door_gaps = {});

// A table (top slab 4 cm thick, four 5 cm legs) centred at (cx, cy), footprint w x d, top at h.
void AddTable(SyntheticRoom* room, const std::string& label, double cx, double cy, double w, double d, double h);
// A solid block (cabinet, bookcase, counter, chair seat, screen) from the floor to h.
void AddBlock(SyntheticRoom* room, const std::string& label, double cx, double cy, double w, double d, double h);

// A 4 m x 4 m room with one table (1.2 m x 0.8 m, top at 0.75 m) centred at (2.0, 3.0). With
// `with_occluder`, a screen 1.4 m wide and 1.6 m tall stands at y = 2.2, between the table and
// the room's south half.
SyntheticRoom MakeTableRoom(bool with_occluder = false);

// cas_floor's office_01 (tools/sim/worlds/cas_floor.yaml): 4.5 m x 5 m two-person office, two
// desks with chairs, a bookcase and a shelf, a door in the south wall.
SyntheticRoom MakeCasOffice();
// Where the robot stands to map the office: six reachable positions spread over the room.
std::vector<Point2> CasOfficeSurvey();

struct DepthCameraSim {
  double horizontal_fov_rad = 57.0 * kPi / 180.0;
  double vertical_fov_rad = 43.0 * kPi / 180.0;
  int columns = 64;  // downsampled depth image
  int rows = 48;
  double min_range_m = 0.5;
  double max_range_m = 4.0;  // no return beyond
};

// The depth image of `boxes` seen from `origin` looking along yaw/tilt (View conventions).
DepthScan SimulateDepthScan(std::span<const Box> boxes, const octomap::point3d& origin, double yaw_rad, double tilt_rad,
                            const DepthCameraSim& camera = {});

// Scans at every position (at height_m), turning through num_yaws headings at every tilt.
std::vector<DepthScan> SurveyRoom(const SyntheticRoom& room, std::span<const Point2> positions, double height_m,
                                  int num_yaws, std::span<const double> tilts_rad, const DepthCameraSim& camera = {});

// The room's OcTree from a survey at the camera height (1.4 m): at each position 8 headings at
// tilts -0.8, -0.35 and 0.1 rad. Errors as BuildRoomOcTree.
absl::StatusOr<std::unique_ptr<octomap::OcTree>> MapSyntheticRoom(const SyntheticRoom& room,
                                                                  std::span<const Point2> positions,
                                                                  const OcTreeOptions& options = {},
                                                                  const DepthCameraSim& camera = {});

}  // namespace avs::offboard::views
