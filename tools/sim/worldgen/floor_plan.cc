#include "tools/sim/worldgen/floor_plan.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace avs::sim::worldgen {
namespace {

using enum RoomCategory;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxStretch = 1.25;
constexpr double kWidthStepM = 0.05;
constexpr double kDoorCornerM = 0.15;  // a door's edge keeps this far from a room corner

struct WidthRange {
  double lo, hi;
};
WidthRange RoomWidthRange(RoomCategory c) {
  switch (c) {
    case kOffice: return {3.0, 4.6};
    case kKitchen: return {4.5, 6.0};
    case kMeetingRoom: return {5.0, 6.6};
    case kPrinterRoom: return {2.6, 3.4};
    case kRestroom: return {2.6, 3.6};
    case kStorage: return {2.4, 3.2};
    case kCorridor: break;
  }
  return {3.0, 4.0};
}

double Depth(Rng& rng) { return rng.Quantized(4.2, 5.6, 0.1); }
double Extension(Rng& rng) { return rng.Bernoulli(0.5) ? rng.Quantized(0.5, 2.5, 0.1) : 0.0; }
double DoorWidth(Rng& rng) { return rng.Bernoulli(0.75) ? 0.9 : 1.0; }

// Rooms side by side in one row: a room and the rooms that open onto it.
struct Unit {
  std::vector<int> requests;  // in order along the row
};

struct Row {
  Vec2 origin;  // set once the arm lengths are known
  Vec2 u;       // along the corridor wall
  Vec2 n;       // from the corridor into the rooms
  double depth = 5.0;
  int corridor = 0;            // index into FloorPlan::rooms
  double offset = 0.0;         // where the row starts, for balancing arm lengths
  double capacity = kInf;      // the longest the row may be
  std::vector<int> units;
};

Row MakeRow(Vec2 u, Vec2 n, double depth, double offset = 0.0) {
  Row row;
  row.u = u;
  row.n = n;
  row.depth = depth;
  row.offset = offset;
  return row;
}

Box2 BoxOf(Vec2 a, Vec2 b) {
  Box2 box;
  box.Extend({RoundMm(a.x), RoundMm(a.y)});
  box.Extend({RoundMm(b.x), RoundMm(b.y)});
  return box;
}
Polygon PolygonOf(const Box2& b) { return {b.min, {b.max.x, b.min.y}, b.max, {b.min.x, b.max.y}}; }
Vec2 Mm(Vec2 p) { return {RoundMm(p.x), RoundMm(p.y)}; }

class Planner {
 public:
  Planner(Layout layout, const std::vector<RoomRequest>& requests, Rng& rng)
      : layout_(layout), requests_(requests), rng_(rng) {}

  absl::StatusOr<FloorPlan> Plan() {
    plan_.layout = layout_;
    W_ = rng_.Quantized(1.8, 2.6, 0.1);
    plan_.corridor_width_m = W_;
    widths_.resize(requests_.size());
    for (size_t i = 0; i < requests_.size(); ++i) {
      const WidthRange r = RoomWidthRange(requests_[i].category);
      widths_[i] = rng_.Quantized(r.lo, r.hi, 0.1);
    }
    if (absl::Status s = BuildUnits(); !s.ok()) return s;
    switch (layout_) {
      case Layout::kDoubleLoaded: DoubleLoaded(); break;
      case Layout::kLShaped: LShaped(); break;
      case Layout::kTwoCorridorsLobby: TwoCorridorsLobby(); break;
    }
    PlaceRooms();
    NameEverything();
    return std::move(plan_);
  }

 private:
  absl::Status BuildUnits() {
    std::vector<int> unit_of(requests_.size(), -1);
    for (size_t i = 0; i < requests_.size(); ++i) {
      if (requests_[i].host >= 0) continue;
      unit_of[i] = static_cast<int>(units_.size());
      units_.push_back({{static_cast<int>(i)}});
    }
    for (size_t i = 0; i < requests_.size(); ++i) {
      const int h = requests_[i].host;
      if (h < 0) continue;
      if (h >= static_cast<int>(requests_.size()) || h == static_cast<int>(i)) {
        return absl::InvalidArgumentError(absl::StrCat("room request ", i, ": host ", h, " is not another request"));
      }
      if (requests_[static_cast<size_t>(h)].host >= 0) {
        return absl::InvalidArgumentError(
            absl::StrCat("room request ", i, ": its host ", h, " itself opens onto another room"));
      }
      Unit& unit = units_[static_cast<size_t>(unit_of[static_cast<size_t>(h)])];
      std::vector<int>& r = unit.requests;
      if (r.size() >= 3) {
        return absl::InvalidArgumentError(absl::StrCat("room request ", h, " hosts more than two rooms"));
      }
      const bool front = r.size() == 1 ? rng_.Bernoulli(0.5) : r.back() == h;
      if (front) {
        r.insert(r.begin(), static_cast<int>(i));
      } else {
        r.push_back(static_cast<int>(i));
      }
    }
    return absl::OkStatus();
  }

  double UnitWidth(int unit) const {
    double w = 0;
    for (int r : units_[static_cast<size_t>(unit)].requests) w += widths_[static_cast<size_t>(r)];
    return w;
  }
  double RowLength(const Row& row) const {
    double len = 0;
    for (int u : row.units) len += UnitWidth(u);
    return len;
  }

  // Longest unit first to the row that ends earliest (`eligible` rows only).
  void Assign(std::vector<Row>& rows, const std::vector<int>& order, const std::vector<bool>& eligible) {
    for (int u : order) {
      int best = -1;
      double best_end = kInf;
      for (size_t r = 0; r < rows.size(); ++r) {
        if (!eligible[r]) continue;
        const double len = RowLength(rows[r]);
        if (len + UnitWidth(u) > rows[r].capacity + 1e-9) continue;
        if (rows[r].offset + len < best_end - 1e-9) best_end = rows[r].offset + len, best = static_cast<int>(r);
      }
      if (best >= 0) rows[static_cast<size_t>(best)].units.push_back(u);
    }
  }

  std::vector<int> LongestFirst(const std::vector<int>& units) const {
    std::vector<int> order = units;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return UnitWidth(a) > UnitWidth(b) + 1e-9; });
    return order;
  }
  std::vector<int> AllUnits() const {
    std::vector<int> all(units_.size());
    for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    return all;
  }

  // Widens the rooms of a row shorter than `target` by up to kMaxStretch, in
  // steps of 5 cm, never past the target.
  void Stretch(const Row& row, double target) {
    const double len = RowLength(row);
    if (len <= 0 || target <= len) return;
    const double s = std::min(target / len, kMaxStretch);
    for (int u : row.units) {
      for (int r : units_[static_cast<size_t>(u)].requests) {
        double& w = widths_[static_cast<size_t>(r)];
        w = std::round(kWidthStepM * std::floor(w * s / kWidthStepM + 1e-9) * 1e9) / 1e9;
      }
    }
  }

  int AddCirculation(std::string id, Polygon polygon, bool lobby = false) {
    PlannedRoom room;
    room.id = std::move(id);
    room.category = kCorridor;
    room.circulation = true;
    room.lobby = lobby;
    for (Vec2& p : polygon) p = Mm(p);
    room.box = BoundingBox(polygon);
    room.rectangular = polygon.size() == 4;
    room.polygon = std::move(polygon);
    plan_.rooms.push_back(std::move(room));
    return static_cast<int>(plan_.rooms.size()) - 1;
  }

  void AddOpening(std::string id, int a, int b, Vec2 center) {
    plan_.doors.push_back({std::move(id), {a, b}, Mm(center), RoundMm(W_ - 0.2), true});
  }

  void ShuffleRows() {
    for (Row& row : rows_) rng_.Shuffle(row.units);
  }

  void DoubleLoaded() {
    const double d_s = Depth(rng_), d_n = Depth(rng_);
    rows_ = {MakeRow({1, 0}, {0, -1}, d_s), MakeRow({1, 0}, {0, 1}, d_n)};
    Assign(rows_, LongestFirst(AllUnits()), {true, true});
    ShuffleRows();
    const double target = std::max({RowLength(rows_[0]), RowLength(rows_[1]), 4.0});
    for (const Row& row : rows_) Stretch(row, target);
    const double L = std::max({RowLength(rows_[0]), RowLength(rows_[1]), 4.0});
    const double e0 = Extension(rng_), e1 = Extension(rng_);
    const int c = AddCirculation("corridor", PolygonOf(BoxOf({-e0, 0}, {L + e1, W_})));
    rows_[0].origin = {0, 0};
    rows_[1].origin = {0, W_};
    for (Row& row : rows_) row.corridor = c;
    plan_.start_segments.push_back({c, {-e0 + 0.8, 0.5 * W_}, {L + e1 - 0.8, 0.5 * W_}});
  }

  void LShaped() {
    const double d_s1 = Depth(rng_), d_n1 = Depth(rng_), d_e2 = Depth(rng_), d_w2 = Depth(rng_);
    // Arm 1 along +x from the west; arm 2 along +y from its east end.
    rows_ = {MakeRow({1, 0}, {0, -1}, d_s1), MakeRow({1, 0}, {0, 1}, d_n1, W_), MakeRow({0, 1}, {1, 0}, d_e2),
             MakeRow({0, 1}, {-1, 0}, d_w2, W_ + d_n1)};
    Assign(rows_, LongestFirst(AllUnits()), {true, true, true, true});
    ShuffleRows();
    auto arm_x = [&] { return std::max({RowLength(rows_[0]), RowLength(rows_[1]) + W_, W_ + 3.0}); };
    auto arm_y = [&] { return std::max({RowLength(rows_[2]), RowLength(rows_[3]) + W_ + d_n1, W_ + 3.0}); };
    const double lx0 = arm_x(), ly0 = arm_y();
    Stretch(rows_[0], lx0);
    Stretch(rows_[1], lx0 - W_);
    Stretch(rows_[2], ly0);
    Stretch(rows_[3], ly0 - W_ - d_n1);
    const double lx = arm_x(), ly = arm_y();
    const double e0 = Extension(rng_), e1 = Extension(rng_);
    const int c = AddCirculation(
        "corridor", {{-e0, 0}, {lx, 0}, {lx, ly + e1}, {lx - W_, ly + e1}, {lx - W_, W_}, {-e0, W_}});
    rows_[0].origin = {0, 0};
    rows_[1].origin = {0, W_};
    rows_[2].origin = {lx, 0};
    rows_[3].origin = {lx - W_, W_ + d_n1};
    for (Row& row : rows_) row.corridor = c;
    plan_.start_segments.push_back({c, {-e0 + 0.8, 0.5 * W_}, {lx - 0.5 * W_, 0.5 * W_}});
    plan_.start_segments.push_back({c, {lx - 0.5 * W_, 0.5 * W_}, {lx - 0.5 * W_, ly + e1 - 0.8}});
  }

  void TwoCorridorsLobby() {
    const double d_sa = Depth(rng_), d_na = Depth(rng_), d_sb = Depth(rng_), d_nb = Depth(rng_), d_l = Depth(rng_);
    const double lobby_w = rng_.Quantized(4.0, 6.0, 0.1);
    const double y_b = W_ + d_na + d_sb;  // corridor B's south wall
    const double lobby_h = y_b + W_;
    rows_ = {MakeRow({1, 0}, {0, -1}, d_sa), MakeRow({1, 0}, {0, 1}, d_na), MakeRow({1, 0}, {0, -1}, d_sb),
             MakeRow({1, 0}, {0, 1}, d_nb), MakeRow({0, 1}, {-1, 0}, d_l)};
    rows_[4].capacity = lobby_h;
    // Restrooms and printer rooms by the lobby where they fit, the rest along the corridors.
    std::vector<int> by_lobby, along;
    for (int u : LongestFirst(AllUnits())) {
      bool service = true;
      for (int r : units_[static_cast<size_t>(u)].requests) {
        const RoomCategory c = requests_[static_cast<size_t>(r)].category;
        service &= c == kRestroom || c == kPrinterRoom;
      }
      (service ? by_lobby : along).push_back(u);
    }
    Assign(rows_, by_lobby, {false, false, false, false, true});
    for (int u : by_lobby) {
      if (std::find(rows_[4].units.begin(), rows_[4].units.end(), u) == rows_[4].units.end()) along.push_back(u);
    }
    Assign(rows_, LongestFirst(along), {true, true, true, true, false});
    ShuffleRows();
    auto length = [&] {
      return std::max({RowLength(rows_[0]), RowLength(rows_[1]), RowLength(rows_[2]), RowLength(rows_[3]), 4.0});
    };
    const double target = length();
    for (int r = 0; r < 4; ++r) Stretch(rows_[static_cast<size_t>(r)], target);
    Stretch(rows_[4], lobby_h);
    const double L = length();
    const double e_a = Extension(rng_), e_b = Extension(rng_);
    const int a = AddCirculation("corridor_a", PolygonOf(BoxOf({0, 0}, {L + e_a, W_})));
    const int b = AddCirculation("corridor_b", PolygonOf(BoxOf({0, y_b}, {L + e_b, y_b + W_})));
    const int lobby = AddCirculation("lobby", PolygonOf(BoxOf({-lobby_w, 0}, {0, lobby_h})), true);
    AddOpening("door_lobby_a", lobby, a, {0, 0.5 * W_});
    AddOpening("door_lobby_b", lobby, b, {0, y_b + 0.5 * W_});
    rows_[0].origin = {0, 0};
    rows_[1].origin = {0, W_};
    rows_[2].origin = {0, y_b};
    rows_[3].origin = {0, y_b + W_};
    rows_[4].origin = {-lobby_w, 0};
    const int corridor_of[] = {a, a, b, b, lobby};
    for (size_t r = 0; r < rows_.size(); ++r) rows_[r].corridor = corridor_of[r];
    plan_.start_segments.push_back({a, {0.8, 0.5 * W_}, {L + e_a - 0.8, 0.5 * W_}});
    plan_.start_segments.push_back({b, {0.8, y_b + 0.5 * W_}, {L + e_b - 0.8, y_b + 0.5 * W_}});
    plan_.start_segments.push_back({lobby, {-0.5 * lobby_w, 0.8}, {-0.5 * lobby_w, lobby_h - 0.8}});
  }

  // A door centre along a room's corridor wall [t0, t1]: near one end or in the middle.
  double DoorAlong(double t0, double t1, double width, int where) {
    const double lo = t0 + kDoorCornerM + 0.5 * width, hi = t1 - kDoorCornerM - 0.5 * width;
    const double in = rng_.Quantized(0.0, 0.5, 0.05);
    switch (where) {
      case 0: return std::min(lo + in, hi);
      case 1: return std::max(hi - in, lo);
      default: return 0.5 * (t0 + t1);
    }
  }

  void AddDoor(int a, int b, Vec2 center, double width) {
    PlannedDoor d;
    d.rooms = {a, b};
    d.center = Mm(center);
    d.width_m = width;
    plan_.doors.push_back(std::move(d));
  }

  void PlaceRooms() {
    std::vector<int> room_of(requests_.size(), -1);
    struct Span {
      double t0, t1;
      const Row* row;
    };
    std::vector<Span> spans(requests_.size());
    for (const Row& row : rows_) {
      double t = 0.0;
      for (int u : row.units) {
        for (int r : units_[static_cast<size_t>(u)].requests) {
          const double w = widths_[static_cast<size_t>(r)];
          PlannedRoom room;
          room.category = requests_[static_cast<size_t>(r)].category;
          room.request = r;
          room.box = BoxOf(row.origin + t * row.u, row.origin + (t + w) * row.u + row.depth * row.n);
          room.polygon = PolygonOf(room.box);
          spans[static_cast<size_t>(r)] = {t, t + w, &row};
          room_of[static_cast<size_t>(r)] = static_cast<int>(plan_.rooms.size());
          plan_.rooms.push_back(std::move(room));
          t += w;
        }
      }
    }
    // Doors, in room order.
    for (size_t i = 0; i < plan_.rooms.size(); ++i) {
      PlannedRoom& room = plan_.rooms[i];
      if (room.circulation) continue;
      const RoomRequest& req = requests_[static_cast<size_t>(room.request)];
      const Span& span = spans[static_cast<size_t>(room.request)];
      const Row& row = *span.row;
      if (req.host < 0) {
        const double width = DoorWidth(rng_);
        const bool two = room.category == kMeetingRoom && span.t1 - span.t0 >= 5.5 && rng_.Bernoulli(0.6);
        const int where = two ? 0 : rng_.UniformInt(0, 4) % 3;  // ends twice as likely as the middle
        AddDoor(row.corridor, static_cast<int>(i), row.origin + DoorAlong(span.t0, span.t1, width, where) * row.u, width);
        if (two) AddDoor(row.corridor, static_cast<int>(i), row.origin + DoorAlong(span.t0, span.t1, width, 1) * row.u, width);
        continue;
      }
      // The wall shared with the host: the host is the neighbour in the row.
      const int host = room_of[static_cast<size_t>(req.host)];
      room.host = host;
      const Span& hs = spans[static_cast<size_t>(req.host)];
      const double t_shared = std::fabs(hs.t1 - span.t0) < 1e-6 ? span.t0 : span.t1;
      const double width = DoorWidth(rng_);
      const double lo = std::max(1.2 + 0.5 * width + 0.3, 0.5 * row.depth - 0.5);
      const double hi = row.depth - 0.5 - 0.5 * width;
      const double depth = std::min(hi, lo + rng_.Quantized(0.0, std::max(0.0, 0.05 * std::floor((hi - lo) / 0.05)), 0.05));
      AddDoor(host, static_cast<int>(i), row.origin + t_shared * row.u + depth * row.n, width);
    }
  }

  void NameEverything() {
    std::map<RoomCategory, int> total, seen;
    for (const PlannedRoom& r : plan_.rooms) {
      if (!r.circulation) ++total[r.category];
    }
    for (PlannedRoom& r : plan_.rooms) {
      if (r.circulation) continue;
      const std::string base(Name(r.category));
      const int n = total[r.category];
      if (n == 1 && r.category != kOffice) {
        r.id = base;
        continue;
      }
      const std::string index = std::to_string(++seen[r.category]);
      const size_t digits = std::max<size_t>(2, std::to_string(n).size());
      r.id = absl::StrCat(base, "_", std::string(digits - index.size(), '0'), index);
    }
    std::map<int, int> doors_of_room;
    for (PlannedDoor& d : plan_.doors) {
      if (d.circulation) continue;
      const int room = d.rooms[1];  // the room the door belongs to (not the corridor or host)
      const int k = ++doors_of_room[room];
      d.id = absl::StrCat("door_", plan_.rooms[static_cast<size_t>(room)].id, k > 1 ? absl::StrCat("_", k) : "");
    }
  }

  Layout layout_;
  const std::vector<RoomRequest>& requests_;
  Rng& rng_;
  FloorPlan plan_;
  double W_ = 2.0;
  std::vector<double> widths_;
  std::vector<Unit> units_;
  std::vector<Row> rows_;
};

}  // namespace

std::string_view LayoutName(Layout layout) {
  switch (layout) {
    case Layout::kDoubleLoaded: return "double_loaded";
    case Layout::kLShaped: return "l_shaped";
    case Layout::kTwoCorridorsLobby: return "two_corridors_lobby";
  }
  return "?";
}

std::optional<Layout> ParseLayout(std::string_view name) {
  for (Layout l : {Layout::kDoubleLoaded, Layout::kLShaped, Layout::kTwoCorridorsLobby}) {
    if (LayoutName(l) == name) return l;
  }
  return std::nullopt;
}

std::string_view LayoutDescription(Layout layout) {
  switch (layout) {
    case Layout::kDoubleLoaded: return "a straight corridor with rooms on both sides";
    case Layout::kLShaped: return "an L-shaped corridor with rooms on both sides of each arm";
    case Layout::kTwoCorridorsLobby:
      return "two parallel corridors joined by a lobby at their west ends, rooms along both and by the lobby";
  }
  return "?";
}

absl::StatusOr<FloorPlan> PlanFloor(Layout layout, const std::vector<RoomRequest>& requests, Rng& rng) {
  if (requests.empty()) return absl::InvalidArgumentError("a floor needs at least one room");
  return Planner(layout, requests, rng).Plan();
}

}  // namespace avs::sim::worldgen
