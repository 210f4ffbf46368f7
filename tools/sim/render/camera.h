// Camera models of the simulated robot (DESIGN.md §6 "Sensors"): a pinhole
// model (intrinsics, projection, back-projection), the pan-tilt unit that
// carries the RGB camera at 1.4 m, and fixed mounts (the Kinect-like depth
// camera by default).
//
// Frames (REP-103/105): `map` (world), `base_link` (x forward, y left, z up,
// origin on the floor under the base centre; its planar pose is sim::Pose2
// X_map_base), the pan-tilt frames, `camera_link` (x forward, y left, z up) and
// `camera_optical` (z forward along the optical axis, x right, y down in the
// image). Pixel coordinates follow OpenCV: (u, v) = (column, row), the centre of
// pixel (i, j) is at (i, j), the image spans [-0.5, width - 0.5) ×
// [-0.5, height - 0.5). A point p = (x, y, z) in camera_optical with z > 0
// projects to u = fx·x/z + cx, v = fy·y/z + cy; `depth` is z, the distance
// along the optical axis (what a Kinect reports), not the Euclidean range.
//
// Pan-tilt geometry: pan rotates about the mount's z axis (positive turns the
// camera left, counter-clockwise seen from above), then tilt about the panned y
// axis (positive looks DOWN: a right-handed rotation about y takes x towards
// −z). Both axes pass through the optical centre, so panning and tilting are
// pure rotations of the camera (the image moves by a homography, no parallax).
// Limits default to a Directed Perception PTU-D46: pan ±159°, tilt 31° up to
// 80° down.
//
// Everything here is a pure function of its arguments and thread-safe.
// Invalid input (non-finite poses or angles, angles beyond the limits, bad
// intrinsics) is an InvalidArgument status, never a crash.
#pragma once

#include <numbers>
#include <optional>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "tools/sim/render/geometry3d.h"
#include "tools/sim/world/geometry2d.h"

namespace avs::sim::render {

inline constexpr double kDegToRad = std::numbers::pi / 180.0;

struct CameraIntrinsics {
  int width_px = 640;
  int height_px = 480;
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;

  // Principal point at the image centre ((w − 1)/2, (h − 1)/2) and focal lengths
  // such that the image edges (±w/2, ±h/2 from the centre) subtend the given
  // full fields of view.
  static CameraIntrinsics FromFov(int width_px, int height_px, double horizontal_fov_rad, double vertical_fov_rad);
  // Square pixels (fy = fx) from the horizontal field of view.
  static CameraIntrinsics FromHorizontalFov(int width_px, int height_px, double horizontal_fov_rad);
  // The same camera on a grid `factor` times coarser: pixel (i, j) of the result
  // sees exactly what pixel (factor·i, factor·j) of this camera sees.
  CameraIntrinsics Subsampled(int factor) const;

  double HorizontalFovRad() const;
  double VerticalFovRad() const;
  // OK if the size is in [1, 8192] and fx, fy > 0, cx, cy finite.
  absl::Status Validate() const;
};

// The RGB camera of DESIGN.md §6: 640×480, 45° horizontal field of view.
CameraIntrinsics DefaultRgbIntrinsics();
// The depth camera of DESIGN.md §6 (Kinect-like): 640×480, 57° × 43°.
CameraIntrinsics DefaultDepthIntrinsics();

// A projected point: pixel coordinates and depth (z in camera_optical, metres).
struct Pixel {
  double u = 0.0;
  double v = 0.0;
  double depth_m = 0.0;
};

// A camera at a pose: X_map_optical is camera_optical expressed in map.
class PinholeCamera {
 public:
  PinholeCamera(const CameraIntrinsics& intrinsics, const Rigid3& X_map_optical);

  const CameraIntrinsics& intrinsics() const { return K_; }
  const Rigid3& X_map_optical() const { return X_map_optical_; }
  const Rigid3& X_optical_map() const { return X_optical_map_; }
  Vec3 position_map() const { return X_map_optical_.t; }

  // Pixel coordinates of a map-frame point, or nullopt if it is not in front of
  // the camera (depth ≤ 1 mm). The pixel may lie outside the image; see InImage.
  std::optional<Pixel> Project(Vec3 p_map) const;
  bool InImage(const Pixel& px) const;
  // Unit direction (map frame) of the ray through pixel coordinates (u, v).
  Vec3 RayMap(double u, double v) const;
  // The map-frame point at depth `depth_m` along the ray through (u, v).
  Vec3 Unproject(double u, double v, double depth_m) const;

 private:
  CameraIntrinsics K_;
  Rigid3 X_map_optical_;
  Rigid3 X_optical_map_;
};

// camera_link → camera_optical: optical z = link x, optical x = −link y,
// optical y = −link z.
Rigid3 X_link_optical();

// The pan-tilt unit carrying the RGB camera.
struct PanTiltUnit {
  // The point both axes pass through (the optical centre), in base_link.
  Vec3 p_base_center_m{0.0, 0.0, 1.4};
  // Heading of the pan zero direction relative to base_link x.
  double yaw_offset_rad = 0.0;
  double pan_min_rad = -159.0 * kDegToRad;
  double pan_max_rad = 159.0 * kDegToRad;
  double tilt_min_rad = -31.0 * kDegToRad;  // looking up
  double tilt_max_rad = 80.0 * kDegToRad;   // looking down
};

// X_map_optical of the camera on the pan-tilt unit with the robot at X_map_base.
// InvalidArgument for a non-finite pose or angle, or an angle beyond the limits.
absl::StatusOr<Rigid3> PanTiltCameraPose(const Pose2& X_map_base, double pan_rad, double tilt_rad,
                                         const PanTiltUnit& unit);

// A camera bolted to the base: optical centre at p_base_m, camera_link turned by
// yaw_rad about z and then pitched down by pitch_down_rad (positive looks down).
struct FixedMount {
  Vec3 p_base_m{0.0, 0.0, 0.0};
  double yaw_rad = 0.0;
  double pitch_down_rad = 0.0;
};

// X_map_optical of a fixed-mount camera. InvalidArgument for non-finite input.
absl::StatusOr<Rigid3> FixedCameraPose(const Pose2& X_map_base, const FixedMount& mount);

// OK if every element of the transform is finite and R is a rotation (within
// 1e-6); the check every renderer entry point applies to its camera pose.
absl::Status ValidatePose(const Rigid3& X_map_optical);

}  // namespace avs::sim::render
