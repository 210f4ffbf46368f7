// Property annotation of annotated floor plans: the discrete shape, size and appearance
// class of a room, as the paper's authors labelled the rooms of the COLD database before
// counting (§VI-B). avs-learn-knowledge applies these rules to every room of the floor plans
// it counts over; the place map should classify what the robot senses into the same classes
// (their names and order are written to learned.yaml).
//
// Classes (thresholds in AnnotationRules, documented in offboard/knowledge/README.md):
//   shape       from the outline: `irregular` if area / convex-hull area < irregular_max_convexity,
//               else by the aspect ratio of the minimum-area bounding rectangle:
//               `elongated` (>= elongated_min_aspect), `square` (<= square_max_aspect),
//               `rectangular` in between;
//   size        by floor area: `small`, `medium`, `large`, `very_large`;
//   appearance  `<category>_like`, one per room category: the category whose default look
//               (wall and floor colour, floor pattern) is closest to the room's.
// Pure functions; thread-safe.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

namespace avs::offboard::knowledge {

struct AnnotationRules {
  double irregular_max_convexity = 0.85;
  double elongated_min_aspect = 2.5;
  double square_max_aspect = 1.25;
  // Upper bounds of small, medium and large (m²); larger is very_large.
  std::array<double, 3> size_upper_bounds_m2 = {12.0, 30.0, 60.0};
  // Added to the colour distance when the floor patterns differ (0..255 rgb units).
  double pattern_mismatch_penalty = 80.0;
};

std::vector<std::string> ShapeClassNames();  // elongated, rectangular, square, irregular
std::vector<std::string> SizeClassNames();   // small, medium, large, very_large
// `<category>_like` for each category, in order.
std::vector<std::string> AppearanceClassNames(std::span<const std::string> categories);

using Point2 = std::array<double, 2>;

// Geometry of a simple polygon (any orientation), metres.
double PolygonArea(std::span<const Point2> polygon);
std::vector<Point2> ConvexHull(std::span<const Point2> points);  // counter-clockwise
// Long side / short side of the minimum-area rectangle enclosing the polygon (>= 1).
double MinAreaRectangleAspect(std::span<const Point2> polygon);

// Class indices into ShapeClassNames() / SizeClassNames(). The polygon needs >= 3 vertices
// and positive area (the world loader guarantees both).
int ShapeClass(std::span<const Point2> polygon, const AnnotationRules& rules = {});
int SizeClass(double area_m2, const AnnotationRules& rules = {});

// A room's look: sRGB wall and floor colour (0..255) and a floor pattern id.
struct RoomLook {
  std::array<int, 3> wall_rgb{};
  std::array<int, 3> floor_rgb{};
  int floor_pattern = 0;
};
// Index of the reference look closest to `look` (Euclidean rgb distance of wall plus floor,
// plus the pattern penalty); -1 if `references` is empty.
int NearestLook(const RoomLook& look, std::span<const RoomLook> references, const AnnotationRules& rules = {});

}  // namespace avs::offboard::knowledge
