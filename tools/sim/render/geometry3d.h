// Minimal 3-D rigid-body vocabulary for the simulator's cameras: points and
// vectors (Vec3), rotation matrices (Mat3) and rigid transforms (Rigid3).
//
// Conventions follow tools/sim/world/geometry2d.h: metres and radians,
// right-handed frames (REP-103), and Drake's monogram notation — `X_a_b` is frame
// b expressed in frame a, so `X_a_b * p_b` is the point in frame a and
// `X_a_b * X_b_c` is X_a_c. Everything is a pure value type and thread-safe.
#pragma once

#include <array>
#include <cmath>

#include "tools/sim/world/geometry2d.h"

namespace avs::sim::render {

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;

  friend constexpr Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
  friend constexpr Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
  friend constexpr Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
  friend constexpr Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
  friend constexpr Vec3 operator*(Vec3 a, double s) { return {s * a.x, s * a.y, s * a.z}; }
  friend constexpr bool operator==(Vec3 a, Vec3 b) = default;
};

constexpr double Dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 Cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline double Norm(Vec3 a) { return std::sqrt(Dot(a, a)); }
inline Vec3 Normalized(Vec3 a) { return (1.0 / Norm(a)) * a; }
inline bool IsFinite(Vec3 a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }

// A 3×3 matrix, row-major.
struct Mat3 {
  std::array<double, 9> m{1, 0, 0, 0, 1, 0, 0, 0, 1};

  double operator()(int r, int c) const { return m[static_cast<size_t>(3 * r + c)]; }
  Vec3 Row(int r) const { return {(*this)(r, 0), (*this)(r, 1), (*this)(r, 2)}; }
  Vec3 Col(int c) const { return {(*this)(0, c), (*this)(1, c), (*this)(2, c)}; }

  static Mat3 FromColumns(Vec3 c0, Vec3 c1, Vec3 c2) {
    return {{c0.x, c1.x, c2.x, c0.y, c1.y, c2.y, c0.z, c1.z, c2.z}};
  }
  // Right-handed rotations about the coordinate axes.
  static Mat3 RotX(double a) {
    const double c = std::cos(a), s = std::sin(a);
    return {{1, 0, 0, 0, c, -s, 0, s, c}};
  }
  static Mat3 RotY(double a) {
    const double c = std::cos(a), s = std::sin(a);
    return {{c, 0, s, 0, 1, 0, -s, 0, c}};
  }
  static Mat3 RotZ(double a) {
    const double c = std::cos(a), s = std::sin(a);
    return {{c, -s, 0, s, c, 0, 0, 0, 1}};
  }

  Mat3 Transposed() const { return FromColumns(Row(0), Row(1), Row(2)); }
  friend Vec3 operator*(const Mat3& a, Vec3 v) { return {Dot(a.Row(0), v), Dot(a.Row(1), v), Dot(a.Row(2), v)}; }
  friend Mat3 operator*(const Mat3& a, const Mat3& b) { return FromColumns(a * b.Col(0), a * b.Col(1), a * b.Col(2)); }
};

// A rigid transform: rotation R and translation t, p_a = R * p_b + t.
struct Rigid3 {
  Mat3 R;
  Vec3 t;

  // The planar pose lifted to 3-D (rotation about z, translation in the floor plane).
  static Rigid3 FromPose2(const sim::Pose2& X, double z_m = 0.0) { return {Mat3::RotZ(X.yaw_rad), {X.p.x, X.p.y, z_m}}; }

  friend Vec3 operator*(const Rigid3& X_a_b, Vec3 p_b) { return X_a_b.R * p_b + X_a_b.t; }
  friend Rigid3 operator*(const Rigid3& X_a_b, const Rigid3& X_b_c) { return {X_a_b.R * X_b_c.R, X_a_b * X_b_c.t}; }
  Rigid3 Inverse() const {
    const Mat3 Rt = R.Transposed();
    return {Rt, -(Rt * t)};
  }
  // A direction (rotation only).
  Vec3 Rotate(Vec3 v_b) const { return R * v_b; }
};

}  // namespace avs::sim::render
