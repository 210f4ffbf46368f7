// The simulated RGB camera (DESIGN.md §6): 640×480, 45° horizontal field of
// view, on a pan-tilt unit with its optical centre 1.4 m above the floor,
// rendered with room appearance and textured objects (renderer.h). The robot
// pose is the planar sim::Pose2 X_map_base; pan and tilt follow camera.h
// (positive pan turns left, positive tilt looks down, limits of a PTU-D46).
//
// Invalid input — a non-finite pose or angle, an angle beyond the unit's
// limits, a world other than the renderer's — is an InvalidArgument /
// FailedPrecondition status, never a crash. Thread-safety: the camera is an
// immutable value; the Renderer it draws with is not thread-safe.
#pragma once

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "opencv2/core.hpp"
#include "tools/sim/render/camera.h"
#include "tools/sim/render/renderer.h"

namespace avs::sim::render {

struct RgbCameraOptions {
  CameraIntrinsics intrinsics = DefaultRgbIntrinsics();
  PanTiltUnit pan_tilt;
  // OK if the intrinsics are valid and the limits are ordered and finite.
  absl::Status Validate() const;
};

class RgbCamera {
 public:
  static absl::StatusOr<RgbCamera> Create(const RgbCameraOptions& options = {});

  // The camera (intrinsics and X_map_optical) with the robot at X_map_base and
  // the unit at (pan, tilt): use it to project map points to pixels.
  absl::StatusOr<PinholeCamera> At(const sim::Pose2& X_map_base, double pan_rad, double tilt_rad) const;

  // A BGR image (CV_8UC3) from that camera; optionally the surface ids.
  absl::Status Capture(Renderer& renderer, const sim::World& world, const sim::Pose2& X_map_base, double pan_rad,
                       double tilt_rad, cv::Mat* bgr, cv::Mat* surface_ids = nullptr) const;

  const RgbCameraOptions& options() const { return options_; }
  const CameraIntrinsics& intrinsics() const { return options_.intrinsics; }

 private:
  explicit RgbCamera(const RgbCameraOptions& options) : options_(options) {}
  RgbCameraOptions options_;
};

}  // namespace avs::sim::render
