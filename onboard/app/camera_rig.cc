#include "onboard/app/camera_rig.h"

#include <algorithm>
#include <cmath>

namespace avs::onboard::app {
namespace {

cv::Matx33d RotZ(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {c, -s, 0, s, c, 0, 0, 0, 1};
}

// A right-handed rotation about y by `a` takes x towards −z: a camera_link
// (x forward) pitched by a looks DOWN. Tilting up by t is RotY(−t).
cv::Matx33d RotY(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {c, 0, s, 0, 1, 0, -s, 0, c};
}

// camera_link (x forward, y left, z up) → camera_optical (z forward, x right, y down).
const cv::Matx33d kR_link_optical(0, 0, 1,   //
                                  -1, 0, 0,  //
                                  0, -1, 0);

cv::Vec3d ToVec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

}  // namespace

perception::Rigid3 X_base_rgb_optical(const PanTiltConfig& unit, double pan_rad, double tilt_rad) {
  return {RotZ(unit.yaw_offset_rad + pan_rad) * RotY(-tilt_rad) * kR_link_optical, ToVec(unit.center_m)};
}

perception::Rigid3 X_base_depth_optical(const DepthCameraConfig& depth) {
  return {RotZ(depth.yaw_rad) * RotY(-depth.tilt_rad) * kR_link_optical, ToVec(depth.mount_m)};
}

perception::Rigid3 Lift(const control::Pose2& X) { return {RotZ(X.yaw), cv::Vec3d(X.x, X.y, 0.0)}; }

perception::CameraIntrinsics RgbIntrinsics(const RgbCameraConfig& rgb) {
  return perception::CameraIntrinsics::FromHorizontalFov(rgb.width_px, rgb.height_px, rgb.horizontal_fov_rad);
}

perception::CameraIntrinsics DepthIntrinsics(const DepthCameraConfig& depth) {
  perception::CameraIntrinsics K =
      perception::CameraIntrinsics::FromHorizontalFov(depth.width_px, depth.height_px, depth.horizontal_fov_rad);
  K.fy = 0.5 * depth.height_px / std::tan(0.5 * depth.vertical_fov_rad);
  return K;
}

avs::v1::Pose3D ToPose3D(const perception::Rigid3& X) {
  avs::v1::Pose3D out;
  out.mutable_position()->set_x(X.t[0]);
  out.mutable_position()->set_y(X.t[1]);
  out.mutable_position()->set_z(X.t[2]);
  // Rotation matrix → unit quaternion (Shepperd's method: the largest of w, x,
  // y, z first, for numerical stability).
  const cv::Matx33d& R = X.R;
  const double trace = R(0, 0) + R(1, 1) + R(2, 2);
  double w, x, y, z;
  if (trace > 0) {
    const double s = 2.0 * std::sqrt(1.0 + trace);
    w = 0.25 * s;
    x = (R(2, 1) - R(1, 2)) / s;
    y = (R(0, 2) - R(2, 0)) / s;
    z = (R(1, 0) - R(0, 1)) / s;
  } else if (R(0, 0) > R(1, 1) && R(0, 0) > R(2, 2)) {
    const double s = 2.0 * std::sqrt(1.0 + R(0, 0) - R(1, 1) - R(2, 2));
    w = (R(2, 1) - R(1, 2)) / s;
    x = 0.25 * s;
    y = (R(0, 1) + R(1, 0)) / s;
    z = (R(0, 2) + R(2, 0)) / s;
  } else if (R(1, 1) > R(2, 2)) {
    const double s = 2.0 * std::sqrt(1.0 + R(1, 1) - R(0, 0) - R(2, 2));
    w = (R(0, 2) - R(2, 0)) / s;
    x = (R(0, 1) + R(1, 0)) / s;
    y = 0.25 * s;
    z = (R(1, 2) + R(2, 1)) / s;
  } else {
    const double s = 2.0 * std::sqrt(1.0 + R(2, 2) - R(0, 0) - R(1, 1));
    w = (R(1, 0) - R(0, 1)) / s;
    x = (R(0, 2) + R(2, 0)) / s;
    y = (R(1, 2) + R(2, 1)) / s;
    z = 0.25 * s;
  }
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  out.mutable_orientation()->set_w(w / n);
  out.mutable_orientation()->set_x(x / n);
  out.mutable_orientation()->set_y(y / n);
  out.mutable_orientation()->set_z(z / n);
  return out;
}

}  // namespace avs::onboard::app
