#include "tools/sim/render/rgb_camera.h"

#include <cmath>

#include "onboard/common/status_macros.h"

namespace avs::sim::render {

absl::Status RgbCameraOptions::Validate() const {
  AVS_RETURN_IF_ERROR(intrinsics.Validate());
  const PanTiltUnit& u = pan_tilt;
  if (!(std::isfinite(u.pan_min_rad) && std::isfinite(u.pan_max_rad) && u.pan_min_rad <= u.pan_max_rad)) {
    return absl::InvalidArgumentError("pan-tilt unit: pan limits must be finite with min <= max");
  }
  if (!(std::isfinite(u.tilt_min_rad) && std::isfinite(u.tilt_max_rad) && u.tilt_min_rad <= u.tilt_max_rad)) {
    return absl::InvalidArgumentError("pan-tilt unit: tilt limits must be finite with min <= max");
  }
  if (!IsFinite(u.p_base_center_m) || !std::isfinite(u.yaw_offset_rad)) {
    return absl::InvalidArgumentError("pan-tilt unit: mount must be finite");
  }
  return absl::OkStatus();
}

absl::StatusOr<RgbCamera> RgbCamera::Create(const RgbCameraOptions& options) {
  AVS_RETURN_IF_ERROR(options.Validate());
  return RgbCamera(options);
}

absl::StatusOr<PinholeCamera> RgbCamera::At(const sim::Pose2& X_map_base, double pan_rad, double tilt_rad) const {
  AVS_ASSIGN_OR_RETURN(const Rigid3 X_map_optical, PanTiltCameraPose(X_map_base, pan_rad, tilt_rad, options_.pan_tilt));
  return PinholeCamera(options_.intrinsics, X_map_optical);
}

absl::Status RgbCamera::Capture(Renderer& renderer, const sim::World& world, const sim::Pose2& X_map_base,
                                double pan_rad, double tilt_rad, cv::Mat* bgr, cv::Mat* surface_ids) const {
  AVS_ASSIGN_OR_RETURN(const PinholeCamera camera, At(X_map_base, pan_rad, tilt_rad));
  return renderer.RenderColor(world, camera, bgr, surface_ids);
}

}  // namespace avs::sim::render
