#include "offboard/views/view_geometry.h"

#include <algorithm>
#include <limits>
#include <utility>

#include "absl/strings/str_cat.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::views {
namespace {

absl::Status RequireFinite(double value, const std::string& what, const char* field) {
  if (std::isfinite(value)) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(what, ": ", field, " is not finite (", value, ")"));
}

}  // namespace

Pose2 RobotPoseForView(const View& view) { return Pose2{view.x_m, view.y_m, view.yaw_rad}; }

double CameraModel::VerticalFovRad() const {
  return 2.0 * std::atan(std::tan(0.5 * horizontal_fov_rad) / aspect_ratio);
}

absl::Status ValidateCameraModel(const CameraModel& camera) {
  const std::string what = "camera";
  for (const auto& [value, field] :
       {std::pair{camera.horizontal_fov_rad, "horizontal_fov_rad"}, std::pair{camera.aspect_ratio, "aspect_ratio"},
        std::pair{camera.min_range_m, "min_range_m"}, std::pair{camera.max_range_m, "max_range_m"}}) {
    AVS_RETURN_IF_ERROR(RequireFinite(value, what, field));
  }
  if (camera.horizontal_fov_rad <= 0.0 || camera.horizontal_fov_rad >= kPi) {
    return absl::InvalidArgumentError(
        absl::StrCat("camera: horizontal_fov_rad must be in (0, pi), got ", camera.horizontal_fov_rad));
  }
  if (camera.aspect_ratio <= 0.0) {
    return absl::InvalidArgumentError(absl::StrCat("camera: aspect_ratio must be > 0, got ", camera.aspect_ratio));
  }
  if (camera.min_range_m < 0.0 || camera.max_range_m <= camera.min_range_m) {
    return absl::InvalidArgumentError(absl::StrCat("camera: need 0 <= min_range_m < max_range_m, got ",
                                                   camera.min_range_m, " and ", camera.max_range_m));
  }
  return absl::OkStatus();
}

absl::Status ValidateView(const View& view, const std::string& what) {
  for (const auto& [value, field] : {std::pair{view.x_m, "x_m"}, std::pair{view.y_m, "y_m"}, std::pair{view.z_m, "z_m"},
                                     std::pair{view.yaw_rad, "yaw_rad"}, std::pair{view.tilt_rad, "tilt_rad"}}) {
    AVS_RETURN_IF_ERROR(RequireFinite(value, what, field));
  }
  if (std::abs(view.tilt_rad) >= 0.5 * kPi) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": tilt_rad must be in (-pi/2, pi/2), got ", view.tilt_rad));
  }
  return absl::OkStatus();
}

absl::Status ValidatePose(const Pose2& pose, const std::string& what) {
  for (const auto& [value, field] :
       {std::pair{pose.x_m, "x_m"}, std::pair{pose.y_m, "y_m"}, std::pair{pose.yaw_rad, "yaw_rad"}}) {
    AVS_RETURN_IF_ERROR(RequireFinite(value, what, field));
  }
  return absl::OkStatus();
}

ViewFrustum::ViewFrustum(const View& view, const CameraModel& camera) : ox_(view.x_m), oy_(view.y_m), oz_(view.z_m) {
  const double cy = std::cos(view.yaw_rad), sy = std::sin(view.yaw_rad);
  const double ct = std::cos(view.tilt_rad), st = std::sin(view.tilt_rad);
  fx_ = ct * cy;
  fy_ = ct * sy;
  fz_ = st;
  lx_ = -sy;
  ly_ = cy;
  ux_ = -st * cy;
  uy_ = -st * sy;
  uz_ = ct;
  tan_half_h_ = std::tan(0.5 * camera.horizontal_fov_rad);
  tan_half_v_ = tan_half_h_ / camera.aspect_ratio;
  min_range_sq_ = camera.min_range_m * camera.min_range_m;
  max_range_sq_ = camera.max_range_m * camera.max_range_m;
}

bool RoomBounds::ContainsXY(double x, double y) const {
  bool inside = false;
  const size_t n = polygon.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const Point2& a = polygon[i];
    const Point2& b = polygon[j];
    if ((a.y_m > y) != (b.y_m > y)) {
      const double x_cross = a.x_m + (y - a.y_m) * (b.x_m - a.x_m) / (b.y_m - a.y_m);
      if (x < x_cross) inside = !inside;
    }
  }
  return inside;
}

void RoomBounds::BoundingBox(double* x_min, double* y_min, double* x_max, double* y_max) const {
  *x_min = *y_min = std::numeric_limits<double>::infinity();
  *x_max = *y_max = -std::numeric_limits<double>::infinity();
  for (const Point2& p : polygon) {
    *x_min = std::min(*x_min, p.x_m);
    *y_min = std::min(*y_min, p.y_m);
    *x_max = std::max(*x_max, p.x_m);
    *y_max = std::max(*y_max, p.y_m);
  }
}

absl::Status ValidateRoomBounds(const RoomBounds& bounds) {
  if (bounds.polygon.size() < 3) {
    return absl::InvalidArgumentError(
        absl::StrCat("room bounds: polygon needs at least 3 vertices, got ", bounds.polygon.size()));
  }
  double twice_area = 0.0;
  for (size_t i = 0; i < bounds.polygon.size(); ++i) {
    const Point2& a = bounds.polygon[i];
    const Point2& b = bounds.polygon[(i + 1) % bounds.polygon.size()];
    if (!std::isfinite(a.x_m) || !std::isfinite(a.y_m)) {
      return absl::InvalidArgumentError(absl::StrCat("room bounds: vertex ", i, " is not finite"));
    }
    twice_area += a.x_m * b.y_m - b.x_m * a.y_m;
  }
  if (std::abs(twice_area) < 1e-9) return absl::InvalidArgumentError("room bounds: polygon has zero area");
  if (!std::isfinite(bounds.z_min_m) || !std::isfinite(bounds.z_max_m) || bounds.z_max_m <= bounds.z_min_m) {
    return absl::InvalidArgumentError(
        absl::StrCat("room bounds: need finite z_min_m < z_max_m, got ", bounds.z_min_m, " and ", bounds.z_max_m));
  }
  return absl::OkStatus();
}

RoomBounds RectangleBounds(double x0, double y0, double x1, double y1, double z_min_m, double z_max_m) {
  RoomBounds b;
  b.polygon = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  b.z_min_m = z_min_m;
  b.z_max_m = z_max_m;
  return b;
}

}  // namespace avs::offboard::views
