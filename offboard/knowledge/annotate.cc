#include "offboard/knowledge/annotate.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace avs::offboard::knowledge {
namespace {

double Cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

double ColourDistance(const std::array<int, 3>& a, const std::array<int, 3>& b) {
  double s = 0.0;
  for (int i = 0; i < 3; ++i) s += static_cast<double>(a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

}  // namespace

std::vector<std::string> ShapeClassNames() { return {"elongated", "rectangular", "square", "irregular"}; }
std::vector<std::string> SizeClassNames() { return {"small", "medium", "large", "very_large"}; }

std::vector<std::string> AppearanceClassNames(std::span<const std::string> categories) {
  std::vector<std::string> out;
  out.reserve(categories.size());
  for (const std::string& c : categories) out.push_back(c + "_like");
  return out;
}

double PolygonArea(std::span<const Point2> polygon) {
  double twice = 0.0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Point2& a = polygon[i];
    const Point2& b = polygon[(i + 1) % polygon.size()];
    twice += a[0] * b[1] - b[0] * a[1];
  }
  return 0.5 * std::fabs(twice);
}

// Andrew's monotone chain.
std::vector<Point2> ConvexHull(std::span<const Point2> points) {
  std::vector<Point2> p(points.begin(), points.end());
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  std::vector<Point2> hull(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && Cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

// The minimum-area enclosing rectangle has a side collinear with a hull edge; try each.
double MinAreaRectangleAspect(std::span<const Point2> polygon) {
  const std::vector<Point2> hull = ConvexHull(polygon);
  double best_area = std::numeric_limits<double>::infinity();
  double best_aspect = 1.0;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Point2& a = hull[i];
    const Point2& b = hull[(i + 1) % hull.size()];
    const double len = std::hypot(b[0] - a[0], b[1] - a[1]);
    if (len <= 0.0) continue;
    const double ux = (b[0] - a[0]) / len, uy = (b[1] - a[1]) / len;
    double min_u = std::numeric_limits<double>::infinity(), max_u = -min_u;
    double min_v = min_u, max_v = -min_u;
    for (const Point2& q : hull) {
      const double u = (q[0] - a[0]) * ux + (q[1] - a[1]) * uy;
      const double v = -(q[0] - a[0]) * uy + (q[1] - a[1]) * ux;
      min_u = std::min(min_u, u), max_u = std::max(max_u, u);
      min_v = std::min(min_v, v), max_v = std::max(max_v, v);
    }
    const double w = max_u - min_u, h = max_v - min_v;
    if (w * h < best_area && std::min(w, h) > 0.0) {
      best_area = w * h;
      best_aspect = std::max(w, h) / std::min(w, h);
    }
  }
  return best_aspect;
}

int ShapeClass(std::span<const Point2> polygon, const AnnotationRules& rules) {
  const double hull_area = PolygonArea(ConvexHull(polygon));
  const double convexity = hull_area > 0.0 ? PolygonArea(polygon) / hull_area : 1.0;
  if (convexity < rules.irregular_max_convexity) return 3;
  const double aspect = MinAreaRectangleAspect(polygon);
  if (aspect >= rules.elongated_min_aspect) return 0;
  if (aspect <= rules.square_max_aspect) return 2;
  return 1;
}

int SizeClass(double area_m2, const AnnotationRules& rules) {
  for (int i = 0; i < 3; ++i) {
    if (area_m2 < rules.size_upper_bounds_m2[i]) return i;
  }
  return 3;
}

int NearestLook(const RoomLook& look, std::span<const RoomLook> references, const AnnotationRules& rules) {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < references.size(); ++i) {
    const RoomLook& r = references[i];
    const double d = ColourDistance(look.wall_rgb, r.wall_rgb) + ColourDistance(look.floor_rgb, r.floor_rgb) +
                     (look.floor_pattern == r.floor_pattern ? 0.0 : rules.pattern_mismatch_penalty);
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

}  // namespace avs::offboard::knowledge
