#include "offboard/mapping/geometry.h"

#include <numbers>

#include "absl/strings/str_format.h"

namespace avs::offboard::mapping {

double WrapAngle(double a) {
  if (!std::isfinite(a)) return a;
  constexpr double kPi = std::numbers::pi;
  if (a > -kPi && a <= kPi) return a;
  a = std::remainder(a, 2.0 * kPi);  // [-pi, pi]
  return a <= -kPi ? a + 2.0 * kPi : a;
}

Pose2 Interpolate(const Pose2& a, const Pose2& b, double t) {
  return {a.p + t * (b.p - a.p), WrapAngle(a.yaw_rad + t * WrapAngle(b.yaw_rad - a.yaw_rad))};
}

Matrix3 Multiply(const Matrix3& a, const Matrix3& b) {
  Matrix3 c{};
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) c[3 * r + j] += a[3 * r + k] * b[3 * k + j];
    }
  }
  return c;
}

Matrix3 Transpose(const Matrix3& a) { return {a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]}; }

bool Invert(const Matrix3& a, Matrix3* out) {
  const double c00 = a[4] * a[8] - a[5] * a[7], c01 = a[5] * a[6] - a[3] * a[8], c02 = a[3] * a[7] - a[4] * a[6];
  const double det = a[0] * c00 + a[1] * c01 + a[2] * c02;
  if (!std::isfinite(det) || !(std::fabs(det) > 1e-300)) return false;
  const double inv = 1.0 / det;
  const Matrix3 m = {c00 * inv, (a[2] * a[7] - a[1] * a[8]) * inv, (a[1] * a[5] - a[2] * a[4]) * inv,
                     c01 * inv, (a[0] * a[8] - a[2] * a[6]) * inv, (a[2] * a[3] - a[0] * a[5]) * inv,
                     c02 * inv, (a[1] * a[6] - a[0] * a[7]) * inv, (a[0] * a[4] - a[1] * a[3]) * inv};
  for (double v : m) {
    if (!std::isfinite(v)) return false;
  }
  *out = m;
  return true;
}

std::string ToString(Vec2 p) { return absl::StrFormat("(%.3f, %.3f)", p.x, p.y); }

std::string ToString(const Pose2& X) { return absl::StrFormat("(%.3f, %.3f, %.3f)", X.p.x, X.p.y, X.yaw_rad); }

}  // namespace avs::offboard::mapping
