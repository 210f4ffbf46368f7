#include "onboard/perception/camera_geometry.h"

#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"

namespace avs::onboard::perception {

CameraIntrinsics CameraIntrinsics::FromHorizontalFov(int width_px, int height_px, double horizontal_fov_rad) {
  CameraIntrinsics K;
  K.width_px = width_px;
  K.height_px = height_px;
  K.fx = 0.5 * width_px / std::tan(0.5 * horizontal_fov_rad);
  K.fy = K.fx;
  K.cx = 0.5 * (width_px - 1);
  K.cy = 0.5 * (height_px - 1);
  return K;
}

absl::Status CameraIntrinsics::Validate() const {
  if (width_px < 1 || width_px > 16384 || height_px < 1 || height_px > 16384) {
    return absl::InvalidArgumentError(
        absl::StrCat("camera size must be in [1, 16384] pixels, got ", width_px, "x", height_px));
  }
  if (!std::isfinite(fx) || !std::isfinite(fy) || fx <= 0.0 || fy <= 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("focal lengths must be finite and positive, got fx=", fx, " fy=", fy));
  }
  if (!std::isfinite(cx) || !std::isfinite(cy)) {
    return absl::InvalidArgumentError("principal point must be finite");
  }
  return absl::OkStatus();
}

absl::Status ValidateRigid(const Rigid3& X) {
  for (int i = 0; i < 9; ++i) {
    if (!std::isfinite(X.R.val[i])) return absl::InvalidArgumentError("pose rotation has a non-finite element");
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(X.t[i])) return absl::InvalidArgumentError("pose translation has a non-finite element");
  }
  const cv::Matx33d should_be_identity = X.R.t() * X.R;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      if (std::abs(should_be_identity(r, c) - (r == c ? 1.0 : 0.0)) > 1e-6) {
        return absl::InvalidArgumentError("pose rotation is not orthonormal");
      }
    }
  }
  if (std::abs(cv::determinant(X.R) - 1.0) > 1e-6) {
    return absl::InvalidArgumentError("pose rotation is a reflection (det R != 1)");
  }
  return absl::OkStatus();
}

cv::Vec3d BackProject(const CameraIntrinsics& K, cv::Point2d uv, double depth_m) {
  return {(uv.x - K.cx) / K.fx * depth_m, (uv.y - K.cy) / K.fy * depth_m, depth_m};
}

std::optional<cv::Point2d> Project(const CameraIntrinsics& K, const cv::Vec3d& p) {
  if (!(p[2] > 1e-3)) return std::nullopt;
  return cv::Point2d(K.fx * p[0] / p[2] + K.cx, K.fy * p[1] / p[2] + K.cy);
}

absl::StatusOr<cv::Mat> RegisterDepthPoints(const std::vector<float>& xyz_source_m, const Rigid3& X_optical_source,
                                            const CameraIntrinsics& K, int splat_px) {
  if (absl::Status s = K.Validate(); !s.ok()) return s;
  if (absl::Status s = ValidateRigid(X_optical_source); !s.ok()) return s;
  if (xyz_source_m.size() % 3 != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("packed xyz points: size ", xyz_source_m.size(), " is not a multiple of 3"));
  }
  if (splat_px < 0 || splat_px > 16) {
    return absl::InvalidArgumentError(absl::StrCat("splat_px must be in [0, 16], got ", splat_px));
  }
  cv::Mat depth(K.height_px, K.width_px, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  for (size_t i = 0; i < xyz_source_m.size(); i += 3) {
    const cv::Vec3d p_source(xyz_source_m[i], xyz_source_m[i + 1], xyz_source_m[i + 2]);
    if (!std::isfinite(p_source[0]) || !std::isfinite(p_source[1]) || !std::isfinite(p_source[2])) continue;
    const cv::Vec3d p = X_optical_source * p_source;
    const std::optional<cv::Point2d> uv = Project(K, p);
    if (!uv) continue;
    const long ui = std::lround(uv->x);
    const long vi = std::lround(uv->y);
    const float z = static_cast<float>(p[2]);
    for (long v = vi - splat_px; v <= vi + splat_px; ++v) {
      if (v < 0 || v >= K.height_px) continue;
      float* row = depth.ptr<float>(static_cast<int>(v));
      for (long u = ui - splat_px; u <= ui + splat_px; ++u) {
        if (u < 0 || u >= K.width_px) continue;
        float& d = row[u];
        if (std::isnan(d) || z < d) d = z;
      }
    }
  }
  return depth;
}

}  // namespace avs::onboard::perception
