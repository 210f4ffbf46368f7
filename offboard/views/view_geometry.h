// Geometry shared by view planning (paper §VI-D, §VII-A CALCULATEVIEWS; DESIGN.md §3 step 5):
// a camera view (position at the camera's height, pan and tilt), the camera's viewing volume
// (frustum limited by the object detector's useful range), a planar robot pose, and the 3-D
// bounds of a room (a simple polygon extruded between two heights).
//
// Frames and conventions: everything is in the `map` frame (REP-103: x forward/east, y left,
// z up), metres and radians. A view's yaw is the camera's heading in the map frame (robot yaw
// plus the pan-tilt unit's pan, positive left); tilt is positive up (command.proto). The camera
// has no roll. All functions are pure and thread-compatible.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace avs::offboard::views {

inline constexpr double kPi = 3.14159265358979323846;

// A candidate or planned camera view.
struct View {
  double x_m = 0.0;  // camera position, map frame
  double y_m = 0.0;
  double z_m = 1.4;       // camera height above the floor
  double yaw_rad = 0.0;   // heading of the optical axis in the map frame, positive left
  double tilt_rad = 0.0;  // elevation of the optical axis, positive up
};

// A planar robot pose in the map frame (start of a view sequence; endpoints of travel).
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

// The pose the robot stands at to take `view` (camera over the base, pan 0).
Pose2 RobotPoseForView(const View& view);

// What the camera can usefully see: a pinhole frustum cut to the object detector's range.
// Defaults: the 640x480 RGB camera of DESIGN.md §6 (45° horizontal FOV, 4:3 so about 34.5°
// vertical) and the detector's useful range (§9: recall >= 0.9 within 2 m; paper §II).
struct CameraModel {
  double horizontal_fov_rad = 45.0 * kPi / 180.0;
  double aspect_ratio = 4.0 / 3.0;  // image width / height
  double min_range_m = 0.3;         // closer than this the object does not fit the image
  double max_range_m = 2.0;         // detection range

  // 2 atan(tan(hfov / 2) / aspect).
  double VerticalFovRad() const;
};

// OK, or InvalidArgument naming the offending field.
absl::Status ValidateCameraModel(const CameraModel& camera);
// OK if every field is finite, else InvalidArgument naming `what` and the field.
absl::Status ValidateView(const View& view, const std::string& what);
absl::Status ValidatePose(const Pose2& pose, const std::string& what);

// Precomputed frustum of one view for fast containment tests of many points.
class ViewFrustum {
 public:
  ViewFrustum(const View& view, const CameraModel& camera);

  // True if point (x, y, z) lies inside the view volume: in front of the camera, within both
  // half-angles, and at a Euclidean distance in [min_range_m, max_range_m].
  // Branch-free: it is evaluated for many points in tight loops.
  bool Contains(double x, double y, double z) const {
    const double dx = x - ox_, dy = y - oy_, dz = z - oz_;
    const double r2 = dx * dx + dy * dy + dz * dz;
    return (r2 <= max_range_sq_) & (r2 >= min_range_sq_) & WithinAngles(dx, dy, dz);
  }

  // The angular part of Contains for the offset (dx, dy, dz) = point - camera position.
  bool WithinAngles(double dx, double dy, double dz) const {
    const double forward = dx * fx_ + dy * fy_ + dz * fz_;
    const double left = dx * lx_ + dy * ly_;
    const double up = dx * ux_ + dy * uy_ + dz * uz_;
    return (forward > 0.0) & (std::abs(left) <= forward * tan_half_h_) & (std::abs(up) <= forward * tan_half_v_);
  }

 private:
  double ox_, oy_, oz_;
  double fx_, fy_, fz_;  // optical axis (unit)
  double lx_, ly_;       // camera left (unit, horizontal)
  double ux_, uy_, uz_;  // camera up (unit)
  double tan_half_h_, tan_half_v_;
  double min_range_sq_, max_range_sq_;
};

struct Point2 {
  double x_m = 0.0;
  double y_m = 0.0;
};

// A room's extent for view planning: a simple polygon (either orientation, no repeated closing
// vertex) and the heights between which the room's cells count. Cells are assigned to the room
// by their centre.
struct RoomBounds {
  std::vector<Point2> polygon;
  double z_min_m = -0.1;  // include the floor's voxel layer
  double z_max_m = 2.6;

  // Even-odd rule point-in-polygon test on the horizontal plane.
  bool ContainsXY(double x, double y) const;
  // Axis-aligned box of the polygon.
  void BoundingBox(double* x_min, double* y_min, double* x_max, double* y_max) const;
};

// OK, or InvalidArgument: fewer than 3 vertices, non-finite values, zero area, z_max <= z_min.
absl::Status ValidateRoomBounds(const RoomBounds& bounds);

// A rectangle [x0, x1] x [y0, y1] as RoomBounds (counter-clockwise).
RoomBounds RectangleBounds(double x0, double y0, double x1, double y1, double z_min_m, double z_max_m);

}  // namespace avs::offboard::views
