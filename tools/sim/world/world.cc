#include "tools/sim/world/world.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "absl/strings/str_cat.h"
#include "onboard/common/status_macros.h"

namespace avs::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kCollinearTolM = 1e-3;   // edges this close count as one wall
constexpr double kDoorOnWallTolM = 0.02;  // a door centre may be this far off its wall
constexpr double kRoomOverlapTolM2 = 1e-3;
constexpr double kOutsideTolM2 = 1e-4;    // footprint area allowed outside a room
constexpr double kMinRoomAreaM2 = 0.25;
constexpr double kMaxCoordM = 1e4;       // a floor beyond ±10 km is a typo
constexpr size_t kMaxPolygonVertices = 256;

bool Sane(double v) { return std::isfinite(v) && std::fabs(v) <= kMaxCoordM; }
bool Sane(Vec2 p) { return Sane(p.x) && Sane(p.y); }
const std::string kSaneMessage = "coordinates must be finite and within ±10000 m";

std::string Fmt(Vec2 p) { return absl::StrCat("[", p.x, ", ", p.y, "]"); }
std::string Q(const std::string& s) { return absl::StrCat("'", s, "'"); }

std::string Indexed(const char* list, size_t i) { return absl::StrCat(list, "[", i, "]"); }

class Errors {
 public:
  explicit Errors(const WorldSourceMap& source) : source_(source) {}
  absl::Status At(const std::string& path, const std::string& message) const {
    return absl::InvalidArgumentError(absl::StrCat(source_.Where(path), ": ", path, ": ", message));
  }
  std::string Where(const std::string& path) const { return source_.Where(path); }

 private:
  const WorldSourceMap& source_;
};

double OutsideArea(const Polygon& footprint, const std::vector<Triangle>& room_triangles) {
  const double area = std::fabs(SignedArea(footprint));
  return area - IntersectionArea(Triangulate(footprint), room_triangles);
}

// Does an object footprint (pose in the surface frame) fit on the surface?
bool FitsOnSurface(const Pose2& X_surface_object, double sx, double sy, const SupportSurface& s) {
  for (Vec2 c : OrientedRectangle(X_surface_object, sx, sy)) {
    if (std::fabs(c.x) > 0.5 * s.size_x_m + 1e-6 || std::fabs(c.y) > 0.5 * s.size_y_m + 1e-6) return false;
  }
  return true;
}

std::string DescribeLevel(const std::vector<SupportSurface>& surfaces, int level) {
  if (surfaces[static_cast<size_t>(level)].clearance_m == kInf) return "the top";
  return absl::StrCat("shelf level ", level);
}

}  // namespace

std::string WorldSourceMap::Where(const std::string& path) const {
  for (std::string p = path;;) {
    if (auto it = where.find(p); it != where.end()) return it->second;
    const size_t cut = p.find_last_of(".[");
    if (cut == std::string::npos || cut == 0) break;
    p.resize(cut);
  }
  return fallback;
}

std::vector<Solid> FurnitureSolids(const Furniture& f) {
  const double sx = f.size_m[0], sy = f.size_m[1], sz = f.size_m[2];
  const Pose2& X = f.X_map_furniture;
  std::vector<Solid> out;
  auto box = [&](Vec2 c_local, double bx, double by, double z0, double z1) {
    if (z1 > z0 && bx > 0 && by > 0) out.push_back({X * Pose2{c_local, 0.0}, bx, by, z0, z1});
  };
  auto legs = [&](double height_m) {
    const double lx = std::fmin(kLegSizeM, sx), ly = std::fmin(kLegSizeM, sy);
    const double ox = std::fmax(0.0, 0.5 * sx - kLegInsetM - 0.5 * lx);
    const double oy = std::fmax(0.0, 0.5 * sy - kLegInsetM - 0.5 * ly);
    for (double px : {-ox, ox}) {
      for (double py : {-oy, oy}) box({px, py}, lx, ly, 0.0, height_m);
    }
  };
  switch (Info(f.type).body) {
    case FurnitureBody::kSolid:
      box({0, 0}, sx, sy, 0.0, sz);
      break;
    case FurnitureBody::kLegged: {
      const double top = std::fmin(kTopThicknessM, sz);
      legs(sz - top);
      box({0, 0}, sx, sy, sz - top, sz);
      break;
    }
    case FurnitureBody::kChair: {
      const double seat_top = std::fmin(kChairSeatHeightM, sz);
      const double seat = std::fmin(kChairSeatThicknessM, seat_top);
      legs(seat_top - seat);
      box({0, 0}, sx, sy, seat_top - seat, seat_top);
      const double back = std::fmin(kChairBackrestDepthM, sy);
      box({0, 0.5 * sy - 0.5 * back}, sx, back, seat_top, sz);
      break;
    }
  }
  return out;
}

std::vector<SupportSurface> FurnitureSupportSurfaces(const Furniture& f, int furniture_index) {
  const FurnitureTypeInfo& info = Info(f.type);
  const double sx = f.size_m[0] - 2 * kSupportMarginM, sy = f.size_m[1] - 2 * kSupportMarginM;
  const double sz = f.size_m[2];
  std::vector<SupportSurface> out;
  if (sx <= 0 || sy <= 0) return out;
  auto add = [&](double z, double clearance) {
    out.push_back({furniture_index, static_cast<int>(out.size()), f.X_map_furniture, sx, sy, z, clearance});
  };
  if (info.shelf_pitch_m > 0) {
    const double ceiling = sz - kShelfBoardThicknessM;  // underside of the top
    for (double z = info.first_shelf_z_m; z < ceiling; z += info.shelf_pitch_m) {
      const double above = std::fmin(z + info.shelf_pitch_m - kShelfBoardThicknessM, ceiling);
      if (above - z >= kMinShelfClearanceM) add(z, above - z);
    }
  }
  if (info.top_supports && sz <= kMaxTopSupportHeightM) add(sz, kInf);
  return out;
}

int World::FindRoom(std::string_view id) const {
  auto it = room_ids_.find(std::string(id));
  return it == room_ids_.end() ? -1 : it->second;
}
int World::FindDoor(std::string_view id) const {
  auto it = door_ids_.find(std::string(id));
  return it == door_ids_.end() ? -1 : it->second;
}
int World::FindFurniture(std::string_view id) const {
  auto it = furniture_ids_.find(std::string(id));
  return it == furniture_ids_.end() ? -1 : it->second;
}
int World::FindObject(std::string_view id) const {
  auto it = object_ids_.find(std::string(id));
  return it == object_ids_.end() ? -1 : it->second;
}

int World::RoomAt(Vec2 p) const {
  for (size_t i = 0; i < rooms_.size(); ++i) {
    const Room& r = rooms_[i];
    const Box2& b = r.bounds;
    if (p.x < b.min.x - 1e-9 || p.x > b.max.x + 1e-9 || p.y < b.min.y - 1e-9 || p.y > b.max.y + 1e-9) continue;
    if (PointInPolygon(p, r.polygon) || DistanceToBoundary(p, r.polygon) <= 1e-9) return static_cast<int>(i);
  }
  return -1;
}

absl::Status World::SetDoorOpen(std::string_view door_id, bool open) {
  const int d = FindDoor(door_id);
  if (d < 0) return absl::NotFoundError(absl::StrCat("world '", name(), "' has no door '", std::string(door_id), "'"));
  obstacles_.SetDoorOpen(d, open);
  return absl::OkStatus();
}

absl::StatusOr<World> BuildWorld(WorldSpec spec) {
  WorldSourceMap source;
  source.fallback = absl::StrCat("world '", spec.name, "'");
  return BuildWorld(std::move(spec), source);
}

absl::StatusOr<World> BuildWorld(WorldSpec spec, const WorldSourceMap& source) {
  const Errors err(source);
  World w;
  if (spec.name.empty()) return err.At("name", "a world needs a name");
  if (!(spec.wall_height_m > 0)) return err.At("wall_height_m", "must be positive");
  if (!(spec.door_height_m > 0 && spec.door_height_m <= spec.wall_height_m)) {
    return err.At("door_height_m", "must be positive and at most wall_height_m");
  }
  if (spec.rooms.empty()) return err.At("rooms", "a world needs at least one room");

  // Ids are unique across all kinds of entity.
  std::unordered_map<std::string, std::string> id_paths;
  auto claim = [&](const std::string& id, const std::string& path) -> absl::Status {
    if (id.empty()) return err.At(path + ".id", "ids must not be empty");
    auto [it, fresh] = id_paths.emplace(id, path);
    if (!fresh) {
      return err.At(path + ".id", absl::StrCat("duplicate id ", Q(id), " (already used by ", it->second,
                                               " at ", err.Where(it->second), ")"));
    }
    return absl::OkStatus();
  };

  // ---- Rooms.
  std::vector<std::vector<Triangle>> room_triangles;
  for (size_t i = 0; i < spec.rooms.size(); ++i) {
    const RoomSpec& rs = spec.rooms[i];
    const std::string path = Indexed("rooms", i);
    AVS_RETURN_IF_ERROR(claim(rs.id, path));
    if (rs.polygon.size() > kMaxPolygonVertices) {
      return err.At(path + ".polygon", absl::StrCat("room ", Q(rs.id), ": at most ", kMaxPolygonVertices,
                                                    " vertices, got ", rs.polygon.size()));
    }
    for (Vec2 p : rs.polygon) {
      if (!Sane(p)) return err.At(path + ".polygon", kSaneMessage);
    }
    if (absl::Status s = ValidateSimpleCcwPolygon(rs.polygon, kMinRoomAreaM2); !s.ok()) {
      return err.At(path + ".polygon", absl::StrCat("room ", Q(rs.id), ": ", std::string(s.message())));
    }
    Room room;
    room.id = rs.id;
    room.category = rs.category;
    room.polygon = rs.polygon;
    room.appearance = Info(rs.category).default_appearance;
    for (auto [rgb, key] : {std::pair{&rs.wall_rgb, "wall_rgb"}, std::pair{&rs.floor_rgb, "floor_rgb"}}) {
      if (!rgb->has_value()) continue;
      for (int c : **rgb) {
        if (c < 0 || c > 255) return err.At(absl::StrCat(path, ".appearance.", key), "colour components must be in [0, 255]");
      }
    }
    if (rs.wall_rgb) room.appearance.wall_rgb = *rs.wall_rgb;
    if (rs.floor_rgb) room.appearance.floor_rgb = *rs.floor_rgb;
    if (rs.floor_pattern) room.appearance.floor_pattern = *rs.floor_pattern;
    room.area_m2 = SignedArea(rs.polygon);
    room.bounds = BoundingBox(rs.polygon);
    w.room_ids_[rs.id] = static_cast<int>(i);
    w.bounds_.Extend(room.bounds.min);
    w.bounds_.Extend(room.bounds.max);
    w.rooms_.push_back(std::move(room));
    room_triangles.push_back(Triangulate(rs.polygon));
  }
  for (size_t j = 0; j < w.rooms_.size(); ++j) {
    for (size_t i = 0; i < j; ++i) {
      if (!w.rooms_[i].bounds.Overlaps(w.rooms_[j].bounds)) continue;
      const double overlap = IntersectionArea(room_triangles[i], room_triangles[j]);
      if (overlap > kRoomOverlapTolM2) {
        return err.At(Indexed("rooms", j) + ".polygon",
                      absl::StrCat("room ", Q(w.rooms_[j].id), " overlaps room ", Q(w.rooms_[i].id), " (",
                                   Indexed("rooms", i), " at ", err.Where(Indexed("rooms", i) + ".polygon"),
                                   ") by ", overlap, " m^2; rooms may share walls but not floor"));
      }
    }
  }

  // ---- Doors.
  for (size_t k = 0; k < spec.doors.size(); ++k) {
    const DoorSpec& ds = spec.doors[k];
    const std::string path = Indexed("doors", k);
    AVS_RETURN_IF_ERROR(claim(ds.id, path));
    Door door;
    door.id = ds.id;
    for (int s = 0; s < 2; ++s) {
      door.rooms[s] = w.FindRoom(ds.rooms[s]);
      if (door.rooms[s] < 0) {
        return err.At(path + ".rooms", absl::StrCat("door ", Q(ds.id), ": unknown room ", Q(ds.rooms[s])));
      }
    }
    if (door.rooms[0] == door.rooms[1]) {
      return err.At(path + ".rooms", absl::StrCat("door ", Q(ds.id), " must connect two different rooms"));
    }
    if (!(ds.width_m > 0 && ds.width_m <= kMaxCoordM)) return err.At(path + ".width", "door width must be positive");
    if (!Sane(ds.center)) return err.At(path + ".center", kSaneMessage);
    const Room& ra = w.rooms_[static_cast<size_t>(door.rooms[0])];
    const Room& rb = w.rooms_[static_cast<size_t>(door.rooms[1])];
    const std::vector<SharedEdge> shared = SharedBoundary(ra.polygon, rb.polygon, kCollinearTolM);
    if (shared.empty()) {
      return err.At(path + ".rooms", absl::StrCat("door ", Q(ds.id), ": rooms ", Q(ra.id), " and ", Q(rb.id),
                                                  " share no wall"));
    }
    const SharedEdge* best = nullptr;
    double best_d = kInf;
    for (const SharedEdge& e : shared) {
      const double d = PointSegmentDistance(ds.center, e.a, e.b);
      if (d < best_d) best_d = d, best = &e;
    }
    if (best_d > kDoorOnWallTolM) {
      return err.At(path + ".center",
                    absl::StrCat("door ", Q(ds.id), " at ", Fmt(ds.center), " is not on a wall shared by rooms ",
                                 Q(ra.id), " and ", Q(rb.id), " (", best_d, " m from their shared wall ",
                                 Fmt(best->a), "-", Fmt(best->b), ")"));
    }
    const double len = Norm(best->b - best->a);
    const Vec2 u = (1.0 / len) * (best->b - best->a);
    const double t = std::clamp(Dot(ds.center - best->a, u), 0.0, len);
    const double half = 0.5 * ds.width_m;
    if (ds.width_m > len + 1e-6) {
      return err.At(path + ".width",
                    absl::StrCat("door ", Q(ds.id), " is ", ds.width_m, " m wide, wider than the wall ", Fmt(best->a),
                                 "-", Fmt(best->b), " (", len, " m) that rooms ", Q(ra.id), " and ", Q(rb.id),
                                 " share"));
    }
    if (t - half < -1e-6 || t + half > len + 1e-6) {
      return err.At(path + ".center",
                    absl::StrCat("door ", Q(ds.id), " (", ds.width_m, " m wide) at ", Fmt(ds.center),
                                 " runs past the end of the wall ", Fmt(best->a), "-", Fmt(best->b), " that rooms ",
                                 Q(ra.id), " and ", Q(rb.id), " share"));
    }
    door.center = best->a + t * u;
    door.width_m = ds.width_m;
    door.jamb_a = door.center - half * u;
    door.jamb_b = door.center + half * u;
    for (size_t m = 0; m < w.doors_.size(); ++m) {
      const Door& o = w.doors_[m];
      if (std::fabs(Cross(u, o.jamb_a - door.jamb_a)) > kCollinearTolM ||
          std::fabs(Cross(u, o.jamb_b - door.jamb_a)) > kCollinearTolM) {
        continue;
      }
      const double ta = Dot(u, o.jamb_a - door.jamb_a), tb = Dot(u, o.jamb_b - door.jamb_a);
      if (std::fmin(ta, tb) < ds.width_m - 1e-6 && std::fmax(ta, tb) > 1e-6) {
        return err.At(path + ".center", absl::StrCat("door ", Q(ds.id), " overlaps door ", Q(o.id), " (",
                                                     Indexed("doors", m), " at ", err.Where(Indexed("doors", m)),
                                                     ")"));
      }
    }
    w.rooms_[static_cast<size_t>(door.rooms[0])].doors.push_back(static_cast<int>(k));
    w.rooms_[static_cast<size_t>(door.rooms[1])].doors.push_back(static_cast<int>(k));
    w.door_ids_[ds.id] = static_cast<int>(k);
    w.doors_.push_back(std::move(door));
  }

  // ---- Furniture.
  for (size_t k = 0; k < spec.furniture.size(); ++k) {
    const FurnitureSpec& fs = spec.furniture[k];
    const std::string path = Indexed("furniture", k);
    AVS_RETURN_IF_ERROR(claim(fs.id, path));
    Furniture f;
    f.id = fs.id;
    f.type = fs.type;
    f.room = w.FindRoom(fs.room);
    if (f.room < 0) return err.At(path + ".room", absl::StrCat("furniture ", Q(fs.id), ": unknown room ", Q(fs.room)));
    for (double s : fs.size_m) {
      if (!(s > 0 && s <= kMaxCoordM)) return err.At(path + ".size", "sizes must be positive");
    }
    if (!Sane(fs.center)) return err.At(path + ".center", kSaneMessage);
    if (!std::isfinite(fs.yaw_rad)) return err.At(path + ".yaw", "yaw must be finite");
    f.X_map_furniture = {fs.center, WrapAngle(fs.yaw_rad)};
    f.size_m = fs.size_m;
    const double outside =
        OutsideArea(OrientedRectangle(f.X_map_furniture, f.size_m[0], f.size_m[1]),
                    room_triangles[static_cast<size_t>(f.room)]);
    if (outside > kOutsideTolM2) {
      return err.At(path + ".center",
                    absl::StrCat("furniture ", Q(fs.id), " (", f.size_m[0], " x ", f.size_m[1], " m at ",
                                 Fmt(fs.center), ") sticks out of its room ", Q(fs.room), " by ", outside, " m^2"));
    }
    for (SupportSurface& s : FurnitureSupportSurfaces(f, static_cast<int>(k))) w.support_surfaces_.push_back(s);
    w.furniture_ids_[fs.id] = static_cast<int>(k);
    w.furniture_.push_back(std::move(f));
  }

  // ---- Objects.
  for (size_t k = 0; k < spec.objects.size(); ++k) {
    const ObjectSpec& os = spec.objects[k];
    const std::string path = Indexed("objects", k);
    AVS_RETURN_IF_ERROR(claim(os.id, path));
    if (os.on.has_value() == os.position.has_value()) {
      return err.At(path, absl::StrCat("object ", Q(os.id), " needs either 'on' (a furniture id, with 'offset' and "
                                       "optionally 'level') or 'position', not ",
                                       os.on ? "both" : "neither"));
    }
    if (!std::isfinite(os.yaw_rad)) return err.At(path + ".yaw", "yaw must be finite");
    if (!Sane(os.offset)) return err.At(path + ".offset", kSaneMessage);
    if (os.position && !(Sane((*os.position)[0]) && Sane((*os.position)[1]) && Sane((*os.position)[2]))) {
      return err.At(path + ".position", kSaneMessage);
    }
    Object o;
    o.id = os.id;
    o.label = os.label;
    o.size_m = Info(os.label).size_m;
    if (os.on) {
      o.furniture = w.FindFurniture(*os.on);
      if (o.furniture < 0) return err.At(path + ".on", absl::StrCat("object ", Q(os.id), " is on missing furniture ", Q(*os.on)));
      const Furniture& f = w.furniture_[static_cast<size_t>(o.furniture)];
      const std::vector<SupportSurface> surfaces = FurnitureSupportSurfaces(f, o.furniture);
      if (surfaces.empty()) {
        return err.At(path + ".on", absl::StrCat("object ", Q(os.id), ": furniture ", Q(f.id), " (a ", std::string(Name(f.type)),
                                                 ") has no support surface"));
      }
      const int n = static_cast<int>(surfaces.size());
      o.level = os.level.value_or(n - 1);
      if (o.level < 0 || o.level >= n) {
        return err.At(path + ".level", absl::StrCat("object ", Q(os.id), ": furniture ", Q(f.id), " has support levels 0..",
                                                    n - 1, ", got ", o.level));
      }
      const SupportSurface& s = surfaces[static_cast<size_t>(o.level)];
      const Pose2 X_furniture_object{os.offset, WrapAngle(os.yaw_rad)};
      if (!FitsOnSurface(X_furniture_object, o.size_m[0], o.size_m[1], s)) {
        return err.At(path + ".offset",
                      absl::StrCat("object ", Q(os.id), " (", std::string(Name(os.label)), ", ", o.size_m[0], " x ", o.size_m[1],
                                   " m) at offset ", Fmt(os.offset), " does not fit on ", DescribeLevel(surfaces, o.level),
                                   " of ", Q(f.id), " (usable ", s.size_x_m, " x ", s.size_y_m, " m)"));
      }
      if (o.size_m[2] > s.clearance_m + 1e-9) {
        return err.At(path + ".level", absl::StrCat("object ", Q(os.id), " (", o.size_m[2], " m tall) does not fit under ",
                                                    "the ", s.clearance_m, " m clearance of shelf level ", o.level,
                                                    " of ", Q(f.id)));
      }
      o.X_map_object = f.X_map_furniture * X_furniture_object;
      o.z_m = s.z_m;
      o.room = f.room;
    } else {
      const auto& p = *os.position;
      o.X_map_object = {{p[0], p[1]}, WrapAngle(os.yaw_rad)};
      o.z_m = p[2];
      if (o.z_m < 0) return err.At(path + ".position", "the height of an object's bottom must not be negative");
      o.room = w.RoomAt(o.X_map_object.p);
      if (o.room < 0) {
        return err.At(path + ".position", absl::StrCat("object ", Q(os.id), " at ", Fmt(o.X_map_object.p),
                                                       " is outside every room"));
      }
      const double outside = OutsideArea(OrientedRectangle(o.X_map_object, o.size_m[0], o.size_m[1]),
                                         room_triangles[static_cast<size_t>(o.room)]);
      if (outside > kOutsideTolM2) {
        return err.At(path + ".position",
                      absl::StrCat("object ", Q(os.id), " (", std::string(Name(os.label)), ", ", o.size_m[0], " x ", o.size_m[1],
                                   " m) sticks out of room ", Q(w.rooms_[static_cast<size_t>(o.room)].id), " by ",
                                   outside, " m^2"));
      }
    }
    // Objects must not overlap furniture or each other (objects on furniture only
    // with others on the same surface).
    const std::vector<Triangle> footprint = Triangulate(OrientedRectangle(o.X_map_object, o.size_m[0], o.size_m[1]));
    auto overlaps = [&](const Pose2& X, double sx, double sy, double z0, double z1) {
      if (z0 >= o.z_m + o.size_m[2] || z1 <= o.z_m) return false;
      return IntersectionArea(footprint, Triangulate(OrientedRectangle(X, sx, sy))) > kOutsideTolM2;
    };
    if (o.furniture < 0) {
      for (const Furniture& f : w.furniture_) {
        if (f.room != o.room) continue;
        for (const Solid& s : FurnitureSolids(f)) {
          if (overlaps(s.X_map_solid, s.size_x_m, s.size_y_m, s.z_min_m, s.z_max_m)) {
            return err.At(path + ".position", absl::StrCat("object ", Q(os.id), " overlaps furniture ", Q(f.id)));
          }
        }
      }
    }
    for (const Object& other : w.objects_) {
      if (other.furniture != o.furniture || other.level != o.level) continue;
      if (overlaps(other.X_map_object, other.size_m[0], other.size_m[1], other.z_m, other.z_m + other.size_m[2])) {
        return err.At(path + (o.furniture < 0 ? ".position" : ".offset"),
                      absl::StrCat("object ", Q(os.id), " overlaps object ", Q(other.id)));
      }
    }
    w.object_ids_[os.id] = static_cast<int>(k);
    w.objects_.push_back(std::move(o));
  }

  // ---- Walls: every room edge minus door openings; shared stretches once.
  for (size_t i = 0; i < w.rooms_.size(); ++i) {
    const Polygon& poly = w.rooms_[i].polygon;
    for (size_t e = 0; e < poly.size(); ++e) {
      const Vec2 a = poly[e], b = poly[(e + 1) % poly.size()];
      const double len = Norm(b - a);
      const Vec2 u = (1.0 / len) * (b - a);
      struct Span {
        double lo, hi;
        int room;  // -1 for a door opening
      };
      std::vector<Span> spans;
      std::vector<double> cuts = {0.0, len};
      auto collinear_span = [&](Vec2 c, Vec2 d, int room) {
        if (std::fabs(Cross(u, c - a)) > kCollinearTolM || std::fabs(Cross(u, d - a)) > kCollinearTolM) return;
        const double tc = Dot(u, c - a), td = Dot(u, d - a);
        const double lo = std::fmax(0.0, std::fmin(tc, td)), hi = std::fmin(len, std::fmax(tc, td));
        if (hi - lo <= kCollinearTolM) return;
        spans.push_back({lo, hi, room});
        cuts.push_back(lo);
        cuts.push_back(hi);
      };
      Box2 edge_box;
      edge_box.Extend(a - Vec2{kCollinearTolM, kCollinearTolM});
      edge_box.Extend(b + Vec2{kCollinearTolM, kCollinearTolM});
      edge_box.Extend(a + Vec2{kCollinearTolM, kCollinearTolM});
      edge_box.Extend(b - Vec2{kCollinearTolM, kCollinearTolM});
      for (size_t j = 0; j < w.rooms_.size(); ++j) {
        if (j == i || !w.rooms_[j].bounds.Overlaps(edge_box)) continue;
        const Polygon& q = w.rooms_[j].polygon;
        for (size_t f = 0; f < q.size(); ++f) collinear_span(q[f], q[(f + 1) % q.size()], static_cast<int>(j));
      }
      for (const Door& d : w.doors_) collinear_span(d.jamb_a, d.jamb_b, -1);
      std::sort(cuts.begin(), cuts.end());
      for (size_t c = 0; c + 1 < cuts.size(); ++c) {
        const double t0 = cuts[c], t1 = cuts[c + 1];
        if (t1 - t0 < 1e-6) continue;
        const double mid = 0.5 * (t0 + t1);
        bool door = false, owned_elsewhere = false;
        int other = -1;
        for (const Span& s : spans) {
          if (mid <= s.lo || mid >= s.hi) continue;
          if (s.room < 0) door = true;
          else if (s.room < static_cast<int>(i)) owned_elsewhere = true;
          else other = s.room;
        }
        if (door || owned_elsewhere) continue;
        const Wall piece{a + t0 * u, a + t1 * u, {static_cast<int>(i), other}};
        if (!w.walls_.empty()) {
          Wall& last = w.walls_.back();
          if (last.rooms == piece.rooms && Norm(last.b - piece.a) < 1e-9 &&
              std::fabs(Cross(last.b - last.a, piece.b - piece.a)) < 1e-12) {
            last.b = piece.b;
            continue;
          }
        }
        w.walls_.push_back(piece);
      }
    }
  }

  // ---- Solid geometry.
  std::vector<Obstacle> obstacles;
  for (size_t i = 0; i < w.walls_.size(); ++i) {
    obstacles.push_back(Obstacle::Segment(ObstacleKind::kWall, static_cast<int32_t>(i), w.walls_[i].a, w.walls_[i].b,
                                          0.0, spec.wall_height_m));
  }
  for (size_t i = 0; i < w.doors_.size(); ++i) {
    obstacles.push_back(Obstacle::Segment(ObstacleKind::kDoor, static_cast<int32_t>(i), w.doors_[i].jamb_a,
                                          w.doors_[i].jamb_b, 0.0, spec.door_height_m));
  }
  for (size_t i = 0; i < w.furniture_.size(); ++i) {
    for (const Solid& s : FurnitureSolids(w.furniture_[i])) {
      obstacles.push_back(Obstacle::Box(ObstacleKind::kFurniture, static_cast<int32_t>(i), s.X_map_solid, s.size_x_m,
                                        s.size_y_m, s.z_min_m, s.z_max_m));
    }
  }
  for (size_t i = 0; i < w.objects_.size(); ++i) {
    const Object& o = w.objects_[i];
    obstacles.push_back(Obstacle::Box(ObstacleKind::kObject, static_cast<int32_t>(i), o.X_map_object, o.size_m[0],
                                      o.size_m[1], o.z_m, o.z_m + o.size_m[2]));
  }
  w.obstacles_ = ObstacleMap(std::move(obstacles), static_cast<int>(w.doors_.size()));
  for (size_t i = 0; i < w.doors_.size(); ++i) w.obstacles_.SetDoorOpen(static_cast<int>(i), spec.doors[i].open);

  // ---- Robot start.
  const Vec2 start = spec.robot_start.p;
  if (!Sane(start) || !std::isfinite(spec.robot_start.yaw_rad)) return err.At("robot.start", kSaneMessage);
  if (w.RoomAt(start) < 0) return err.At("robot.start", absl::StrCat("robot start ", Fmt(start), " is outside every room"));
  if (auto hit = w.obstacles_.CircleCollision(start, 1e-3, {0.0, spec.wall_height_m})) {
    const Obstacle& o = w.obstacles_.obstacles()[static_cast<size_t>(*hit)];
    std::string what;
    switch (o.kind) {
      case ObstacleKind::kWall: what = "a wall"; break;
      case ObstacleKind::kDoor: what = absl::StrCat("closed door ", Q(w.doors_[static_cast<size_t>(o.source)].id)); break;
      case ObstacleKind::kFurniture: what = absl::StrCat("furniture ", Q(w.furniture_[static_cast<size_t>(o.source)].id)); break;
      case ObstacleKind::kObject: what = absl::StrCat("object ", Q(w.objects_[static_cast<size_t>(o.source)].id)); break;
    }
    return err.At("robot.start", absl::StrCat("robot start ", Fmt(start), " is inside ", what));
  }
  spec.robot_start.yaw_rad = WrapAngle(spec.robot_start.yaw_rad);
  w.spec_ = std::move(spec);
  return w;
}

absl::StatusOr<World> WithObjects(const World& world, std::vector<ObjectSpec> objects) {
  WorldSpec spec = world.spec();
  for (ObjectSpec& o : objects) spec.objects.push_back(std::move(o));
  AVS_ASSIGN_OR_RETURN(World out, BuildWorld(std::move(spec)));
  for (size_t d = 0; d < world.doors().size(); ++d) out.SetDoorOpen(static_cast<int>(d), world.door_open(static_cast<int>(d)));
  return out;
}

std::function<bool(const Room&)> PaperTargetRooms(ObjectLabel target) {
  switch (target) {
    case ObjectLabel::kCerealBox:
      return [](const Room& r) { return r.category == RoomCategory::kKitchen; };
    case ObjectLabel::kStapler:
      return [](const Room& r) { return r.category == RoomCategory::kOffice || r.category == RoomCategory::kMeetingRoom; };
    default:
      return [](const Room& r) { return r.category != RoomCategory::kCorridor; };
  }
}

absl::StatusOr<ObjectSpec> SampleObjectPlacement(const World& world, ObjectLabel label, std::string id,
                                                 const std::function<bool(const Room&)>& room_filter,
                                                 std::mt19937_64& rng, int max_attempts) {
  const std::array<double, 3> size = Info(label).size_m;
  std::vector<const SupportSurface*> candidates;
  std::vector<double> weights;
  for (const SupportSurface& s : world.support_surfaces()) {
    const Furniture& f = world.furniture()[static_cast<size_t>(s.furniture)];
    if (s.clearance_m < size[2] || !room_filter(world.rooms()[static_cast<size_t>(f.room)])) continue;
    candidates.push_back(&s);
    weights.push_back(s.size_x_m * s.size_y_m);
  }
  if (candidates.empty()) {
    return absl::NotFoundError(absl::StrCat("world '", world.name(), "' has no support surface for a ",
                                            std::string(Name(label)), " in the accepted rooms"));
  }
  std::discrete_distribution<size_t> pick(weights.begin(), weights.end());
  std::uniform_real_distribution<double> unit(-0.5, 0.5);
  for (int attempt = 0; attempt < max_attempts; ++attempt) {
    const SupportSurface& s = *candidates[pick(rng)];
    const double yaw = 2.0 * std::numbers::pi * unit(rng);
    const Vec2 offset{s.size_x_m * unit(rng), s.size_y_m * unit(rng)};
    const Pose2 X_surface_object{offset, yaw};
    if (!FitsOnSurface(X_surface_object, size[0], size[1], s)) continue;
    const Polygon footprint = OrientedRectangle(s.X_map_surface * X_surface_object, size[0], size[1]);
    const std::vector<Triangle> tris = Triangulate(footprint);
    bool clear = true;
    for (const Object& o : world.objects()) {
      if (o.furniture != s.furniture || o.level != s.level) continue;
      if (IntersectionArea(tris, Triangulate(OrientedRectangle(o.X_map_object, o.size_m[0], o.size_m[1]))) > 1e-6) {
        clear = false;
        break;
      }
    }
    if (!clear) continue;
    ObjectSpec spec;
    spec.id = std::move(id);
    spec.label = label;
    spec.on = world.furniture()[static_cast<size_t>(s.furniture)].id;
    spec.level = s.level;
    spec.offset = offset;
    spec.yaw_rad = yaw;
    return spec;
  }
  return absl::NotFoundError(absl::StrCat("no free place for a ", std::string(Name(label)), " found in ",
                                          max_attempts, " attempts"));
}

}  // namespace avs::sim
