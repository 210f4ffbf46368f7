// Planar geometry for the server's mapping: points (Vec2), rigid poses (Pose2)
// and integer grid cells (CellIndex), shared by the occupancy grid, the scan
// matcher, the planner and the frontier finder.
//
// Conventions (REP-103/105): metres and radians, right-handed with z up, yaw
// counter-clockwise from +x. `X_a_b` is frame b expressed in frame a (Drake's
// monogram notation): `X_map_odom * X_odom_base == X_map_base`, and
// `X_a_b * p_b` is the point in a. Pure value types, thread-compatible.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>

namespace avs::offboard::mapping {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;

  friend constexpr Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
  friend constexpr Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
  friend constexpr Vec2 operator-(Vec2 a) { return {-a.x, -a.y}; }
  friend constexpr Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
  friend constexpr Vec2 operator*(Vec2 a, double s) { return {s * a.x, s * a.y}; }
  friend constexpr bool operator==(Vec2 a, Vec2 b) = default;
};

constexpr double Dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
inline double Norm(Vec2 a) { return std::hypot(a.x, a.y); }
inline Vec2 Rotate(Vec2 v, double yaw_rad) {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  return {c * v.x - s * v.y, s * v.x + c * v.y};
}
inline bool IsFinite(Vec2 v) { return std::isfinite(v.x) && std::isfinite(v.y); }

// Wraps an angle to (-pi, pi]. Non-finite input comes back unchanged.
double WrapAngle(double angle_rad);

// A rigid transform in the plane.
struct Pose2 {
  Vec2 p;
  double yaw_rad = 0.0;

  // X_a_c = X_a_b * X_b_c.
  friend Pose2 operator*(const Pose2& X_a_b, const Pose2& X_b_c) {
    return {X_a_b.p + Rotate(X_b_c.p, X_a_b.yaw_rad), WrapAngle(X_a_b.yaw_rad + X_b_c.yaw_rad)};
  }
  // p_a = X_a_b * p_b.
  friend Vec2 operator*(const Pose2& X_a_b, Vec2 p_b) { return X_a_b.p + Rotate(p_b, X_a_b.yaw_rad); }
  Pose2 Inverse() const { return {Rotate(-p, -yaw_rad), WrapAngle(-yaw_rad)}; }
};

inline bool IsFinite(const Pose2& X) { return IsFinite(X.p) && std::isfinite(X.yaw_rad); }

// The pose a fraction t ∈ [0, 1] of the way from a to b: position linearly,
// heading along the shorter arc.
Pose2 Interpolate(const Pose2& a, const Pose2& b, double t);

// "(x, y)" and "(x, y, yaw)" with millimetre / milliradian precision, for messages.
std::string ToString(Vec2 p);
std::string ToString(const Pose2& X);

// Row-major 3×3 matrix over planar pose increments (x m, y m, yaw rad): pose
// covariances and information matrices.
using Matrix3 = std::array<double, 9>;
Matrix3 Multiply(const Matrix3& a, const Matrix3& b);
Matrix3 Transpose(const Matrix3& a);
// Inverse by cofactors; false (and *out unchanged) if singular or not finite.
bool Invert(const Matrix3& a, Matrix3* out);

// A cell of a grid lattice: integer coordinates, cell (x, y) covering
// [x, x + 1) × [y, y + 1) in units of the grid resolution from the lattice origin.
struct CellIndex {
  int x = 0;
  int y = 0;
  friend constexpr bool operator==(CellIndex a, CellIndex b) = default;
};

}  // namespace avs::offboard::mapping
