// Small 2-D geometry vocabulary for the simulator's world model: points and
// vectors (Vec2), rigid planar poses (Pose2) and the segment and polygon
// predicates that world validation and the obstacle index are built from.
//
// Conventions: metres and radians; right-handed frames with z up (REP-103), so a
// positive yaw turns x towards y (counter-clockwise seen from above). A pose
// `X_a_b` is frame b expressed in frame a; `X_a_b * p_b` gives the point in a.
// Everything here is a pure function of its arguments and is thread-safe.
#pragma once

#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace avs::sim {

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
// z component of the 3-D cross product; > 0 when b is counter-clockwise of a.
constexpr double Cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
inline double Norm(Vec2 a) { return std::hypot(a.x, a.y); }
inline Vec2 Rotate(Vec2 v, double yaw_rad) {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  return {c * v.x - s * v.y, s * v.x + c * v.y};
}
// Wraps an angle to (-pi, pi].
double WrapAngle(double angle_rad);

// A rigid transform in the plane: translation `p` (metres) and rotation `yaw_rad`.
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

// Axis-aligned bounding box; empty when min > max.
struct Box2 {
  Vec2 min{INFINITY, INFINITY};
  Vec2 max{-INFINITY, -INFINITY};
  void Extend(Vec2 p) {
    min = {std::fmin(min.x, p.x), std::fmin(min.y, p.y)};
    max = {std::fmax(max.x, p.x), std::fmax(max.y, p.y)};
  }
  bool Overlaps(const Box2& o) const {
    return min.x <= o.max.x && o.min.x <= max.x && min.y <= o.max.y && o.min.y <= max.y;
  }
};

// ---- Segments --------------------------------------------------------------

double PointSegmentDistance(Vec2 p, Vec2 a, Vec2 b);
// True if closed segments ab and cd share at least one point.
bool SegmentsIntersect(Vec2 a, Vec2 b, Vec2 c, Vec2 d);
// True if ab and cd cross at a single point interior to both (no touching, no
// collinear overlap).
bool SegmentsCrossProperly(Vec2 a, Vec2 b, Vec2 c, Vec2 d);
double SegmentSegmentDistance(Vec2 a, Vec2 b, Vec2 c, Vec2 d);

// ---- Polygons (vertex lists, implicitly closed) ----------------------------

using Polygon = std::vector<Vec2>;
using Triangle = std::array<Vec2, 3>;

// Positive for counter-clockwise vertex order (shoelace formula).
double SignedArea(const Polygon& poly);
Box2 BoundingBox(const Polygon& poly);
// Crossing-number test. Points on the boundary may go either way; use
// DistanceToBoundary to decide those with a tolerance.
bool PointInPolygon(Vec2 p, const Polygon& poly);
double DistanceToBoundary(Vec2 p, const Polygon& poly);

// OK if `poly` is a simple (not self-intersecting), non-degenerate,
// counter-clockwise polygon with at least three distinct vertices and an area of
// at least `min_area_m2`; otherwise InvalidArgument saying what is wrong
// (without a location: callers prefix it).
absl::Status ValidateSimpleCcwPolygon(const Polygon& poly, double min_area_m2);

// Ear-clipping triangulation of a simple counter-clockwise polygon; the
// triangles are counter-clockwise and their areas sum to the polygon's.
std::vector<Triangle> Triangulate(const Polygon& poly);
// Area of the intersection of a convex CCW polygon with a triangle
// (Sutherland–Hodgman clipping).
double ConvexIntersectionArea(const Polygon& convex_ccw, const Triangle& tri);
// Area of the intersection of two simple polygons given by their triangulations.
double IntersectionArea(const std::vector<Triangle>& a, const std::vector<Triangle>& b);

// A stretch of boundary two polygons have in common: both have an edge through
// it (collinear within `tolerance_m`, overlapping by more than `tolerance_m`).
struct SharedEdge {
  Vec2 a;
  Vec2 b;
};
std::vector<SharedEdge> SharedBoundary(const Polygon& p, const Polygon& q, double tolerance_m);

// The corners of an oriented rectangle (counter-clockwise), centre `pose.p`,
// extent `size_x_m` along the pose's x axis and `size_y_m` along its y axis.
Polygon OrientedRectangle(const Pose2& pose, double size_x_m, double size_y_m);

}  // namespace avs::sim
