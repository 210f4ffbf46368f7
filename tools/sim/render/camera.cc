#include "tools/sim/render/camera.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace avs::sim::render {
namespace {

constexpr int kMaxImageSidePx = 8192;
constexpr double kMinDepthM = 1e-3;

std::string Deg(double rad) { return absl::StrCat(rad / kDegToRad, "°"); }

}  // namespace

CameraIntrinsics CameraIntrinsics::FromFov(int width_px, int height_px, double horizontal_fov_rad,
                                           double vertical_fov_rad) {
  CameraIntrinsics K;
  K.width_px = width_px;
  K.height_px = height_px;
  K.fx = 0.5 * width_px / std::tan(0.5 * horizontal_fov_rad);
  K.fy = 0.5 * height_px / std::tan(0.5 * vertical_fov_rad);
  K.cx = 0.5 * (width_px - 1);
  K.cy = 0.5 * (height_px - 1);
  return K;
}

CameraIntrinsics CameraIntrinsics::FromHorizontalFov(int width_px, int height_px, double horizontal_fov_rad) {
  CameraIntrinsics K = FromFov(width_px, height_px, horizontal_fov_rad, horizontal_fov_rad);
  K.fy = K.fx;
  return K;
}

CameraIntrinsics CameraIntrinsics::Subsampled(int factor) const {
  CameraIntrinsics K = *this;
  if (factor <= 1) return K;
  K.width_px = (width_px + factor - 1) / factor;
  K.height_px = (height_px + factor - 1) / factor;
  K.fx = fx / factor;
  K.fy = fy / factor;
  K.cx = cx / factor;
  K.cy = cy / factor;
  return K;
}

double CameraIntrinsics::HorizontalFovRad() const { return 2.0 * std::atan(0.5 * width_px / fx); }
double CameraIntrinsics::VerticalFovRad() const { return 2.0 * std::atan(0.5 * height_px / fy); }

absl::Status CameraIntrinsics::Validate() const {
  if (width_px < 1 || height_px < 1 || width_px > kMaxImageSidePx || height_px > kMaxImageSidePx) {
    return absl::InvalidArgumentError(absl::StrCat("camera image size must be 1..", kMaxImageSidePx, " px per side, got ",
                                                   width_px, "x", height_px));
  }
  if (!(std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0)) {
    return absl::InvalidArgumentError(absl::StrCat("camera focal lengths must be positive and finite, got fx=", fx,
                                                   " fy=", fy));
  }
  if (!(std::isfinite(cx) && std::isfinite(cy))) {
    return absl::InvalidArgumentError("camera principal point must be finite");
  }
  return absl::OkStatus();
}

CameraIntrinsics DefaultRgbIntrinsics() { return CameraIntrinsics::FromHorizontalFov(640, 480, 45.0 * kDegToRad); }
CameraIntrinsics DefaultDepthIntrinsics() {
  return CameraIntrinsics::FromFov(640, 480, 57.0 * kDegToRad, 43.0 * kDegToRad);
}

PinholeCamera::PinholeCamera(const CameraIntrinsics& intrinsics, const Rigid3& X_map_optical)
    : K_(intrinsics), X_map_optical_(X_map_optical), X_optical_map_(X_map_optical.Inverse()) {}

std::optional<Pixel> PinholeCamera::Project(Vec3 p_map) const {
  const Vec3 p = X_optical_map_ * p_map;
  if (!(p.z > kMinDepthM)) return std::nullopt;
  return Pixel{K_.fx * p.x / p.z + K_.cx, K_.fy * p.y / p.z + K_.cy, p.z};
}

bool PinholeCamera::InImage(const Pixel& px) const {
  return px.u >= -0.5 && px.u < K_.width_px - 0.5 && px.v >= -0.5 && px.v < K_.height_px - 0.5;
}

Vec3 PinholeCamera::RayMap(double u, double v) const {
  return Normalized(X_map_optical_.Rotate({(u - K_.cx) / K_.fx, (v - K_.cy) / K_.fy, 1.0}));
}

Vec3 PinholeCamera::Unproject(double u, double v, double depth_m) const {
  return X_map_optical_ * Vec3{depth_m * (u - K_.cx) / K_.fx, depth_m * (v - K_.cy) / K_.fy, depth_m};
}

Rigid3 X_link_optical() { return {Mat3::FromColumns({0, -1, 0}, {0, 0, -1}, {1, 0, 0}), {0, 0, 0}}; }

absl::StatusOr<Rigid3> PanTiltCameraPose(const Pose2& X_map_base, double pan_rad, double tilt_rad,
                                         const PanTiltUnit& unit) {
  if (!(std::isfinite(X_map_base.p.x) && std::isfinite(X_map_base.p.y) && std::isfinite(X_map_base.yaw_rad))) {
    return absl::InvalidArgumentError("robot pose must be finite");
  }
  if (!std::isfinite(pan_rad) || !std::isfinite(tilt_rad)) {
    return absl::InvalidArgumentError("pan and tilt angles must be finite");
  }
  if (!IsFinite(unit.p_base_center_m) || !std::isfinite(unit.yaw_offset_rad)) {
    return absl::InvalidArgumentError("pan-tilt mount must be finite");
  }
  if (pan_rad < unit.pan_min_rad || pan_rad > unit.pan_max_rad) {
    return absl::InvalidArgumentError(absl::StrCat("pan ", pan_rad, " rad (", Deg(pan_rad), ") is outside the limits [",
                                                   unit.pan_min_rad, ", ", unit.pan_max_rad, "] rad"));
  }
  if (tilt_rad < unit.tilt_min_rad || tilt_rad > unit.tilt_max_rad) {
    return absl::InvalidArgumentError(absl::StrCat("tilt ", tilt_rad, " rad (", Deg(tilt_rad),
                                                   ") is outside the limits [", unit.tilt_min_rad, ", ",
                                                   unit.tilt_max_rad, "] rad (positive looks down)"));
  }
  const Rigid3 X_map_base3 = Rigid3::FromPose2(X_map_base);
  const Rigid3 X_base_link{Mat3::RotZ(unit.yaw_offset_rad + pan_rad) * Mat3::RotY(tilt_rad), unit.p_base_center_m};
  return X_map_base3 * X_base_link * X_link_optical();
}

absl::StatusOr<Rigid3> FixedCameraPose(const Pose2& X_map_base, const FixedMount& mount) {
  if (!(std::isfinite(X_map_base.p.x) && std::isfinite(X_map_base.p.y) && std::isfinite(X_map_base.yaw_rad))) {
    return absl::InvalidArgumentError("robot pose must be finite");
  }
  if (!IsFinite(mount.p_base_m) || !std::isfinite(mount.yaw_rad) || !std::isfinite(mount.pitch_down_rad)) {
    return absl::InvalidArgumentError("camera mount must be finite");
  }
  const Rigid3 X_base_link{Mat3::RotZ(mount.yaw_rad) * Mat3::RotY(mount.pitch_down_rad), mount.p_base_m};
  return Rigid3::FromPose2(X_map_base) * X_base_link * X_link_optical();
}

absl::Status ValidatePose(const Rigid3& X) {
  for (double v : X.R.m) {
    if (!std::isfinite(v)) return absl::InvalidArgumentError("camera pose must be finite");
  }
  if (!IsFinite(X.t)) return absl::InvalidArgumentError("camera position must be finite");
  const Mat3 I = X.R.Transposed() * X.R;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      if (std::fabs(I(r, c) - (r == c ? 1.0 : 0.0)) > 1e-6) {
        return absl::InvalidArgumentError("camera pose rotation is not orthonormal");
      }
    }
  }
  if (std::fabs(Dot(Cross(X.R.Col(0), X.R.Col(1)), X.R.Col(2)) - 1.0) > 1e-6) {
    return absl::InvalidArgumentError("camera pose rotation is a reflection (determinant -1)");
  }
  return absl::OkStatus();
}

}  // namespace avs::sim::render
