#include "tools/sim/worldgen/furnishing.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace avs::sim::worldgen {
namespace {

using enum FurnitureType;
using enum ObjectLabel;
using enum RoomCategory;

// ---- Tables -----------------------------------------------------------------

constexpr FurnitureType kCorridorFurniture[] = {kSofa};
constexpr FurnitureType kOfficeFurniture[] = {kDesk, kChair, kBookcase, kShelf, kCabinet, kTable};
constexpr FurnitureType kKitchenFurniture[] = {kCounter, kCabinet, kTable, kChair};
constexpr FurnitureType kMeetingFurniture[] = {kTable, kChair, kCabinet};
constexpr FurnitureType kPrinterFurniture[] = {kCabinet, kTable, kShelf};
constexpr FurnitureType kRestroomFurniture[] = {kCounter};
constexpr FurnitureType kStorageFurniture[] = {kShelf, kCabinet};

const std::vector<LandmarkRule>& Rules() {
  static const std::vector<LandmarkRule> rules = {
      {kMonitor, {kOffice}, {kDesk}},
      {kKeyboard, {kOffice}, {kDesk}},
      {kTelephone, {kOffice, kMeetingRoom}, {kDesk, kTable}},
      {kLaptop, {kOffice, kMeetingRoom}, {kDesk, kTable}},
      {kBook, {kOffice}, {kBookcase, kShelf}},
      {kBinder, {kOffice, kPrinterRoom, kStorage}, {kBookcase, kShelf, kCabinet}},
      {kCoffeeMachine, {kKitchen}, {kCounter}},
      {kKettle, {kKitchen}, {kCounter, kCabinet}},
      {kMicrowave, {kKitchen}, {kCounter, kCabinet}},
      {kSink, {kKitchen, kRestroom}, {kCounter}},
      {kFridge, {kKitchen}, {}, true},
      {kWhiteboard, {kMeetingRoom}, {}, false, true},
      {kProjector, {kMeetingRoom}, {kTable}},
      {kPrinter, {kPrinterRoom}, {kCabinet, kTable}},
      {kToilet, {kRestroom}, {}, true},
      {kCardboardBox, {kPrinterRoom, kStorage}, {kShelf, kCabinet}, true},
      {kPlant, {kCorridor, kOffice, kKitchen, kMeetingRoom}, {}, true},
      {kTrashBin, {kCorridor, kOffice, kKitchen, kMeetingRoom, kPrinterRoom, kRestroom}, {}, true},
  };
  return rules;
}

// ---- Geometry helpers -------------------------------------------------------

constexpr double kCellM = 0.05;          // free-space grid
constexpr double kWallGapM = 0.01;       // furniture stands this far off the walls
constexpr double kFootprintGapM = 0.05;  // between footprints
constexpr double kDoorSideM = 0.25;      // keep-out beyond each jamb
constexpr double kDoorDepthM = 1.1;      // keep-out depth into the room
constexpr double kSurfaceMarginM = 0.003;
constexpr double kObjectGapM = 0.005;    // between objects on one surface
constexpr int kTries = 40;

double Mm(double v) { return RoundMm(v); }

// Rotation by q quarter turns counter-clockwise, exact.
Vec2 Turn(Vec2 v, int q) {
  switch (q & 3) {
    case 0: return v;
    case 1: return {-v.y, v.x};
    case 2: return {-v.x, -v.y};
    default: return {v.y, -v.x};
  }
}
double QuarterYaw(int q) {
  static constexpr double kYaw[] = {0.0, 1.570796, 3.141593, -1.570796};
  return kYaw[q & 3];
}

Box2 Rect(Vec2 a, Vec2 b) {
  Box2 r;
  r.Extend(a);
  r.Extend(b);
  return r;
}
Box2 Centered(Vec2 c, double sx, double sy) { return Rect(c - Vec2{0.5 * sx, 0.5 * sy}, c + Vec2{0.5 * sx, 0.5 * sy}); }
Box2 Transform(const Box2& b, Vec2 t, int q) {
  return Rect(t + Turn(b.min, q), t + Turn(b.max, q));
}
bool Intersect(const Box2& a, const Box2& b, double gap) {
  return a.min.x < b.max.x + gap && b.min.x < a.max.x + gap && a.min.y < b.max.y + gap && b.min.y < a.max.y + gap;
}

// The floor a disc of radius r can occupy, on a grid of kCellM cells: a cell is
// blocked when its centre is closer than r to a wall or a solid.
class FreeSpace {
 public:
  FreeSpace(const Box2& room, double radius_m) : room_(room), r_(radius_m) {
    nx_ = std::max(1, static_cast<int>(std::floor((room.max.x - room.min.x) / kCellM + 1e-9)));
    ny_ = std::max(1, static_cast<int>(std::floor((room.max.y - room.min.y) / kCellM + 1e-9)));
    walls_.assign(static_cast<size_t>(nx_) * ny_, 0);
    for (int iy = 0; iy < ny_; ++iy) {
      for (int ix = 0; ix < nx_; ++ix) {
        const Vec2 c = Center(ix, iy);
        const double d = std::min({c.x - room.min.x, room.max.x - c.x, c.y - room.min.y, room.max.y - c.y});
        walls_[Index(ix, iy)] = d < r_;
      }
    }
  }

  const std::vector<uint8_t>& walls() const { return walls_; }

  void Block(const Box2& solid, std::vector<uint8_t>& cells) const {
    const int x0 = std::max(0, static_cast<int>(std::floor((solid.min.x - r_ - room_.min.x) / kCellM)));
    const int x1 = std::min(nx_ - 1, static_cast<int>(std::floor((solid.max.x + r_ - room_.min.x) / kCellM)));
    const int y0 = std::max(0, static_cast<int>(std::floor((solid.min.y - r_ - room_.min.y) / kCellM)));
    const int y1 = std::min(ny_ - 1, static_cast<int>(std::floor((solid.max.y + r_ - room_.min.y) / kCellM)));
    for (int iy = y0; iy <= y1; ++iy) {
      for (int ix = x0; ix <= x1; ++ix) {
        const Vec2 c = Center(ix, iy);
        const double dx = std::max({solid.min.x - c.x, 0.0, c.x - solid.max.x});
        const double dy = std::max({solid.min.y - c.y, 0.0, c.y - solid.max.y});
        if (dx * dx + dy * dy < r_ * r_) cells[Index(ix, iy)] = 1;
      }
    }
  }

  // True if the free cells form one region containing every anchor.
  bool Connected(const std::vector<uint8_t>& cells, const std::vector<Vec2>& anchors) const {
    std::vector<int> anchor_cells;
    for (Vec2 a : anchors) {
      const int ix = std::clamp(static_cast<int>(std::floor((a.x - room_.min.x) / kCellM)), 0, nx_ - 1);
      const int iy = std::clamp(static_cast<int>(std::floor((a.y - room_.min.y) / kCellM)), 0, ny_ - 1);
      const int i = static_cast<int>(Index(ix, iy));
      if (cells[static_cast<size_t>(i)]) return false;
      anchor_cells.push_back(i);
    }
    size_t free_count = 0;
    int start = -1;
    for (size_t i = 0; i < cells.size(); ++i) {
      if (!cells[i]) {
        ++free_count;
        if (start < 0) start = static_cast<int>(i);
      }
    }
    if (free_count == 0) return anchors.empty();
    if (!anchor_cells.empty()) start = anchor_cells[0];
    std::vector<uint8_t> seen(cells.size(), 0);
    std::vector<int> queue = {start};
    seen[static_cast<size_t>(start)] = 1;
    for (size_t head = 0; head < queue.size(); ++head) {
      const int i = queue[head];
      const int ix = i % nx_, iy = i / nx_;
      const int nbr[4][2] = {{ix + 1, iy}, {ix - 1, iy}, {ix, iy + 1}, {ix, iy - 1}};
      for (const auto& n : nbr) {
        if (n[0] < 0 || n[1] < 0 || n[0] >= nx_ || n[1] >= ny_) continue;
        const size_t j = Index(n[0], n[1]);
        if (cells[j] || seen[j]) continue;
        seen[j] = 1;
        queue.push_back(static_cast<int>(j));
      }
    }
    if (queue.size() != free_count) return false;
    for (int a : anchor_cells) {
      if (!seen[static_cast<size_t>(a)]) return false;
    }
    return true;
  }

 private:
  Vec2 Center(int ix, int iy) const { return {room_.min.x + (ix + 0.5) * kCellM, room_.min.y + (iy + 0.5) * kCellM}; }
  size_t Index(int ix, int iy) const { return static_cast<size_t>(iy) * static_cast<size_t>(nx_) + static_cast<size_t>(ix); }

  Box2 room_;
  double r_;
  int nx_ = 1, ny_ = 1;
  std::vector<uint8_t> walls_;
};

// ---- Groups: furniture and objects placed together ---------------------------

// Something to put on a support surface of a piece of furniture: at `offset`
// in the furniture frame if it fits there, else anywhere it fits.
struct Item {
  ObjectLabel label;
  std::optional<int> level;  // support surface index; default the top-most
  std::optional<Vec2> offset;
  bool essential = false;
};

struct Part {
  enum class Kind : uint8_t { kFurniture, kFloorObject, kWallObject };
  Kind kind = Kind::kFurniture;
  FurnitureType type = kTable;
  ObjectLabel label = kPlant;
  Vec2 offset;                   // group frame
  int quarter = 0;               // yaw in the group frame, quarter turns
  std::array<double, 3> size{};  // furniture; objects take their label's size
  double z_m = 0.0;              // wall objects: height of the bottom edge
  std::vector<Item> items;

  // Footprint extent (x, y) in the part's own frame.
  Vec2 Extent() const {
    if (kind == Kind::kFurniture) return {size[0], size[1]};
    const auto& s = Info(label).size_m;
    return {s[0], s[1]};
  }
};

// Parts in a group frame whose +y points at the wall the group stands against
// (wall groups: footprint.max.y == 0 is the wall) or centred (free groups).
// The footprint includes the clear space kept in front of the parts.
struct Group {
  std::vector<Part> parts;
  Box2 footprint;
  bool against_wall = true;
};

Part Piece(FurnitureType type, std::array<double, 3> size, Vec2 offset = {}, int quarter = 0,
               std::vector<Item> items = {}) {
  Part p;
  p.type = type;
  p.size = size;
  p.offset = offset;
  p.quarter = quarter;
  p.items = std::move(items);
  return p;
}

// One piece with its back to the wall and `front_m` of clear floor before it.
Group AgainstWall(Part part, double front_m) {
  const Vec2 e = part.Extent();
  part.offset = {0.0, -0.5 * e.y};
  part.quarter = 0;
  Group g;
  g.footprint = Rect({-0.5 * e.x, -(e.y + front_m)}, {0.5 * e.x, 0.0});
  g.parts.push_back(std::move(part));
  return g;
}

Group FloorObjectAgainstWall(ObjectLabel label, double front_m) {
  Part p;
  p.kind = Part::Kind::kFloorObject;
  p.label = label;
  return AgainstWall(std::move(p), front_m);
}

constexpr std::array<double, 3> kDeskChair = {0.5, 0.5, 0.9};
constexpr std::array<double, 3> kTableChair = {0.45, 0.45, 0.9};
constexpr double kChairGapM = 0.05;
constexpr double kPullOutM = 0.15;

// A desk against the wall with its chair in front (the chair faces the desk).
Group Workstation(double width, double depth, std::vector<Item> items) {
  Group g;
  g.parts.push_back(Piece(kDesk, {width, depth, 0.72}, {0.0, -0.5 * depth}, 0, std::move(items)));
  const double chair_y = -(depth + kChairGapM + 0.5 * kDeskChair[1]);
  g.parts.push_back(Piece(kChair, kDeskChair, {0.0, chair_y}, 2));
  g.footprint = Rect({-0.5 * width, -(depth + kChairGapM + kDeskChair[1] + 0.3)}, {0.5 * width, 0.0});
  return g;
}

// A free-standing table, its long side along x, with `per_side` chairs along
// each long side and optionally one at each end, all facing the table.
Group TableWithChairs(double length, double depth, double height, int per_side, bool ends, std::vector<Item> items) {
  Group g;
  g.against_wall = false;
  g.parts.push_back(Piece(kTable, {length, depth, height}, {}, 0, std::move(items)));
  const double cy = 0.5 * depth + kChairGapM + 0.5 * kTableChair[1];
  for (int i = 0; i < per_side; ++i) {
    const double x = -0.5 * length + length * (i + 0.5) / per_side;
    g.parts.push_back(Piece(kChair, kTableChair, {x, cy}, 0));    // back to +y, faces the table
    g.parts.push_back(Piece(kChair, kTableChair, {x, -cy}, 2));
  }
  const double cx = 0.5 * length + kChairGapM + 0.5 * kTableChair[1];
  if (ends) {
    g.parts.push_back(Piece(kChair, kTableChair, {cx, 0.0}, 3));
    g.parts.push_back(Piece(kChair, kTableChair, {-cx, 0.0}, 1));
  }
  const double hy = per_side > 0 ? cy + 0.5 * kTableChair[1] + kPullOutM : 0.5 * depth + 0.1;
  const double hx = ends ? cx + 0.5 * kTableChair[1] + kPullOutM : 0.5 * length + 0.1;
  g.footprint = Rect({-hx, -hy}, {hx, hy});
  return g;
}

// A row of `n` upright books or binders starting at x0 along a shelf board.
void AddRow(std::vector<Item>& items, ObjectLabel label, int level, int n, double x0) {
  const double pitch = Info(label).size_m[0] + 0.01;
  for (int i = 0; i < n; ++i) items.push_back({label, level, Vec2{Mm(x0 + i * pitch), 0.0}});
}

// ---- The furnisher -------------------------------------------------------------

class Furnisher {
 public:
  Furnisher(std::string room_id, const Box2& room, const std::vector<Doorway>& doorways, Rng& rng)
      : room_id_(std::move(room_id)), room_(room), rng_(rng), space_(room, kFreeSpaceRadiusM) {
    blocked_ = space_.walls();
    for (const Doorway& d : doorways) {
      const Vec2 along{-d.inward.y, d.inward.x};
      const double half = 0.5 * d.width_m + kDoorSideM;
      keep_out_.push_back(Rect(d.center - half * along, d.center + half * along + kDoorDepthM * d.inward));
      anchors_.push_back(d.center + (kFreeSpaceRadiusM + 0.1) * d.inward);
    }
  }

  Rng& rng() { return rng_; }
  double SizeX() const { return room_.max.x - room_.min.x; }
  double SizeY() const { return room_.max.y - room_.min.y; }
  double Area() const { return SizeX() * SizeY(); }
  bool ok() const { return missing_.empty(); }
  const std::string& missing() const { return missing_; }

  // Places the first of `options` that fits anywhere; records a failure if none
  // does and `essential` names what was being placed.
  bool PlaceFirst(const std::vector<Group>& options, const char* essential = nullptr) {
    for (const Group& g : options) {
      if (PlaceGroup(g)) return true;
    }
    if (essential != nullptr && missing_.empty()) missing_ = essential;
    return false;
  }
  bool Place(const Group& g, const char* essential = nullptr) { return PlaceFirst({g}, essential); }

  // Records a failure if an essential item of the placements so far did not fit.
  void RequireItems(const char* what) {
    if (item_failed_ && missing_.empty()) missing_ = what;
    item_failed_ = false;
  }

  FurnishedRoom Take() { return std::move(out_); }

 private:
  bool PlaceGroup(const Group& g) {
    for (int attempt = 0; attempt < kTries; ++attempt) {
      int q = 0;
      Vec2 t;
      if (g.against_wall) {
        q = rng_.UniformInt(0, 3);  // 0 north, 1 west, 2 south, 3 east
        if (!WallPose(g.footprint, q, &t)) continue;
      } else {
        // Long side along the room's long side, mostly.
        const bool group_long_x = g.footprint.max.x - g.footprint.min.x >= g.footprint.max.y - g.footprint.min.y;
        const bool room_long_x = SizeX() >= SizeY();
        q = (group_long_x == room_long_x) != rng_.Bernoulli(0.15) ? 0 : 1;
        if (!FreePose(g.footprint, q, &t)) continue;
      }
      if (TryCommit(g, t, q)) return true;
    }
    return false;
  }

  // A uniformly random position along wall q (multiples of 5 cm) for a wall group.
  bool WallPose(const Box2& footprint, int q, Vec2* t) {
    const Box2 b = Transform(footprint, {}, q);
    const Box2& r = room_;
    const bool along_x = (q % 2) == 0;
    const double lo = along_x ? r.min.x + kWallGapM - b.min.x : r.min.y + kWallGapM - b.min.y;
    const double hi = along_x ? r.max.x - kWallGapM - b.max.x : r.max.y - kWallGapM - b.max.y;
    if (hi < lo - 1e-9) return false;
    const double s = lo + 0.05 * rng_.UniformInt(0, static_cast<int>(std::floor((hi - lo) / 0.05 + 1e-9)));
    switch (q) {
      case 0: *t = {s, r.max.y - kWallGapM - b.max.y}; break;
      case 1: *t = {r.min.x + kWallGapM - b.min.x, s}; break;
      case 2: *t = {s, r.min.y + kWallGapM - b.min.y}; break;
      default: *t = {r.max.x - kWallGapM - b.max.x, s}; break;
    }
    return true;
  }

  // A uniformly random position (multiples of 5 cm) that keeps a free group
  // at least 0.3 m off the walls.
  bool FreePose(const Box2& footprint, int q, Vec2* t) {
    const Box2 b = Transform(footprint, {}, q);
    constexpr double kMargin = 0.3;
    const double x_lo = room_.min.x + kMargin - b.min.x, x_hi = room_.max.x - kMargin - b.max.x;
    const double y_lo = room_.min.y + kMargin - b.min.y, y_hi = room_.max.y - kMargin - b.max.y;
    if (x_hi < x_lo - 1e-9 || y_hi < y_lo - 1e-9) return false;
    *t = {x_lo + 0.05 * rng_.UniformInt(0, static_cast<int>(std::floor((x_hi - x_lo) / 0.05 + 1e-9))),
          y_lo + 0.05 * rng_.UniformInt(0, static_cast<int>(std::floor((y_hi - y_lo) / 0.05 + 1e-9)))};
    return true;
  }

  bool TryCommit(const Group& g, Vec2 t, int q) {
    const Box2 fp = Transform(g.footprint, t, q);
    if (fp.min.x < room_.min.x + kWallGapM - 1e-6 || fp.max.x > room_.max.x - kWallGapM + 1e-6 ||
        fp.min.y < room_.min.y + kWallGapM - 1e-6 || fp.max.y > room_.max.y - kWallGapM + 1e-6) {
      return false;
    }
    for (const Box2& k : keep_out_) {
      if (Intersect(fp, k, 0.0)) return false;
    }
    for (const Box2& p : out_.footprints) {
      if (Intersect(fp, p, kFootprintGapM)) return false;
    }
    std::vector<uint8_t> cells = blocked_;
    for (const Part& part : g.parts) space_.Block(PartBox(part, t, q), cells);
    if (!space_.Connected(cells, anchors_)) return false;
    blocked_ = std::move(cells);
    out_.footprints.push_back(fp);
    for (const Part& part : g.parts) Emit(part, t, q);
    return true;
  }

  static Box2 PartBox(const Part& part, Vec2 t, int q) {
    const Vec2 e = part.Extent();
    return Transform(Centered({}, e.x, e.y), t + Turn(part.offset, q), q + part.quarter);
  }

  std::string NextId(std::string_view kind) {
    const int n = ++counters_[std::string(kind)];
    return absl::StrCat(room_id_, "_", std::string(kind), "_", n);
  }

  void Emit(const Part& part, Vec2 t, int q) {
    const Vec2 c = t + Turn(part.offset, q);
    const Vec2 center{Mm(c.x), Mm(c.y)};
    const double yaw = QuarterYaw(q + part.quarter);
    if (part.kind == Part::Kind::kFurniture) {
      FurnitureSpec f;
      f.id = NextId(Name(part.type));
      f.room = room_id_;
      f.type = part.type;
      f.center = center;
      f.size_m = part.size;
      f.yaw_rad = yaw;
      PlaceItems(f, part.items);
      out_.furniture.insert(out_.furniture.end(), std::move(f));
      return;
    }
    ObjectSpec o;
    o.id = NextId(Name(part.label));
    o.label = part.label;
    o.position = std::array<double, 3>{center.x, center.y, part.kind == Part::Kind::kWallObject ? part.z_m : 0.0};
    o.yaw_rad = yaw;
    out_.objects.push_back(std::move(o));
  }

  // Puts `items` on the support surfaces of `f` (offsets in its frame).
  void PlaceItems(const FurnitureSpec& f, const std::vector<Item>& items) {
    Furniture body;
    body.type = f.type;
    body.size_m = f.size_m;
    const std::vector<SupportSurface> surfaces = FurnitureSupportSurfaces(body, 0);
    struct Placed {
      int level;
      Vec2 c, half;
    };
    std::vector<Placed> placed;
    for (const Item& item : items) {
      if (surfaces.empty()) {
        item_failed_ |= item.essential;
        continue;
      }
      const int n = static_cast<int>(surfaces.size());
      const int level = std::clamp(item.level.value_or(n - 1), 0, n - 1);
      const SupportSurface& s = surfaces[static_cast<size_t>(level)];
      const auto& size = Info(item.label).size_m;
      const Vec2 half{0.5 * size[0], 0.5 * size[1]};
      const double fx = 0.5 * s.size_x_m - kSurfaceMarginM - half.x, fy = 0.5 * s.size_y_m - kSurfaceMarginM - half.y;
      bool done = false;
      if (size[2] <= s.clearance_m && fx >= 0 && fy >= 0) {
        auto fits = [&](Vec2 c) {
          if (std::fabs(c.x) > fx + 1e-9 || std::fabs(c.y) > fy + 1e-9) return false;
          for (const Placed& p : placed) {
            if (p.level == level && std::fabs(p.c.x - c.x) < p.half.x + half.x + kObjectGapM &&
                std::fabs(p.c.y - c.y) < p.half.y + half.y + kObjectGapM) {
              return false;
            }
          }
          return true;
        };
        std::optional<Vec2> at;
        if (item.offset && fits(*item.offset)) at = item.offset;
        for (int attempt = 0; !at && attempt < 30; ++attempt) {
          const Vec2 c{Mm(0.01 * std::floor(rng_.Uniform(-fx, fx) * 100.0)), Mm(0.01 * std::floor(rng_.Uniform(-fy, fy) * 100.0))};
          if (fits(c)) at = c;
        }
        if (at) {
          placed.push_back({level, *at, half});
          ObjectSpec o;
          o.id = NextId(Name(item.label));
          o.label = item.label;
          o.on = f.id;
          o.level = level;
          o.offset = {Mm(at->x), Mm(at->y)};
          out_.objects.push_back(std::move(o));
          done = true;
        }
      }
      if (!done) item_failed_ |= item.essential;
    }
  }

  std::string room_id_;
  Box2 room_;
  Rng& rng_;
  FreeSpace space_;
  std::vector<uint8_t> blocked_;
  std::vector<Box2> keep_out_;
  std::vector<Vec2> anchors_;
  std::map<std::string, int> counters_;
  FurnishedRoom out_;
  std::string missing_;
  bool item_failed_ = false;
};

// ---- Recipes --------------------------------------------------------------------

void Plants(Furnisher& f, double p_plant, double p_bin) {
  if (f.rng().Bernoulli(p_plant)) f.Place(FloorObjectAgainstWall(kPlant, 0.0));
  if (f.rng().Bernoulli(p_bin)) f.Place(FloorObjectAgainstWall(kTrashBin, 0.0));
}

// Rows of books (and binders) on random boards of a bookcase or shelf `width` wide.
std::vector<Item> Books(Rng& rng, double width, int levels, int max_rows, bool binders) {
  std::vector<Item> items;
  const int rows = rng.UniformInt(1, max_rows);
  const double left = -(0.5 * width - 0.08);
  for (int r = 0; r < rows; ++r) {
    const int level = rng.UniformInt(0, levels - 1);
    const double x0 = Mm(rng.Quantized(0.0, 0.2, 0.05) + left);
    if (binders && rng.Bernoulli(0.4)) {
      AddRow(items, kBinder, level, rng.UniformInt(1, 4), x0);
    } else {
      AddRow(items, kBook, level, rng.UniformInt(2, 6), x0);
    }
  }
  return items;
}

void FurnishOffice(Furnisher& f) {
  Rng& rng = f.rng();
  const bool two = f.Area() >= 16.0 && std::min(f.SizeX(), f.SizeY()) >= 3.4 && rng.Bernoulli(0.6);
  for (int i = 0; i < (two ? 2 : 1); ++i) {
    std::vector<Group> options;
    const double widths[] = {1.6, 1.4, 1.2};
    for (int k = rng.UniformInt(0, 1); k < 3; ++k) {
      const double w = widths[k], d = w >= 1.4 ? 0.8 : 0.7;
      std::vector<Item> items = {{kMonitor, std::nullopt, Vec2{0.0, Mm(0.5 * d - 0.16)}, true},
                                 {kKeyboard, std::nullopt, Vec2{0.0, Mm(-0.5 * d + 0.14)}, true}};
      const double side = rng.Bernoulli(0.5) ? 1.0 : -1.0;
      if (rng.Bernoulli(0.5)) items.push_back({kTelephone, std::nullopt, Vec2{Mm(side * (0.5 * w - 0.17)), 0.1}});
      if (rng.Bernoulli(0.3)) items.push_back({kLaptop, std::nullopt, Vec2{Mm(-side * (0.5 * w - 0.22)), -0.05}});
      options.push_back(Workstation(w, d, std::move(items)));
    }
    f.PlaceFirst(options, i == 0 ? "a desk with a chair" : nullptr);
    f.RequireItems("a monitor and keyboard on the desk");
  }
  // Storage: a bookcase and/or a shelf, at least one of them.
  const bool bookcase = rng.Bernoulli(0.75);
  bool stored = false;
  if (bookcase) {
    const double w = rng.Bernoulli(0.5) ? 0.8 : 1.0;
    stored = f.PlaceFirst({AgainstWall(Piece(kBookcase, {w, 0.38, 1.9}, {}, 0, Books(rng, w, 5, 3, true)), 0.45),
                           AgainstWall(Piece(kBookcase, {0.6, 0.38, 1.9}, {}, 0, Books(rng, 0.6, 5, 2, true)), 0.45)});
  }
  if (!bookcase || rng.Bernoulli(0.6) || !stored) {
    const double w = rng.Bernoulli(0.5) ? 0.8 : 1.0;
    std::vector<Item> items = Books(rng, w, 3, 2, true);
    if (rng.Bernoulli(0.5)) items.push_back({kBinder, 0, std::nullopt});
    f.PlaceFirst({AgainstWall(Piece(kShelf, {w, 0.4, 1.2}, {}, 0, items), 0.45),
                  AgainstWall(Piece(kShelf, {0.6, 0.4, 1.2}, {}, 0, Books(rng, 0.6, 3, 1, false)), 0.45)},
                 stored ? nullptr : "a bookcase or a shelf");
  }
  if (rng.Bernoulli(0.35)) f.Place(AgainstWall(Piece(kCabinet, {0.5, 0.6, 0.7}), 0.35));
  if (!two && f.Area() >= 14.0 && rng.Bernoulli(0.6)) {
    std::vector<Item> items;
    if (rng.Bernoulli(0.3)) items.push_back({kLaptop, std::nullopt, std::nullopt});
    f.Place(TableWithChairs(0.8, 0.8, 0.72, 1, false, items));
  }
  Plants(f, 0.5, 0.8);
}

void FurnishKitchen(Furnisher& f) {
  Rng& rng = f.rng();
  std::vector<Group> counters;
  const bool microwave = rng.Bernoulli(0.8), kettle = rng.Bernoulli(0.6);
  for (double len : {3.2, 2.8, 2.4, 2.2}) {
    if (len > std::max(f.SizeX(), f.SizeY()) - 0.4) continue;
    const double end = 0.5 * len - 0.02;
    // Coffee machine at the left end, microwave at the right, the sink between.
    std::vector<Item> items = {{kSink, std::nullopt, Vec2{Mm(rng.Quantized(0.0, 0.1, 0.05)), 0.0}, true},
                               {kCoffeeMachine, std::nullopt, Vec2{Mm(-end + 0.17), 0.06}, true}};
    if (microwave) items.push_back({kMicrowave, std::nullopt, Vec2{Mm(end - 0.27), 0.07}});
    if (kettle) items.push_back({kKettle, std::nullopt, std::nullopt});
    counters.push_back(AgainstWall(Piece(kCounter, {len, 0.6, 0.9}, {}, 0, items), 0.6));
  }
  f.PlaceFirst(counters, "a counter");
  f.RequireItems("a sink and a coffee machine on the counter");
  f.Place(FloorObjectAgainstWall(kFridge, 0.6), "a fridge");
  if (rng.Bernoulli(0.6)) {
    std::vector<Item> items;
    if (rng.Bernoulli(0.5)) items.push_back({rng.Bernoulli(0.5) ? kKettle : kMicrowave, std::nullopt, std::nullopt});
    f.Place(AgainstWall(Piece(kCabinet, {1.0, 0.6, 0.9}, {}, 0, items), 0.4));
  }
  if (rng.Bernoulli(0.95)) {
    f.PlaceFirst({TableWithChairs(1.2, 0.8, 0.75, 2, false, {}), TableWithChairs(1.0, 0.8, 0.75, 1, true, {}),
                  TableWithChairs(0.8, 0.8, 0.75, 1, false, {})});
  }
  Plants(f, 0.2, 0.9);
}

void FurnishMeetingRoom(Furnisher& f) {
  Rng& rng = f.rng();
  const double longest = std::max(f.SizeX(), f.SizeY());
  std::vector<Group> tables;
  for (double len = std::min(3.6, 0.2 * std::floor((longest - 2.6) / 0.2 + 1e-9)); len >= 1.2 - 1e-9; len -= 0.4) {
    const double depth = len >= 2.8 ? 1.2 : 1.0;
    const int per_side = std::max(2, static_cast<int>(std::floor((len - 0.2) / 0.6 + 1e-9)));
    std::vector<Item> items = {{kProjector, std::nullopt, Vec2{0.0, 0.0}, true}};
    if (rng.Bernoulli(0.4)) items.push_back({kLaptop, std::nullopt, std::nullopt});
    if (rng.Bernoulli(0.3)) items.push_back({kTelephone, std::nullopt, std::nullopt});
    const bool ends = longest - len >= 3.4;
    tables.push_back(TableWithChairs(Mm(len), depth, 0.74, per_side, ends, items));
    if (ends) tables.push_back(TableWithChairs(Mm(len), depth, 0.74, per_side, false, items));
  }
  f.PlaceFirst(tables, "a table with chairs");
  f.RequireItems("a projector on the table");
  Part board;
  board.kind = Part::Kind::kWallObject;
  board.label = kWhiteboard;
  board.z_m = 0.9;
  f.Place(AgainstWall(board, 0.3), "a whiteboard");
  if (rng.Bernoulli(0.6)) f.Place(AgainstWall(Piece(kCabinet, {1.2, 0.5, 0.75}), 0.35));
  Plants(f, 0.5, 0.4);
}

void FurnishPrinterRoom(Furnisher& f) {
  Rng& rng = f.rng();
  const int printers = f.Area() >= 12.0 && rng.Bernoulli(0.5) ? 2 : 1;
  for (int i = 0; i < printers; ++i) {
    const std::vector<Item> items = {{kPrinter, std::nullopt, Vec2{0.0, 0.0}, true}};
    f.PlaceFirst({AgainstWall(Piece(kCabinet, {0.8, 0.6, 0.75}, {}, 0, items), 0.6),
                  AgainstWall(Piece(kTable, {1.2, 0.7, 0.72}, {}, 0, items), 0.6)},
                 i == 0 ? "a printer stand" : nullptr);
    f.RequireItems("a printer");
  }
  if (rng.Bernoulli(0.8)) {
    std::vector<Item> items;
    for (int k = rng.UniformInt(1, 3); k > 0; --k) items.push_back({kCardboardBox, rng.UniformInt(0, 1), std::nullopt});
    AddRow(items, kBinder, 1, rng.UniformInt(0, 4), -0.4);
    f.Place(AgainstWall(Piece(kShelf, {1.0, 0.4, 1.2}, {}, 0, items), 0.45));
  }
  if (rng.Bernoulli(0.4)) {
    std::vector<Item> items;
    if (rng.Bernoulli(0.5)) items.push_back({kCardboardBox, std::nullopt, std::nullopt});
    f.Place(AgainstWall(Piece(kCabinet, {0.8, 0.5, 0.9}, {}, 0, items), 0.35));
  }
  Plants(f, 0.0, 0.8);
}

void FurnishRestroom(Furnisher& f) {
  Rng& rng = f.rng();
  const int toilets = std::clamp(static_cast<int>(std::floor((std::min(f.SizeX(), f.SizeY()) - 0.4) / 0.9)), 1, 3);
  for (int i = 0; i < toilets; ++i) f.Place(FloorObjectAgainstWall(kToilet, 0.5), i == 0 ? "a toilet" : nullptr);
  if (rng.Bernoulli(0.9)) {
    const std::vector<Item> items = {{kSink, std::nullopt, Vec2{0.0, 0.0}}};
    f.PlaceFirst({AgainstWall(Piece(kCounter, {1.6, 0.6, 0.85}, {}, 0, items), 0.6),
                  AgainstWall(Piece(kCounter, {1.2, 0.6, 0.85}, {}, 0, items), 0.6),
                  AgainstWall(Piece(kCounter, {0.9, 0.6, 0.85}, {}, 0, items), 0.6)});
  }
  Plants(f, 0.0, 0.8);
}

void FurnishStorage(Furnisher& f) {
  Rng& rng = f.rng();
  const int shelves = rng.UniformInt(2, 4);
  for (int i = 0; i < shelves; ++i) {
    std::vector<Item> items;
    for (int level = 0; level < 4; ++level) {
      if (rng.Bernoulli(0.5)) items.push_back({kCardboardBox, level, std::nullopt});
      if (rng.Bernoulli(0.3)) AddRow(items, kBinder, level, rng.UniformInt(1, 3), 0.1);
    }
    f.PlaceFirst({AgainstWall(Piece(kShelf, {1.0, 0.45, 1.8}, {}, 0, items), 0.5),
                  AgainstWall(Piece(kShelf, {0.8, 0.45, 1.8}, {}, 0, items), 0.5)},
                 i == 0 ? "a shelf" : nullptr);
  }
  for (int k = rng.UniformInt(0, 3); k > 0; --k) f.Place(FloorObjectAgainstWall(kCardboardBox, 0.2));
  if (rng.Bernoulli(0.4)) f.Place(AgainstWall(Piece(kCabinet, {0.8, 0.6, 1.0}), 0.35));
}

void FurnishCorridor(Furnisher& f, RoomStyle style) {
  Rng& rng = f.rng();
  if (style == RoomStyle::kLobby) {
    for (int k = rng.UniformInt(1, 2); k > 0; --k) f.Place(AgainstWall(Piece(kSofa, {1.8, 0.8, 0.8}), 0.4));
    for (int k = rng.UniformInt(1, 2); k > 0; --k) f.Place(FloorObjectAgainstWall(kPlant, 0.0));
    if (rng.Bernoulli(0.7)) f.Place(FloorObjectAgainstWall(kTrashBin, 0.0));
    return;
  }
  const int n = rng.UniformInt(0, 1 + static_cast<int>(std::max(f.SizeX(), f.SizeY()) / 10.0));
  for (int k = 0; k < n; ++k) f.Place(FloorObjectAgainstWall(rng.Bernoulli(0.5) ? kPlant : kTrashBin, 0.0));
}

}  // namespace

std::span<const FurnitureType> SuitableFurniture(RoomCategory category) {
  switch (category) {
    case kCorridor: return kCorridorFurniture;
    case kOffice: return kOfficeFurniture;
    case kKitchen: return kKitchenFurniture;
    case kMeetingRoom: return kMeetingFurniture;
    case kPrinterRoom: return kPrinterFurniture;
    case kRestroom: return kRestroomFurniture;
    case kStorage: return kStorageFurniture;
  }
  return {};
}

bool Suits(RoomCategory category, FurnitureType type) {
  const auto types = SuitableFurniture(category);
  return std::find(types.begin(), types.end(), type) != types.end();
}

std::span<const LandmarkRule> LandmarkRules() { return Rules(); }

const LandmarkRule* FindLandmarkRule(ObjectLabel label) {
  for (const LandmarkRule& r : Rules()) {
    if (r.label == label) return &r;
  }
  return nullptr;
}

absl::StatusOr<FurnishedRoom> FurnishRoom(const std::string& room_id, RoomCategory category, RoomStyle style,
                                          const Box2& room, const std::vector<Doorway>& doorways, Rng& rng) {
  std::string missing;
  // A few fresh draws before giving up: a crowded room can fail by bad luck.
  for (int attempt = 0; attempt < 6; ++attempt) {
    Furnisher f(room_id, room, doorways, rng);
    switch (category) {
      case kCorridor: FurnishCorridor(f, style); break;
      case kOffice: FurnishOffice(f); break;
      case kKitchen: FurnishKitchen(f); break;
      case kMeetingRoom: FurnishMeetingRoom(f); break;
      case kPrinterRoom: FurnishPrinterRoom(f); break;
      case kRestroom: FurnishRestroom(f); break;
      case kStorage: FurnishStorage(f); break;
    }
    if (f.ok()) return f.Take();
    missing = f.missing();
  }
  return absl::FailedPreconditionError(absl::StrCat("room '", room_id, "' (", std::string(Name(category)), ", ",
                                                    room.max.x - room.min.x, " x ", room.max.y - room.min.y,
                                                    " m) has no room for ", missing));
}

}  // namespace avs::sim::worldgen
