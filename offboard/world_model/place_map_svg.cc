#include "offboard/world_model/place_map_svg.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace avs::offboard::world_model {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Fixed colours for the known categories (the paper's: corridor green, kitchen
// red, office blue), then a palette for the rest, in first-seen order.
std::string ColourOf(const std::string& category, std::map<std::string, std::string>* assigned) {
  static const std::map<std::string, std::string> kFixed = {
      {"corridor", "#3a9d3a"}, {"kitchen", "#d62728"}, {"office", "#1f5fbf"}, {"meeting_room", "#ff7f0e"},
      {"printer_room", "#9467bd"}, {"restroom", "#17becf"}, {"storage", "#8c564b"}};
  static const char* kPalette[] = {"#bcbd22", "#e377c2", "#7f7f7f", "#aec7e8", "#98df8a"};
  auto it = assigned->find(category);
  if (it != assigned->end()) return it->second;
  std::string colour;
  if (auto f = kFixed.find(category); f != kFixed.end()) {
    colour = f->second;
  } else {
    colour = kPalette[assigned->size() % (sizeof kPalette / sizeof kPalette[0])];
  }
  (*assigned)[category] = colour;
  return colour;
}

struct Slice {
  double fraction;
  std::string colour;
};

// A pie at (cx, cy) px of radius r px; slices' fractions sum to <= 1.
std::string Pie(double cx, double cy, double r, const std::vector<Slice>& slices) {
  std::string out;
  double start = -kPi / 2;
  for (const Slice& s : slices) {
    if (!(s.fraction > 1e-4)) continue;
    if (s.fraction > 0.9999) {
      out += absl::StrFormat("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"%s\"/>\n", cx, cy, r, s.colour);
      start += 2 * kPi;
      continue;
    }
    const double end = start + 2 * kPi * s.fraction;
    out += absl::StrFormat(
        "<path d=\"M %.1f %.1f L %.1f %.1f A %.1f %.1f 0 %d 1 %.1f %.1f Z\" fill=\"%s\"/>\n", cx, cy,
        cx + r * std::cos(start), cy + r * std::sin(start), r, r, end - start > kPi ? 1 : 0, cx + r * std::cos(end),
        cy + r * std::sin(end), s.colour);
    start = end;
  }
  return out;
}

}  // namespace

std::string PlaceMapToSvg(const avs::v1::PlaceMap& map, const SvgOptions& o, const avs::v1::OccupancyGrid* floor) {
  const bool grid_ok = floor != nullptr && floor->resolution_m() > 0 && std::isfinite(floor->resolution_m()) &&
                       floor->cells().size() == size_t{floor->width()} * floor->height();
  // Extent of everything drawn.
  double min_x = 0, max_x = 1, min_y = 0, max_y = 1;
  bool any = false;
  auto extend = [&](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    if (!any) {
      min_x = max_x = x;
      min_y = max_y = y;
      any = true;
    }
    min_x = std::min(min_x, x);
    max_x = std::max(max_x, x);
    min_y = std::min(min_y, y);
    max_y = std::max(max_y, y);
  };
  for (const auto& p : map.places()) extend(p.pose().x(), p.pose().y());
  for (const auto& h : map.placeholders()) extend(h.pose().x(), h.pose().y());
  for (const auto& d : map.doors()) extend(d.pose().x(), d.pose().y());
  for (const auto& q : map.robot_path()) extend(q.x(), q.y());
  if (grid_ok) {  // the cells it knows, not the grid's allocated extent
    const double res = floor->resolution_m();
    for (uint32_t j = 0; j < floor->height(); ++j) {
      for (uint32_t i = 0; i < floor->width(); ++i) {
        if (static_cast<uint8_t>(floor->cells()[size_t{j} * floor->width() + i]) == 255) continue;
        extend(floor->origin().x() + res * i, floor->origin().y() + res * j);
        extend(floor->origin().x() + res * (i + 1), floor->origin().y() + res * (j + 1));
      }
    }
  }
  min_x -= o.margin_m;
  min_y -= o.margin_m;
  max_x += o.margin_m;
  max_y += o.margin_m;
  const double s = o.pixels_per_m;
  const double legend_h = 24;
  // Wide enough for the legend's row too (one entry per category drawn).
  std::set<std::string> categories;
  for (const auto& room : map.rooms()) {
    for (const auto& c : room.category()) categories.insert(c.category());
  }
  for (const auto& h : map.placeholders()) {
    for (const auto& c : h.new_room_category()) categories.insert(c.category());
  }
  double legend_w = 6;
  for (const std::string& c : categories) legend_w += 24 + 7.0 * static_cast<double>(c.size());
  const double width = std::max((max_x - min_x) * s, legend_w), height = (max_y - min_y) * s + legend_h;
  auto px = [&](double x) { return (x - min_x) * s; };
  auto py = [&](double y) { return (max_y - y) * s + legend_h; };  // y up
  const double r = o.place_radius_m * s;

  std::map<std::string, std::string> colours;
  std::map<uint64_t, const avs::v1::Room*> rooms;
  for (const auto& room : map.rooms()) rooms[room.id()] = &room;
  std::map<uint64_t, const avs::v1::Place*> places;
  for (const auto& p : map.places()) places[p.id()] = &p;

  std::string svg = absl::StrFormat(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\">\n"
      "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n",
      width, height, width, height);
  absl::StrAppend(&svg, absl::StrFormat("<title>place map, revision %d</title>\n", map.revision()));
  if (grid_ok) {
    // Runs of equal cells per row, free and occupied (unknown stays white).
    const double res = floor->resolution_m();
    const std::string& cells = floor->cells();
    absl::StrAppend(&svg, "<g shape-rendering=\"crispEdges\">\n");
    for (uint32_t j = 0; j < floor->height(); ++j) {
      uint32_t i = 0;
      while (i < floor->width()) {
        const auto value = static_cast<uint8_t>(cells[size_t{j} * floor->width() + i]);
        uint32_t end = i + 1;
        while (end < floor->width() && static_cast<uint8_t>(cells[size_t{j} * floor->width() + end]) == value) ++end;
        if (value == 0 || value == 100) {
          const double x0 = floor->origin().x() + res * i, y1 = floor->origin().y() + res * (j + 1);
          absl::StrAppend(&svg, absl::StrFormat("<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" "
                                                "fill=\"%s\"/>\n",
                                                px(x0), py(y1), res * (end - i) * s, res * s,
                                                value == 100 ? "#222222" : "#eeeeee"));
        }
        i = end;
      }
    }
    absl::StrAppend(&svg, "</g>\n");
  }
  for (const auto& path : map.paths()) {
    auto a = places.find(path.from_place_id()), b = places.find(path.to_place_id());
    if (a == places.end() || b == places.end()) continue;
    absl::StrAppend(&svg, absl::StrFormat("<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#999\" "
                                          "stroke-width=\"2\"/>\n",
                                          px(a->second->pose().x()), py(a->second->pose().y()),
                                          px(b->second->pose().x()), py(b->second->pose().y())));
  }
  for (const auto& p : map.places()) {
    std::vector<Slice> slices;
    if (auto room = rooms.find(p.room_id()); room != rooms.end()) {
      for (const auto& c : room->second->category()) slices.push_back({c.probability(), ColourOf(c.category(), &colours)});
    }
    if (slices.empty()) slices.push_back({1.0, "#dddddd"});
    const double cx = px(p.pose().x()), cy = py(p.pose().y());
    absl::StrAppend(&svg, Pie(cx, cy, r, slices),
                    absl::StrFormat("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3\" fill=\"black\"><title>place %d, room "
                                    "%d</title></circle>\n",
                                    cx, cy, p.id(), p.room_id()));
  }
  for (const auto& h : map.placeholders()) {
    std::vector<Slice> slices;
    double total = 0;
    for (const auto& c : h.new_room_category()) {
      slices.push_back({c.probability(), ColourOf(c.category(), &colours)});
      total += c.probability();
    }
    // Normalise the categories to p(new room); the rest (no new room) is grey.
    const double p_new = std::clamp(h.new_room_probability(), 0.0, 1.0);
    for (Slice& sl : slices) sl.fraction = total > 0 ? sl.fraction / total * p_new : 0;
    slices.push_back({1.0 - p_new, "#bbbbbb"});
    const double cx = px(h.pose().x()), cy = py(h.pose().y());
    absl::StrAppend(&svg, Pie(cx, cy, 0.8 * r, slices),
                    absl::StrFormat("<rect x=\"%.1f\" y=\"%.1f\" width=\"6\" height=\"6\" fill=\"black\"><title>"
                                    "placeholder %d: p(door) %.2f, p(open) %.2f, p(new room) %.2f</title></rect>\n",
                                    cx - 3, cy - 3, h.id(), h.door_probability(), h.open_space_probability(), p_new));
  }
  for (const auto& d : map.doors()) {
    absl::StrAppend(&svg, absl::StrFormat("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"#333\" opacity=\"%.2f\">"
                                          "<title>door %d, %.2f m, p(door) %.2f</title></circle>\n",
                                          px(d.pose().x()), py(d.pose().y()), 0.3 * r,
                                          0.3 + 0.7 * std::clamp(d.probability(), 0.0, 1.0), d.id(), d.width_m(),
                                          d.probability()));
  }
  if (!map.robot_path().empty()) {
    std::string points;
    for (const auto& q : map.robot_path()) absl::StrAppend(&points, absl::StrFormat("%.1f,%.1f ", px(q.x()), py(q.y())));
    const auto& first = map.robot_path(0);
    const auto& last = map.robot_path(map.robot_path_size() - 1);
    absl::StrAppend(&svg,
                    absl::StrFormat("<polyline points=\"%s\" fill=\"none\" stroke=\"#111111\" stroke-width=\"2\" stroke-opacity=\"0.85\" "
                                    "stroke-linejoin=\"round\"><title>robot path, %d poses</title></polyline>\n",
                                    points, map.robot_path_size()),
                    absl::StrFormat("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"6\" fill=\"white\" stroke=\"black\" stroke-width=\"2\"><title>start</title>"
                                    "</circle>\n",
                                    px(first.x()), py(first.y())),
                    absl::StrFormat("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"6\" fill=\"black\"><title>robot now</title>"
                                    "</circle>\n",
                                    px(last.x()), py(last.y())));
  }
  double lx = 6;
  for (const auto& [category, colour] : colours) {
    absl::StrAppend(&svg, absl::StrFormat("<rect x=\"%.0f\" y=\"6\" width=\"12\" height=\"12\" fill=\"%s\"/>"
                                          "<text x=\"%.0f\" y=\"16\" font-size=\"12\" font-family=\"sans-serif\">%s"
                                          "</text>\n",
                                          lx, colour, lx + 16, category));
    lx += 24 + 7.0 * static_cast<double>(category.size());
  }
  absl::StrAppend(&svg, "</svg>\n");
  return svg;
}

}  // namespace avs::offboard::world_model
