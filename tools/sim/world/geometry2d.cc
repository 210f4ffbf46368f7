#include "tools/sim/world/geometry2d.h"

#include <algorithm>
#include <numbers>

#include "absl/strings/str_cat.h"

namespace avs::sim {
namespace {

std::string Fmt(Vec2 p) { return absl::StrCat("[", p.x, ", ", p.y, "]"); }

// Orientation of c relative to the directed line ab: +1 left, -1 right, 0 on it
// (within a tolerance scaled by the segment lengths).
int Orient(Vec2 a, Vec2 b, Vec2 c) {
  const double cross = Cross(b - a, c - a);
  const double scale = Norm(b - a) * Norm(c - a);
  if (std::fabs(cross) <= 1e-12 * scale) return 0;
  return cross > 0 ? 1 : -1;
}

// For c collinear with ab: is c within the bounding box of ab?
bool OnSegment(Vec2 a, Vec2 b, Vec2 c) {
  return std::fmin(a.x, b.x) - 1e-12 <= c.x && c.x <= std::fmax(a.x, b.x) + 1e-12 &&
         std::fmin(a.y, b.y) - 1e-12 <= c.y && c.y <= std::fmax(a.y, b.y) + 1e-12;
}

bool PointInTriangleInclusive(Vec2 p, Vec2 a, Vec2 b, Vec2 c) {
  return Cross(b - a, p - a) >= 0 && Cross(c - b, p - b) >= 0 && Cross(a - c, p - c) >= 0;
}

}  // namespace

double WrapAngle(double angle_rad) {
  constexpr double kPi = std::numbers::pi;
  double a = std::fmod(angle_rad + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

double PointSegmentDistance(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double len2 = Dot(ab, ab);
  double t = len2 > 0.0 ? Dot(p - a, ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return Norm(p - (a + t * ab));
}

bool SegmentsIntersect(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const int o1 = Orient(a, b, c), o2 = Orient(a, b, d);
  const int o3 = Orient(c, d, a), o4 = Orient(c, d, b);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  // Touching or collinear: some endpoint lies on the other segment.
  if (o1 == 0 && OnSegment(a, b, c)) return true;
  if (o2 == 0 && OnSegment(a, b, d)) return true;
  if (o3 == 0 && OnSegment(c, d, a)) return true;
  if (o4 == 0 && OnSegment(c, d, b)) return true;
  return false;
}

bool SegmentsCrossProperly(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const int o1 = Orient(a, b, c), o2 = Orient(a, b, d);
  const int o3 = Orient(c, d, a), o4 = Orient(c, d, b);
  return o1 * o2 < 0 && o3 * o4 < 0;
}

double SegmentSegmentDistance(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  if (SegmentsIntersect(a, b, c, d)) return 0.0;
  return std::fmin(std::fmin(PointSegmentDistance(a, c, d), PointSegmentDistance(b, c, d)),
                   std::fmin(PointSegmentDistance(c, a, b), PointSegmentDistance(d, a, b)));
}

double SignedArea(const Polygon& poly) {
  double twice = 0.0;
  for (size_t i = 0, n = poly.size(); i < n; ++i) twice += Cross(poly[i], poly[(i + 1) % n]);
  return 0.5 * twice;
}

Box2 BoundingBox(const Polygon& poly) {
  Box2 box;
  for (Vec2 p : poly) box.Extend(p);
  return box;
}

bool PointInPolygon(Vec2 p, const Polygon& poly) {
  bool inside = false;
  for (size_t i = 0, n = poly.size(), j = n - 1; i < n; j = i++) {
    const Vec2 a = poly[i], b = poly[j];
    if ((a.y > p.y) != (b.y > p.y)) {
      const double x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
      if (p.x < x) inside = !inside;
    }
  }
  return inside;
}

double DistanceToBoundary(Vec2 p, const Polygon& poly) {
  double best = INFINITY;
  for (size_t i = 0, n = poly.size(); i < n; ++i) {
    best = std::fmin(best, PointSegmentDistance(p, poly[i], poly[(i + 1) % n]));
  }
  return best;
}

absl::Status ValidateSimpleCcwPolygon(const Polygon& poly, double min_area_m2) {
  const size_t n = poly.size();
  if (n < 3) {
    return absl::InvalidArgumentError(
        absl::StrCat("degenerate polygon: needs at least 3 vertices, got ", n));
  }
  for (size_t i = 0; i < n; ++i) {
    const size_t j = (i + 1) % n;
    if (Norm(poly[j] - poly[i]) < 1e-9) {
      return absl::InvalidArgumentError(absl::StrCat("degenerate polygon: vertices ", i, " and ", j,
                                                     " coincide at ", Fmt(poly[i])));
    }
  }
  for (size_t i = 0; i < n; ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % n];
    for (size_t j = i + 1; j < n; ++j) {
      const Vec2 c = poly[j], d = poly[(j + 1) % n];
      const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
      if (adjacent) {
        // Adjacent edges share one vertex; they must not fold back over each other.
        const Vec2 shared = j == i + 1 ? b : a;
        const Vec2 u = (j == i + 1 ? a : b) - shared;
        const Vec2 v = (j == i + 1 ? d : c) - shared;
        if (std::fabs(Cross(u, v)) <= 1e-12 * Norm(u) * Norm(v) && Dot(u, v) > 0) {
          return absl::InvalidArgumentError(absl::StrCat(
              "self-intersecting polygon: edges ", i, " and ", j, " fold back over each other at ",
              Fmt(shared)));
        }
        continue;
      }
      if (SegmentsIntersect(a, b, c, d)) {
        return absl::InvalidArgumentError(absl::StrCat("self-intersecting polygon: edge ", i, " ",
                                                       Fmt(a), "-", Fmt(b), " meets edge ", j, " ",
                                                       Fmt(c), "-", Fmt(d)));
      }
    }
  }
  const double area = SignedArea(poly);
  if (std::fabs(area) < min_area_m2) {
    return absl::InvalidArgumentError(absl::StrCat("degenerate polygon: area ", std::fabs(area),
                                                   " m^2 is below the minimum of ", min_area_m2,
                                                   " m^2"));
  }
  if (area < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("polygon is clockwise (signed area ", area,
                     " m^2); list the vertices counter-clockwise"));
  }
  return absl::OkStatus();
}

std::vector<Triangle> Triangulate(const Polygon& poly) {
  std::vector<Vec2> v = poly;
  // Collinear vertices add nothing to the shape but would make zero-area ears.
  for (bool changed = true; changed && v.size() > 3;) {
    changed = false;
    for (size_t i = 0; i < v.size() && v.size() > 3; ++i) {
      const Vec2 a = v[(i + v.size() - 1) % v.size()], b = v[i], c = v[(i + 1) % v.size()];
      if (std::fabs(Cross(b - a, c - b)) <= 1e-12 * Norm(b - a) * Norm(c - b)) {
        v.erase(v.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
        break;
      }
    }
  }
  std::vector<Triangle> out;
  while (v.size() > 3) {
    const size_t n = v.size();
    bool clipped = false;
    for (size_t i = 0; i < n && !clipped; ++i) {
      const size_t ip = (i + n - 1) % n, in = (i + 1) % n;
      const Vec2 a = v[ip], b = v[i], c = v[in];
      if (Cross(b - a, c - b) <= 0) continue;  // reflex or flat: not an ear
      bool ear = true;
      for (size_t j = 0; j < n && ear; ++j) {
        if (j == ip || j == i || j == in) continue;
        if (v[j] == a || v[j] == b || v[j] == c) continue;
        if (PointInTriangleInclusive(v[j], a, b, c)) ear = false;
      }
      if (!ear) continue;
      out.push_back({a, b, c});
      v.erase(v.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
    }
    if (!clipped) break;  // only for invalid input; the fan below keeps the area
  }
  for (size_t i = 1; i + 1 < v.size(); ++i) out.push_back({v[0], v[i], v[i + 1]});
  return out;
}

double ConvexIntersectionArea(const Polygon& convex_ccw, const Triangle& tri) {
  std::vector<Vec2> subject(tri.begin(), tri.end());
  std::vector<Vec2> next;
  const size_t m = convex_ccw.size();
  for (size_t k = 0; k < m && !subject.empty(); ++k) {
    const Vec2 c0 = convex_ccw[k], c1 = convex_ccw[(k + 1) % m];
    const Vec2 edge = c1 - c0;
    auto side = [&](Vec2 p) { return Cross(edge, p - c0); };
    next.clear();
    for (size_t i = 0, n = subject.size(); i < n; ++i) {
      const Vec2 s = subject[i], e = subject[(i + 1) % n];
      const double ds = side(s), de = side(e);
      if (ds >= 0) next.push_back(s);
      if ((ds >= 0) != (de >= 0)) next.push_back(s + (ds / (ds - de)) * (e - s));
    }
    subject.swap(next);
  }
  return subject.size() < 3 ? 0.0 : std::fabs(SignedArea(subject));
}

double IntersectionArea(const std::vector<Triangle>& a, const std::vector<Triangle>& b) {
  double area = 0.0;
  for (const Triangle& ta : a) {
    const Polygon pa(ta.begin(), ta.end());
    const Box2 ba = BoundingBox(pa);
    for (const Triangle& tb : b) {
      if (!ba.Overlaps(BoundingBox(Polygon(tb.begin(), tb.end())))) continue;
      area += ConvexIntersectionArea(pa, tb);
    }
  }
  return area;
}

std::vector<SharedEdge> SharedBoundary(const Polygon& p, const Polygon& q, double tolerance_m) {
  std::vector<SharedEdge> out;
  for (size_t i = 0, n = p.size(); i < n; ++i) {
    const Vec2 a = p[i], b = p[(i + 1) % n];
    const double len = Norm(b - a);
    if (len <= 0) continue;
    const Vec2 u = (1.0 / len) * (b - a);
    for (size_t j = 0, m = q.size(); j < m; ++j) {
      const Vec2 c = q[j], d = q[(j + 1) % m];
      if (std::fabs(Cross(u, c - a)) > tolerance_m || std::fabs(Cross(u, d - a)) > tolerance_m) continue;
      const double tc = Dot(u, c - a), td = Dot(u, d - a);
      const double lo = std::fmax(0.0, std::fmin(tc, td));
      const double hi = std::fmin(len, std::fmax(tc, td));
      if (hi - lo > tolerance_m) out.push_back({a + lo * u, a + hi * u});
    }
  }
  // A wall split by collinear vertices (e.g. where a neighbour's wall meets it)
  // is still one wall: merge collinear pieces that touch or overlap.
  for (bool merged = true; merged;) {
    merged = false;
    for (size_t i = 0; i < out.size() && !merged; ++i) {
      const double len = Norm(out[i].b - out[i].a);
      const Vec2 u = (1.0 / len) * (out[i].b - out[i].a);
      for (size_t j = i + 1; j < out.size() && !merged; ++j) {
        const SharedEdge& e = out[j];
        if (std::fabs(Cross(u, e.a - out[i].a)) > tolerance_m ||
            std::fabs(Cross(u, e.b - out[i].a)) > tolerance_m) {
          continue;
        }
        const double ta = Dot(u, e.a - out[i].a), tb = Dot(u, e.b - out[i].a);
        if (std::fmin(ta, tb) > len + tolerance_m || std::fmax(ta, tb) < -tolerance_m) continue;
        const double lo = std::fmin(0.0, std::fmin(ta, tb));
        const double hi = std::fmax(len, std::fmax(ta, tb));
        out[i] = {out[i].a + lo * u, out[i].a + hi * u};
        out.erase(out.begin() + static_cast<std::ptrdiff_t>(j));
        merged = true;
      }
    }
  }
  return out;
}

Polygon OrientedRectangle(const Pose2& pose, double size_x_m, double size_y_m) {
  const double hx = 0.5 * size_x_m, hy = 0.5 * size_y_m;
  return {pose * Vec2{-hx, -hy}, pose * Vec2{hx, -hy}, pose * Vec2{hx, hy}, pose * Vec2{-hx, hy}};
}

}  // namespace avs::sim
