#include "tools/bench/plot/floor_plan.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace avs::bench::plot {
namespace {

constexpr Color kInk{40, 40, 40, 1.0};
constexpr Color kMuted{110, 110, 110, 1.0};
constexpr Color kWall{50, 50, 50, 1.0};
constexpr Color kOpenDoor{150, 150, 150, 1.0};
constexpr Color kClosedDoor{140, 90, 40, 1.0};
constexpr Color kFurnitureFill{208, 198, 182, 1.0};
constexpr Color kFurnitureEdge{150, 140, 125, 1.0};
constexpr Color kObjectFill{120, 120, 120, 1.0};
constexpr Color kTargetFill{240, 190, 20, 1.0};
constexpr double kMarginPx = 20.0;
constexpr double kPlanPadM = 0.3;
constexpr double kLegendRowPx = 22.0;

Color RoomFill(sim::RoomCategory category) {
  switch (category) {
    case sim::RoomCategory::kCorridor:
      return {236, 236, 228, 1.0};
    case sim::RoomCategory::kOffice:
      return {222, 235, 247, 1.0};
    case sim::RoomCategory::kKitchen:
      return {253, 235, 213, 1.0};
    case sim::RoomCategory::kMeetingRoom:
      return {229, 245, 224, 1.0};
    case sim::RoomCategory::kPrinterRoom:
      return {240, 230, 245, 1.0};
    case sim::RoomCategory::kRestroom:
      return {224, 243, 243, 1.0};
    case sim::RoomCategory::kStorage:
      return {245, 240, 225, 1.0};
  }
  return {240, 240, 240, 1.0};
}

// Area centroid of a simple polygon (the vertex mean if degenerate).
sim::Vec2 Centroid(const sim::Polygon& polygon) {
  double a = 0, cx = 0, cy = 0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const sim::Vec2 p = polygon[i], q = polygon[(i + 1) % polygon.size()];
    const double cross = p.x * q.y - q.x * p.y;
    a += cross;
    cx += (p.x + q.x) * cross;
    cy += (p.y + q.y) * cross;
  }
  if (std::abs(a) < 1e-12) {
    sim::Vec2 m;
    for (const sim::Vec2& p : polygon) m = m + p;
    return polygon.empty() ? m : (1.0 / static_cast<double>(polygon.size())) * m;
  }
  return {cx / (3 * a), cy / (3 * a)};
}

// The footprint corners of a box centred at X with extents sx × sy.
std::vector<sim::Vec2> Footprint(const sim::Pose2& X, double sx, double sy) {
  return {X * sim::Vec2{-sx / 2, -sy / 2}, X * sim::Vec2{sx / 2, -sy / 2}, X * sim::Vec2{sx / 2, sy / 2},
          X * sim::Vec2{-sx / 2, sy / 2}};
}

bool Finite(sim::Vec2 p) { return std::isfinite(p.x) && std::isfinite(p.y); }

void Cross(Canvas& cv, Point c, double half, Color color) {
  for (const Color& col : {kWhite, color}) {
    const double w = col == kWhite ? 5.0 : 2.6;
    cv.Line({c.x - half, c.y - half}, {c.x + half, c.y + half}, Stroke{col, w}, "found");
    cv.Line({c.x - half, c.y + half}, {c.x + half, c.y - half}, Stroke{col, w}, "found");
  }
}

void Star(Canvas& cv, Point c, double outer) {
  std::vector<Point> pts;
  for (int k = 0; k < 10; ++k) {
    const double r = k % 2 == 0 ? outer : 0.45 * outer;
    const double a = -M_PI / 2 + k * M_PI / 5;
    pts.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a)});
  }
  cv.Polygon(pts, kTargetFill, Stroke{kInk, 1.2}, "target");
}

void StartMarker(Canvas& cv, Point c, double yaw_rad) {
  cv.Line(c, {c.x + 15 * std::cos(yaw_rad), c.y - 15 * std::sin(yaw_rad)}, Stroke{kInk, 2.0}, "start");
  cv.Circle(c, 7, kWhite, Stroke{kInk, 2.0}, "start");
}

absl::Status Validate(const FloorPlanFigure& f, int width_px) {
  if (f.world == nullptr) return absl::InvalidArgumentError("a floor plan needs a world");
  if (width_px < 200 || width_px > 8000) {
    return absl::InvalidArgumentError(absl::StrCat("floor plan width ", width_px, " px is not in [200, 8000]"));
  }
  const sim::Box2& b = f.world->bounds();
  if (!(b.max.x > b.min.x) || !(b.max.y > b.min.y) || !Finite(b.min) || !Finite(b.max)) {
    return absl::InvalidArgumentError(absl::StrCat("world '", f.world->name(), "' has empty bounds"));
  }
  if (f.layers.size() > static_cast<size_t>(kMaxPathLayers)) {
    return absl::InvalidArgumentError(absl::StrCat(f.layers.size(), " path layers, more than ", kMaxPathLayers));
  }
  if (f.start && (!Finite(f.start->p) || !std::isfinite(f.start->yaw_rad))) {
    return absl::InvalidArgumentError("the start pose is not finite");
  }
  if (f.target && !Finite(*f.target)) return absl::InvalidArgumentError("the target position is not finite");
  for (size_t i = 0; i < f.layers.size(); ++i) {
    const PathLayer& l = f.layers[i];
    if (l.name.empty()) return absl::InvalidArgumentError(absl::StrCat("path layer ", i, " has no name"));
    for (size_t k = 0; k < l.path.size(); ++k) {
      if (!Finite(l.path[k])) {
        return absl::InvalidArgumentError(absl::StrCat("path layer '", l.name, "': point ", k, " is not finite"));
      }
    }
    if (l.found && !Finite(*l.found)) {
      return absl::InvalidArgumentError(absl::StrCat("path layer '", l.name, "': the found position is not finite"));
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<FloorPlanDrawing> DrawFloorPlan(const FloorPlanFigure& figure, int width_px) {
  if (absl::Status s = Validate(figure, width_px); !s.ok()) return s;
  const sim::World& world = *figure.world;
  const sim::Box2& b = world.bounds();
  const double title_px = figure.title.empty() ? 0.0 : 34.0;
  const double s = (width_px - 2 * kMarginPx) / (b.max.x - b.min.x + 2 * kPlanPadM);
  const double plan_h = s * (b.max.y - b.min.y + 2 * kPlanPadM);
  const double legend_h = kLegendRowPx * static_cast<double>(figure.layers.size() + 1) + 14;
  const double height = std::ceil(kMarginPx + title_px + plan_h + legend_h + kMarginPx / 2);
  if (height > Canvas::kMaxSidePx) {
    return absl::InvalidArgumentError(absl::StrCat("world '", world.name(), "' drawn ", width_px,
                                                   " px wide would be ", height, " px tall (at most ",
                                                   Canvas::kMaxSidePx, ")"));
  }
  absl::StatusOr<Canvas> canvas = Canvas::Create(width_px, static_cast<int>(height));
  if (!canvas.ok()) return canvas.status();
  FloorPlanDrawing out{*std::move(canvas)};
  out.px_per_m = s;
  out.origin_x_px = kMarginPx + s * (kPlanPadM - b.min.x);
  out.origin_y_px = kMarginPx + title_px + s * (b.max.y + kPlanPadM);
  Canvas& cv = out.canvas;
  auto P = [&](sim::Vec2 p) { return out.ToPixel(p); };
  auto Ps = [&](const std::vector<sim::Vec2>& ps) {
    std::vector<Point> px;
    px.reserve(ps.size());
    for (const sim::Vec2& p : ps) px.push_back(P(p));
    return px;
  };

  if (!figure.title.empty()) cv.Text({width_px / 2.0, kMarginPx + 16}, figure.title, {17, kInk, TextAnchor::kMiddle}, "title");
  for (const sim::Room& room : world.rooms()) cv.Polygon(Ps(room.polygon), RoomFill(room.category), std::nullopt, "room");
  for (const sim::Furniture& f : world.furniture()) {
    cv.Polygon(Ps(Footprint(f.X_map_furniture, f.size_m[0], f.size_m[1])), kFurnitureFill, Stroke{kFurnitureEdge, 1.0},
               "furniture");
  }
  for (const sim::Object& o : world.objects()) {
    cv.Polygon(Ps(Footprint(o.X_map_object, o.size_m[0], o.size_m[1])), kObjectFill, std::nullopt, "object");
  }
  for (const sim::Wall& w : world.walls()) cv.Line(P(w.a), P(w.b), Stroke{kWall, 3.0}, "wall");
  for (size_t i = 0; i < world.doors().size(); ++i) {
    const sim::Door& d = world.doors()[i];
    if (world.door_open(static_cast<int>(i))) {
      cv.Line(P(d.jamb_a), P(d.jamb_b), Stroke{kOpenDoor, 1.5, 4.0}, "door");
    } else {
      cv.Line(P(d.jamb_a), P(d.jamb_b), Stroke{kClosedDoor, 4.0}, "door-closed");
    }
  }
  for (const sim::Room& room : world.rooms()) {
    cv.Text(P(Centroid(room.polygon)), room.id, {11, kMuted, TextAnchor::kMiddle}, "room-label");
  }

  for (const PathLayer& l : figure.layers) {
    if (l.path.size() >= 2) {
      cv.Polyline(Ps(l.path), Stroke{l.color.WithOpacity(0.9 * l.color.opacity), 2.6}, "path");
    } else if (l.path.size() == 1) {
      cv.Circle(P(l.path[0]), 3, l.color, std::nullopt, "path");
    }
  }
  if (figure.target) Star(cv, P(*figure.target), 10);
  for (const PathLayer& l : figure.layers) {
    if (l.found) Cross(cv, P(*l.found), 6, l.color);
  }
  if (figure.start) StartMarker(cv, P(figure.start->p), figure.start->yaw_rad);

  // Legend: one row per layer, then the markers.
  double y = kMarginPx + title_px + plan_h + 20;
  const double x = kMarginPx + 4;
  for (const PathLayer& l : figure.layers) {
    cv.Line({x, y - 4}, {x + 28, y - 4}, Stroke{l.color, 3.0}, "legend-line");
    cv.Text({x + 38, y}, l.name, {13, kInk, TextAnchor::kStart}, "legend");
    std::string note = l.note;
    if (l.path.empty()) note = note.empty() ? "(no trajectory)" : note + " (no trajectory)";
    if (!note.empty()) cv.Text({x + 48 + TextWidthPx(l.name, 13), y}, note, {12, kMuted, TextAnchor::kStart}, "legend-note");
    y += kLegendRowPx;
  }
  double mx = x + 7;
  StartMarker(cv, {mx, y - 4}, 0.0);
  cv.Text({mx + 22, y}, "start", {12, kInk, TextAnchor::kStart}, "legend");
  mx += 40 + TextWidthPx("start", 12);
  Star(cv, {mx, y - 4}, 8);
  cv.Text({mx + 14, y}, "target", {12, kInk, TextAnchor::kStart}, "legend");
  mx += 34 + TextWidthPx("target", 12);
  Cross(cv, {mx, y - 4}, 5, kInk);
  cv.Text({mx + 12, y}, "where the method reported it", {12, kInk, TextAnchor::kStart}, "legend");
  if (!cv.status().ok()) return cv.status();
  return out;
}

}  // namespace avs::bench::plot
