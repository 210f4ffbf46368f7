#include "tools/sim/worldgen/world_yaml.h"

#include <cctype>
#include <charconv>
#include <cstdio>
#include <sstream>

#include "absl/strings/ascii.h"

namespace avs::sim::worldgen {
namespace {

bool PlainSafe(const std::string& s) {
  if (s.empty()) return false;
  const unsigned char first = static_cast<unsigned char>(s[0]);
  if (!std::isalnum(first) && first != '_') return false;
  for (unsigned char c : s) {
    if (!std::isalnum(c) && c != '_' && c != '-' && c != '.' && c != '/') return false;
  }
  // Words YAML may read as null or a boolean.
  const std::string lower = absl::AsciiStrToLower(s);
  for (const char* word : {"null", "true", "false", "yes", "no", "on", "off", "y", "n"}) {
    if (lower == word) return false;
  }
  return true;
}

std::string Str(const std::string& s) {
  if (PlainSafe(s)) return s;
  std::string out = "\"";
  for (char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string Point(Vec2 p) { return "[" + FormatNumber(p.x) + ", " + FormatNumber(p.y) + "]"; }

template <typename T, size_t N>
std::string List(const std::array<T, N>& values) {
  std::string out = "[";
  for (size_t i = 0; i < N; ++i) {
    if (i > 0) out += ", ";
    if constexpr (std::is_floating_point_v<T>) {
      out += FormatNumber(values[i]);
    } else {
      out += std::to_string(values[i]);
    }
  }
  return out + "]";
}

void WriteRoom(const RoomSpec& r, std::ostringstream& out) {
  out << "  - {id: " << Str(r.id) << ", category: " << Name(r.category) << ", polygon: [";
  for (size_t i = 0; i < r.polygon.size(); ++i) out << (i > 0 ? ", " : "") << Point(r.polygon[i]);
  out << "]";
  if (r.wall_rgb || r.floor_rgb || r.floor_pattern) {
    out << ", appearance: {";
    const char* sep = "";
    if (r.wall_rgb) out << sep << "wall_rgb: " << List(*r.wall_rgb), sep = ", ";
    if (r.floor_rgb) out << sep << "floor_rgb: " << List(*r.floor_rgb), sep = ", ";
    if (r.floor_pattern) out << sep << "floor_pattern: " << Name(*r.floor_pattern);
    out << "}";
  }
  out << "}\n";
}

void WriteObject(const ObjectSpec& o, std::ostringstream& out) {
  out << "  - {id: " << Str(o.id) << ", label: " << Name(o.label);
  if (o.on) {
    out << ", on: " << Str(*o.on);
    if (o.level) out << ", level: " << *o.level;
    out << ", offset: " << Point(o.offset);
  }
  if (o.position) {
    const auto& p = *o.position;
    out << ", position: [" << FormatNumber(p[0]) << ", " << FormatNumber(p[1]);
    if (p[2] != 0.0) out << ", " << FormatNumber(p[2]);
    out << "]";
  }
  if (o.yaw_rad != 0.0) out << ", yaw: " << FormatNumber(o.yaw_rad);
  out << "}\n";
}

}  // namespace

std::string FormatNumber(double v) {
  if (v == 0.0) return "0";  // also -0
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, result.ptr);
}

std::string WorldSpecToYaml(const WorldSpec& spec, std::string_view header_comment) {
  std::ostringstream out;
  if (!header_comment.empty()) {
    std::istringstream lines{std::string(header_comment)};
    for (std::string line; std::getline(lines, line);) {
      for (char& c : line) {
        if (static_cast<unsigned char>(c) < 0x20) c = ' ';  // a '\r' would end the comment
      }
      out << (line.empty() ? "#" : "# " + line) << "\n";
    }
  }
  out << "name: " << Str(spec.name) << "\n";
  out << "wall_height_m: " << FormatNumber(spec.wall_height_m) << "\n";
  out << "door_height_m: " << FormatNumber(spec.door_height_m) << "\n";

  out << "\nrooms:\n";
  for (const RoomSpec& r : spec.rooms) WriteRoom(r, out);

  if (!spec.doors.empty()) {
    out << "\ndoors:\n";
    for (const DoorSpec& d : spec.doors) {
      out << "  - {id: " << Str(d.id) << ", rooms: [" << Str(d.rooms[0]) << ", " << Str(d.rooms[1])
          << "], center: " << Point(d.center) << ", width: " << FormatNumber(d.width_m)
          << ", open: " << (d.open ? "true" : "false") << "}\n";
    }
  }

  if (!spec.furniture.empty()) {
    out << "\nfurniture:  # size: [width, depth, height]; front faces the furniture's -y\n";
    const std::string* room = nullptr;
    for (const FurnitureSpec& f : spec.furniture) {
      if ((room == nullptr || *room != f.room) && PlainSafe(f.room)) out << "  # " << f.room << "\n";
      room = &f.room;
      out << "  - {id: " << Str(f.id) << ", room: " << Str(f.room) << ", type: " << Name(f.type)
          << ", center: " << Point(f.center) << ", size: " << List(f.size_m);
      if (f.yaw_rad != 0.0) out << ", yaw: " << FormatNumber(f.yaw_rad);
      out << "}\n";
    }
  }

  if (!spec.objects.empty()) {
    out << "\nobjects:  # landmarks and distractors; never search targets\n";
    for (const ObjectSpec& o : spec.objects) WriteObject(o, out);
  }

  const Pose2& s = spec.robot_start;
  out << "\nrobot: {start: [" << FormatNumber(s.p.x) << ", " << FormatNumber(s.p.y) << ", "
      << FormatNumber(s.yaw_rad) << "]}\n";
  return out.str();
}

}  // namespace avs::sim::worldgen
