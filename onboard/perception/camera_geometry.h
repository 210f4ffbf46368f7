// Camera geometry for onboard perception: pinhole intrinsics, rigid transforms,
// back-projection of a pixel at a known depth, the camera → map transform the
// caller applies to detections, and registration of another sensor's depth
// points into the RGB camera's image.
//
// Frames (REP-103/105): `camera_optical` has z forward along the optical axis,
// x right and y down in the image. Pixel coordinates follow OpenCV: (u, v) =
// (column, row), the centre of pixel (i, j) at (i, j); a point (x, y, z) with
// z > 0 projects to u = fx·x/z + cx, v = fy·y/z + cy. Depth is z along the
// optical axis (what a Kinect reports), not the Euclidean range. Transforms use
// monogram notation: X_a_b is frame b expressed in frame a, so X_a_b * p_b = p_a.
//
// Everything here is a pure function of its arguments and thread-safe. Invalid
// input is an InvalidArgument status, never a crash.
#pragma once

#include <optional>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "opencv2/core.hpp"

namespace avs::onboard::perception {

struct CameraIntrinsics {
  int width_px = 640;
  int height_px = 480;
  double fx = 0.0;  // pixels
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;

  // Square pixels, principal point at the image centre ((w − 1)/2, (h − 1)/2),
  // the image edges (±w/2 from the centre) subtending `horizontal_fov_rad`.
  static CameraIntrinsics FromHorizontalFov(int width_px, int height_px, double horizontal_fov_rad);
  // OK if the size is in [1, 16384], fx, fy finite and > 0, cx, cy finite.
  absl::Status Validate() const;
  friend bool operator==(const CameraIntrinsics&, const CameraIntrinsics&) = default;
};

// A rigid transform X_a_b: p_a = R · p_b + t.
struct Rigid3 {
  cv::Matx33d R = cv::Matx33d::eye();
  cv::Vec3d t{0.0, 0.0, 0.0};

  friend cv::Vec3d operator*(const Rigid3& X_a_b, const cv::Vec3d& p_b) { return X_a_b.R * p_b + X_a_b.t; }
  friend Rigid3 operator*(const Rigid3& X_a_b, const Rigid3& X_b_c) {
    return {X_a_b.R * X_b_c.R, X_a_b.R * X_b_c.t + X_a_b.t};
  }
  Rigid3 Inverse() const {
    const cv::Matx33d Rt = R.t();
    return {Rt, -(Rt * t)};
  }
};

// OK if every element is finite and R is a rotation (RᵀR = I and det R = 1,
// within 1e-6).
absl::Status ValidateRigid(const Rigid3& X);

// The camera_optical point at depth `depth_m` on the ray through pixel
// coordinates (u, v). The intrinsics must be valid (not re-checked).
cv::Vec3d BackProject(const CameraIntrinsics& K, cv::Point2d uv, double depth_m);

// Pixel coordinates of a camera_optical point, or nullopt when it is not in
// front of the camera (z ≤ 1 mm). The pixel may lie outside the image.
std::optional<cv::Point2d> Project(const CameraIntrinsics& K, const cv::Vec3d& p_optical);

// A camera_optical point in the map frame, given the camera pose X_map_optical
// at capture time (e.g. robot pose ∘ pan-tilt ∘ mount).
inline cv::Vec3d PointInMap(const Rigid3& X_map_optical, const cv::Vec3d& p_optical) {
  return X_map_optical * p_optical;
}

// A depth image (CV_32FC1, metres, NaN where nothing) registered to camera K
// from 3-D points measured by another sensor: `xyz_source_m` packs x, y, z per
// point in the source sensor's frame, X_optical_source is the source frame in
// this camera's frame. Each point lands in the pixel nearest its projection
// (the nearest point wins); with `splat_px` > 0 it also fills the
// (2·splat_px + 1)² neighbourhood, which densifies a downsampled point grid.
// Non-finite points are skipped. InvalidArgument for bad intrinsics or pose, a
// size not divisible by 3, or splat_px outside [0, 16].
absl::StatusOr<cv::Mat> RegisterDepthPoints(const std::vector<float>& xyz_source_m, const Rigid3& X_optical_source,
                                            const CameraIntrinsics& K, int splat_px = 0);

}  // namespace avs::onboard::perception
