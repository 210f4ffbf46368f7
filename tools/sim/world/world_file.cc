#include "tools/sim/world/world_file.h"

#include <fstream>
#include <initializer_list>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "onboard/common/config.h"
#include "onboard/common/status_macros.h"

namespace avs::sim {
namespace {

using common::ConfigReader;
using common::Range;

// Records where the mapping `r` and each of `keys` were written.
void Record(const ConfigReader& r, std::initializer_list<const char*> keys, WorldSourceMap* source) {
  const std::string& base = r.path();
  source->where[base.empty() ? "(top level)" : base] = r.Where("");
  for (const char* key : keys) {
    source->where[base.empty() ? std::string(key) : absl::StrCat(base, ".", key)] = r.Where(key);
  }
}

Polygon ToPolygon(const std::vector<std::array<double, 2>>& points) {
  Polygon poly;
  poly.reserve(points.size());
  for (const auto& p : points) poly.push_back({p[0], p[1]});
  return poly;
}

}  // namespace

absl::StatusOr<std::pair<WorldSpec, WorldSourceMap>> ParseWorldSpec(std::string_view yaml_text,
                                                                     std::string file_name) {
  AVS_ASSIGN_OR_RETURN(common::ConfigDocument doc, common::ParseConfigString(yaml_text, file_name));
  WorldSpec spec;
  WorldSourceMap source;
  source.fallback = file_name;
  ConfigReader root(doc);
  root.Required("name", &spec.name)
      .Optional("wall_height_m", &spec.wall_height_m, Range{0.5, 10.0})
      .Optional("door_height_m", &spec.door_height_m, Range{0.5, 10.0});
  Record(root, {"name", "wall_height_m", "door_height_m", "rooms", "doors", "furniture", "objects"}, &source);

  root.List("rooms", true, [&](ConfigReader& r, size_t) {
    RoomSpec room;
    std::vector<std::array<double, 2>> polygon;
    r.Required("id", &room.id)
        .Enum("category", &room.category, RoomCategoryChoices(), true)
        .Required("polygon", &polygon);
    r.Section("appearance", false, [&](ConfigReader& a) {
      std::array<int, 3> rgb{};
      if (a.Has("wall_rgb")) {
        a.Required("wall_rgb", &rgb);
        room.wall_rgb = rgb;
      }
      if (a.Has("floor_rgb")) {
        a.Required("floor_rgb", &rgb);
        room.floor_rgb = rgb;
      }
      if (a.Has("floor_pattern")) {
        FloorPattern pattern{};
        a.Enum("floor_pattern", &pattern, FloorPatternChoices(), true);
        room.floor_pattern = pattern;
      }
      Record(a, {"wall_rgb", "floor_rgb", "floor_pattern"}, &source);
    });
    room.polygon = ToPolygon(polygon);
    Record(r, {"id", "category", "polygon", "appearance"}, &source);
    spec.rooms.push_back(std::move(room));
  });

  root.List("doors", false, [&](ConfigReader& r, size_t) {
    DoorSpec door;
    std::array<double, 2> center{};
    r.Required("id", &door.id)
        .Required("rooms", &door.rooms)
        .Required("center", &center)
        .Required("width", &door.width_m, Range{0.3, 5.0})
        .Optional("open", &door.open);
    door.center = {center[0], center[1]};
    Record(r, {"id", "rooms", "center", "width", "open"}, &source);
    spec.doors.push_back(std::move(door));
  });

  root.List("furniture", false, [&](ConfigReader& r, size_t) {
    FurnitureSpec f;
    std::array<double, 2> center{};
    r.Required("id", &f.id)
        .Required("room", &f.room)
        .Enum("type", &f.type, FurnitureTypeChoices(), true)
        .Required("center", &center)
        .Required("size", &f.size_m)
        .Optional("yaw", &f.yaw_rad, Range{-10.0, 10.0});
    f.center = {center[0], center[1]};
    Record(r, {"id", "room", "type", "center", "size", "yaw"}, &source);
    spec.furniture.push_back(std::move(f));
  });

  root.List("objects", false, [&](ConfigReader& r, size_t) {
    ObjectSpec o;
    r.Required("id", &o.id).Enum("label", &o.label, ObjectLabelChoices(), true).Optional("yaw", &o.yaw_rad, Range{-10.0, 10.0});
    if (r.Has("on")) {
      std::string on;
      std::array<double, 2> offset{};
      r.Required("on", &on).Optional("offset", &offset);
      o.on = on;
      o.offset = {offset[0], offset[1]};
      if (r.Has("level")) {
        int level = 0;
        r.Required("level", &level, Range{0, 100});
        o.level = level;
      }
    } else {
      if (r.Has("offset")) r.Error("offset", "'offset' needs 'on' (the furniture the object stands on)");
      if (r.Has("level")) r.Error("level", "'level' needs 'on' (the furniture the object stands on)");
    }
    if (r.Has("position")) {
      std::vector<double> position;
      r.Required("position", &position);
      if (r.ok() && position.size() != 2 && position.size() != 3) {
        r.Error("position", "expected [x, y] or [x, y, z_bottom]");
      } else if (r.ok()) {
        o.position = std::array<double, 3>{position[0], position[1], position.size() == 3 ? position[2] : 0.0};
      }
    }
    Record(r, {"id", "label", "on", "offset", "level", "position", "yaw"}, &source);
    spec.objects.push_back(std::move(o));
  });

  root.Section("robot", true, [&](ConfigReader& r) {
    std::array<double, 3> start{};
    r.Required("start", &start);
    spec.robot_start = {{start[0], start[1]}, start[2]};
    Record(r, {"start"}, &source);
  });

  AVS_RETURN_IF_ERROR(root.Finish());
  return std::pair{std::move(spec), std::move(source)};
}

absl::StatusOr<World> ParseWorld(std::string_view yaml_text, std::string file_name) {
  AVS_ASSIGN_OR_RETURN(auto parsed, ParseWorldSpec(yaml_text, std::move(file_name)));
  return BuildWorld(std::move(parsed.first), parsed.second);
}

absl::StatusOr<World> LoadWorld(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open world file"));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return absl::DataLossError(absl::StrCat(path, ": read error"));
  return ParseWorld(text.str(), path);
}

}  // namespace avs::sim
