#include "offboard/world_model/known_map.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <system_error>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "offboard/mapping/map_io.h"
#include "offboard/world_model/depth_map.h"
#include "offboard/world_model/map_export.h"
#include "offboard/world_model/octree_io.h"
#include "onboard/common/config.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::world_model {
namespace {

namespace fs = std::filesystem;
using mapping::CellBox;
using mapping::CellIndex;
using mapping::OccupancyGrid;
using mapping::Vec2;

constexpr char kFormat[] = "avs_known_map";
constexpr char kGridMagic[8] = {'A', 'V', 'S', 'G', 'R', 'I', 'D', '\n'};
constexpr uint32_t kGridVersion = 1;
constexpr size_t kGridHeaderBytes = 64;
constexpr size_t kHitRecordBytes = 12;
constexpr uint32_t kMaxGridSide = 65536;
constexpr uintmax_t kMaxFileBytes = uintmax_t{1} << 30;

// The shortest decimal that reads back as the same double.
std::string Num(double v) {
  std::array<char, 32> buf{};
  const auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return ec == std::errc() ? std::string(buf.data(), end) : absl::StrFormat("%.17g", v);
}

uint64_t Fnv1a(std::string_view bytes) {
  uint64_t h = 14695981039346656037ull;
  for (char c : bytes) {
    h ^= static_cast<uint8_t>(c);
    h *= 1099511628211ull;
  }
  return h;
}

class ByteWriter {
 public:
  void U32(uint32_t v) {
    for (int i = 0; i < 4; ++i) out_.push_back(static_cast<char>(v >> (8 * i) & 0xff));
  }
  void U64(uint64_t v) {
    for (int i = 0; i < 8; ++i) out_.push_back(static_cast<char>(v >> (8 * i) & 0xff));
  }
  void I32(int32_t v) { U32(static_cast<uint32_t>(v)); }
  void F32(float v) { U32(std::bit_cast<uint32_t>(v)); }
  void F64(double v) { U64(std::bit_cast<uint64_t>(v)); }
  void U8(uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void Raw(const char* p, size_t n) { out_.append(p, n); }
  std::string& str() { return out_; }

 private:
  std::string out_;
};

// Reads little-endian fields from a buffer whose size was checked beforehand.
class ByteReader {
 public:
  ByteReader(std::string_view bytes, size_t pos) : bytes_(bytes), pos_(pos) {}
  uint32_t U32() {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= uint32_t{static_cast<uint8_t>(bytes_[pos_ + i])} << (8 * i);
    pos_ += 4;
    return v;
  }
  uint64_t U64() {
    const uint64_t lo = U32();
    return lo | uint64_t{U32()} << 32;
  }
  int32_t I32() { return static_cast<int32_t>(U32()); }
  float F32() { return std::bit_cast<float>(U32()); }
  double F64() { return std::bit_cast<double>(U64()); }
  uint8_t U8() { return static_cast<uint8_t>(bytes_[pos_++]); }
  size_t pos() const { return pos_; }

 private:
  std::string_view bytes_;
  size_t pos_;
};

// The bounding box of the observed cells (empty if none).
CellBox ObservedBox(const OccupancyGrid& grid) {
  const CellBox& b = grid.bounds();
  CellBox box{{b.max.x, b.max.y}, {b.min.x, b.min.y}};
  const std::vector<uint8_t>& observed = grid.observed();
  for (int y = b.min.y; y < b.max.y; ++y) {
    for (int x = b.min.x; x < b.max.x; ++x) {
      if (!observed[grid.Index({x, y})]) continue;
      box.min = {std::min(box.min.x, x), std::min(box.min.y, y)};
      box.max = {std::max(box.max.x, x + 1), std::max(box.max.y, y + 1)};
    }
  }
  return box;
}

absl::StatusOr<std::string> ReadFileBytes(const fs::path& path, const std::string& where) {
  std::error_code ec;
  const uintmax_t size = fs::file_size(path, ec);
  // "where: ... 'path'" for a file a manifest entry names, "path: ..." for the manifest.
  const std::string prefix = where.empty() ? path.string() : where;
  const std::string what = where.empty() ? "file" : absl::StrCat("'", path.string(), "'");
  if (ec) return absl::NotFoundError(absl::StrCat(prefix, ": cannot open ", what, " (", ec.message(), ")"));
  if (size > kMaxFileBytes) {
    return absl::InvalidArgumentError(
        absl::StrCat(prefix, ": ", what, " has ", size, " bytes, more than the limit of ", kMaxFileBytes));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(prefix, ": cannot open ", what));
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) return absl::DataLossError(absl::StrCat(path.string(), ": read error"));
  return std::move(s).str();
}

// OK if both grids give every cell the same state (by cell centre); else what differs.
absl::Status CompareStates(const OccupancyGrid& exact, const OccupancyGrid& image) {
  if (exact.resolution_m() != image.resolution_m()) {
    return absl::InvalidArgumentError(
        absl::StrCat("resolutions ", exact.resolution_m(), " m and ", image.resolution_m(), " m"));
  }
  int64_t differ = 0;
  Vec2 first;
  const CellBox& b = image.bounds();
  for (int y = b.min.y; y < b.max.y; ++y) {
    for (int x = b.min.x; x < b.max.x; ++x) {
      const Vec2 p = image.CellCenter({x, y});
      if (image.State({x, y}) != exact.State(exact.CellAt(p)) && differ++ == 0) first = p;
    }
  }
  const OccupancyGrid::Counts a = exact.CountStates(), c = image.CountStates();
  if (differ > 0) return absl::InvalidArgumentError(absl::StrFormat("%d cells differ, the first at (%g, %g)", differ, first.x, first.y));
  if (a.free != c.free || a.occupied != c.occupied) {
    return absl::InvalidArgumentError(absl::StrFormat("%d free and %d occupied cells against %d and %d", a.free,
                                                      a.occupied, c.free, c.occupied));
  }
  return absl::OkStatus();
}

// A YAML double-quoted scalar for a file name (which holds no control characters).
std::string Quoted(const std::string& name) {
  std::string out = "\"";
  for (char c : name) {
    if (c == '"' || c == '\\') out.push_back('\\');
    out.push_back(c);
  }
  return out + "\"";
}

std::string Pair(Vec2 p) { return absl::StrCat("[", Num(p.x), ", ", Num(p.y), "]"); }

}  // namespace

// ---- grid.logodds -------------------------------------------------------------------

absl::StatusOr<std::string> EncodeGridLogOdds(const OccupancyGrid& grid) {
  const CellBox box = ObservedBox(grid);
  if (box.empty()) return absl::FailedPreconditionError("the occupancy grid has no observed cell: nothing to save");
  std::vector<std::pair<uint32_t, Vec2>> hits;  // cell index in the box, offset in cells
  const double inv_res = 1.0 / grid.resolution_m();
  for (int y = box.min.y; y < box.max.y; ++y) {
    for (int x = box.min.x; x < box.max.x; ++x) {
      const CellIndex c{x, y};
      if (!grid.Observed(c)) continue;
      const Vec2 d = grid.HitMean(c) - grid.CellCenter(c);
      if (d.x == 0.0 && d.y == 0.0) continue;
      hits.push_back({static_cast<uint32_t>((y - box.min.y) * box.width() + (x - box.min.x)),
                      {d.x * inv_res, d.y * inv_res}});
    }
  }
  ByteWriter w;
  w.Raw(kGridMagic, sizeof(kGridMagic));
  w.U32(kGridVersion);
  w.U32(0);
  w.F64(grid.resolution_m());
  w.F64(grid.lattice_origin_m().x);
  w.F64(grid.lattice_origin_m().y);
  w.I32(box.min.x);
  w.I32(box.min.y);
  w.U32(static_cast<uint32_t>(box.width()));
  w.U32(static_cast<uint32_t>(box.height()));
  w.U64(hits.size());
  for (int y = box.min.y; y < box.max.y; ++y) {
    for (int x = box.min.x; x < box.max.x; ++x) w.F32(grid.Observed({x, y}) ? grid.LogOdds({x, y}) : 0.0f);
  }
  for (int y = box.min.y; y < box.max.y; ++y) {
    for (int x = box.min.x; x < box.max.x; ++x) w.U8(grid.Observed({x, y}) ? 1 : 0);
  }
  for (const auto& [index, offset] : hits) {
    w.U32(index);
    w.F32(static_cast<float>(offset.x));
    w.F32(static_cast<float>(offset.y));
  }
  w.U64(Fnv1a(w.str()));
  return std::move(w.str());
}

absl::StatusOr<OccupancyGrid> DecodeGridLogOdds(std::string_view bytes, const std::string& name,
                                                const mapping::GridOptions& options) {
  auto bad = [&](size_t at, const std::string& what) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": byte ", at, ": ", what));
  };
  if (bytes.size() < sizeof(kGridMagic) || bytes.substr(0, sizeof(kGridMagic)) != std::string_view(kGridMagic, 8)) {
    return bad(0, "not an AVS log-odds grid (no 'AVSGRID' magic)");
  }
  if (bytes.size() < kGridHeaderBytes + 8) {
    return bad(bytes.size(), absl::StrFormat("truncated: the header needs %d bytes", kGridHeaderBytes + 8));
  }
  ByteReader r(bytes, sizeof(kGridMagic));
  const uint32_t version = r.U32();
  if (version != kGridVersion) {
    return bad(8, absl::StrFormat("version: file format version %d, this program reads version %d", version,
                                  kGridVersion));
  }
  const uint32_t flags = r.U32();
  if (flags != 0) return bad(12, absl::StrFormat("flags: expected 0, got %d", flags));
  const double resolution_m = r.F64();
  const Vec2 origin{r.F64(), r.F64()};
  const CellIndex min{r.I32(), r.I32()};
  const uint32_t width = r.U32(), height = r.U32();
  const uint64_t hits = r.U64();
  if (width < 1 || height < 1 || width > kMaxGridSide || height > kMaxGridSide) {
    return bad(48, absl::StrFormat("size: %d x %d cells: expected 1 to %d per side", width, height, kMaxGridSide));
  }
  const uint64_t cells = uint64_t{width} * height;
  if (hits > cells) return bad(56, absl::StrFormat("hit means: %d for %d cells", hits, cells));
  const uint64_t expected = kGridHeaderBytes + cells * 5 + hits * kHitRecordBytes + 8;
  if (bytes.size() != expected) {
    return bad(std::min<uint64_t>(bytes.size(), expected),
               absl::StrFormat("%s: %d x %d cells with %d hit means need %d bytes, the file has %d",
                               bytes.size() < expected ? "truncated" : "trailing bytes", width, height, hits, expected,
                               bytes.size()));
  }
  ByteReader checksum(bytes, expected - 8);
  if (checksum.U64() != Fnv1a(bytes.substr(0, expected - 8))) {
    return bad(expected - 8, "checksum mismatch: the file is corrupted");
  }
  if (!std::isfinite(origin.x) || !std::isfinite(origin.y)) return bad(24, "lattice origin: not finite");
  if (static_cast<int64_t>(min.x) + width > INT32_MAX || static_cast<int64_t>(min.y) + height > INT32_MAX) {
    return bad(40, "first cell: the box overflows the cell indices");
  }
  mapping::GridOptions o = options;
  o.resolution_m = resolution_m;
  if (absl::Status s = mapping::ValidateGridOptions(o); !s.ok()) return bad(16, std::string(s.message()));
  absl::StatusOr<OccupancyGrid> grid = OccupancyGrid::Create(o, origin);
  if (!grid.ok()) return bad(24, std::string(grid.status().message()));
  const CellBox box{min, {min.x + static_cast<int>(width), min.y + static_cast<int>(height)}};
  if (absl::Status s = grid->GrowToContain(box); !s.ok()) return bad(40, std::string(s.message()));

  std::vector<float> log_odds(cells);
  for (uint64_t i = 0; i < cells; ++i) {
    log_odds[i] = r.F32();
    if (!std::isfinite(log_odds[i])) return bad(r.pos() - 4, absl::StrFormat("cell %d: log-odds not finite", i));
  }
  std::vector<uint8_t> observed(cells);
  for (uint64_t i = 0; i < cells; ++i) {
    observed[i] = r.U8();
    if (observed[i] > 1) return bad(r.pos() - 1, absl::StrFormat("cell %d: observed flag %d", i, observed[i]));
  }
  auto cell = [&](uint64_t i) { return CellIndex{min.x + static_cast<int>(i % width), min.y + static_cast<int>(i / width)}; };
  // Hit means first: one single-cell ray per cell (origin and return in the cell, so it
  // hits that cell and passes none) sets the mean; the log-odds are set afterwards.
  std::vector<Vec2> hit(1);
  int64_t previous = -1;
  for (uint64_t k = 0; k < hits; ++k) {
    const size_t at = r.pos();
    const uint32_t index = r.U32();
    const float dx = r.F32(), dy = r.F32();
    if (index >= cells || static_cast<int64_t>(index) <= previous) {
      return bad(at, absl::StrFormat("hit mean %d: cell %d out of order or beyond the %d cells", k, index, cells));
    }
    previous = index;
    if (!observed[index]) return bad(at, absl::StrFormat("hit mean %d: cell %d was never observed", k, index));
    if (!(std::abs(dx) <= 0.5f) || !(std::abs(dy) <= 0.5f)) {
      return bad(at, absl::StrFormat("hit mean %d: offset (%g, %g) cells leaves the cell", k, dx, dy));
    }
    const CellIndex c = cell(index);
    const Vec2 center = grid->CellCenter(c);
    Vec2 p = center + Vec2{dx * resolution_m, dy * resolution_m};
    // A mean on the cell's edge (±0.5 cells) must stay in the cell: nudge it inwards.
    for (int i = 0; i < 64 && grid->CellAt(p) != c; ++i) {
      p = {std::nextafter(p.x, center.x), std::nextafter(p.y, center.y)};
    }
    if (grid->CellAt(p) != c) return bad(at, absl::StrFormat("hit mean %d: offset (%g, %g) leaves the cell", k, dx, dy));
    hit[0] = p;
    AVS_RETURN_IF_ERROR(grid->InsertRays(p, hit, {}));
  }
  for (uint64_t i = 0; i < cells; ++i) {
    if (observed[i]) AVS_RETURN_IF_ERROR(grid->SetProbability(cell(i), mapping::Probability(log_odds[i])));
  }
  return std::move(*grid);
}

// ---- places.yaml --------------------------------------------------------------------

std::string PlacesFileText(const place_map::PlaceMap& map) {
  std::string out =
      "# Place map geometry of a known-map archive (offboard/world_model/known_map.h).\n"
      "# Map frame, metres, radians; door probability is p(d). No beliefs, evidence or placeholders;\n"
      "# dead_ends are frontiers the robot stood at and found lead nowhere (no placeholder there again).\n";
  auto list = [&](const char* key, size_t n, const auto& item) {
    if (n == 0) {
      absl::StrAppend(&out, key, ": []\n");
      return;
    }
    absl::StrAppend(&out, key, ":\n");
    for (size_t i = 0; i < n; ++i) absl::StrAppend(&out, "  - {", item(i), "}\n");
  };
  list("places", map.places().size(), [&](size_t i) {
    const place_map::Place& p = map.places()[i];
    return absl::StrCat("id: ", p.id, ", position: ", Pair(p.position));
  });
  list("paths", map.paths().size(), [&](size_t i) {
    const place_map::PlacePath& p = map.paths()[i];
    return absl::StrCat("from: ", p.a, ", to: ", p.b, ", length_m: ", Num(p.length_m));
  });
  list("doors", map.doors().size(), [&](size_t i) {
    const place_map::Door& d = map.doors()[i];
    return absl::StrCat("id: ", d.id, ", center: ", Pair(d.center), ", width_m: ", Num(d.width_m),
                        ", crossing_yaw_rad: ", Num(d.crossing_yaw_rad), ", probability: ", Num(d.probability),
                        ", observations: ", d.observations);
  });
  list("dead_ends", map.dead_ends().size(),
       [&](size_t i) { return absl::StrCat("centroid: ", Pair(map.dead_ends()[i])); });
  list("rooms", map.rooms().size(), [&](size_t i) {
    const place_map::Room& r = map.rooms()[i];
    std::string ids;
    for (int64_t id : r.place_ids) absl::StrAppend(&ids, ids.empty() ? "" : ", ", id);
    return absl::StrCat("id: ", r.id, ", place_ids: [", ids, "]");
  });
  return out;
}

absl::StatusOr<place_map::PlaceMap> ParsePlacesFile(std::string_view text, const std::string& name,
                                                    const place_map::PlaceMapOptions& options,
                                                    const OccupancyGrid* grid) {
  AVS_ASSIGN_OR_RETURN(common::ConfigDocument doc, common::ParseConfigString(text, name));
  common::ConfigReader r(doc);
  // Where the grid has observed cells, in metres.
  std::optional<std::pair<Vec2, Vec2>> extent;
  if (grid != nullptr) {
    const CellBox box = ObservedBox(*grid);
    if (box.empty()) {
      r.Error("", "the occupancy grid has no observed cell, so no place can lie in it");
    } else {
      const Vec2 half{0.5 * grid->resolution_m(), 0.5 * grid->resolution_m()};
      extent = std::pair{grid->CellCenter(box.min) - half, grid->CellCenter({box.max.x - 1, box.max.y - 1}) + half};
    }
  }
  auto inside = [&](common::ConfigReader& item, const char* key, const char* what, Vec2 p) {
    if (!extent) return;
    const auto& [lo, hi] = *extent;
    if (p.x < lo.x || p.x > hi.x || p.y < lo.y || p.y > hi.y) {
      item.Error(key, absl::StrFormat("%s at (%g, %g) lies outside the occupancy grid's observed cells "
                                      "(x %g..%g m, y %g..%g m): the places do not belong to this grid",
                                      what, p.x, p.y, lo.x, hi.x, lo.y, hi.y));
    }
  };
  const common::Range kId{1, 9e15};
  std::vector<place_map::Place> places;
  std::map<int64_t, Vec2> position;
  r.List("places", /*required=*/true, [&](common::ConfigReader& item, size_t) {
    place_map::Place p;
    std::array<double, 2> xy{};
    item.Required("id", &p.id, kId).Required("position", &xy);
    if (!item.ok()) return;
    p.position = {xy[0], xy[1]};
    if (!position.emplace(p.id, p.position).second) return item.Error("id", absl::StrCat("duplicate place id ", p.id));
    inside(item, "position", "the place", p.position);
    places.push_back(p);
  });
  std::vector<place_map::PlacePath> paths;
  std::set<std::pair<int64_t, int64_t>> joined;
  r.List("paths", /*required=*/true, [&](common::ConfigReader& item, size_t) {
    place_map::PlacePath p;
    item.Required("from", &p.a, kId).Required("to", &p.b, kId);
    if (!item.ok()) return;
    for (const auto& [key, id] : {std::pair{"from", p.a}, std::pair{"to", p.b}}) {
      if (!position.count(id)) return item.Error(key, absl::StrCat("no place ", id, " in places"));
    }
    if (p.a == p.b) return item.Error("to", absl::StrCat("a path from place ", p.a, " to itself"));
    p.length_m = mapping::Norm(position[p.a] - position[p.b]);
    item.Optional("length_m", &p.length_m, common::Range{0, 1e6});
    if (p.a > p.b) std::swap(p.a, p.b);
    if (!joined.insert({p.a, p.b}).second) {
      return item.Error("to", absl::StrCat("a second path between places ", p.a, " and ", p.b));
    }
    paths.push_back(p);
  });
  std::vector<place_map::Door> doors;
  std::set<int64_t> door_ids;
  r.List("doors", /*required=*/true, [&](common::ConfigReader& item, size_t) {
    place_map::Door d;
    std::array<double, 2> xy{};
    d.observations = 1;
    item.Required("id", &d.id, kId)
        .Required("center", &xy)
        .Required("width_m", &d.width_m, common::Range{0.01, 5.0})
        .Required("crossing_yaw_rad", &d.crossing_yaw_rad, common::Range{-10.0, 10.0})
        .Required("probability", &d.probability, common::Range{0.0, 1.0})
        .Optional("observations", &d.observations, common::Range{1, 1e9});
    if (!item.ok()) return;
    d.center = {xy[0], xy[1]};
    if (!door_ids.insert(d.id).second) return item.Error("id", absl::StrCat("duplicate door id ", d.id));
    inside(item, "center", "the door", d.center);
    doors.push_back(d);
  });
  std::vector<Vec2> dead_ends;
  r.List("dead_ends", /*required=*/false, [&](common::ConfigReader& item, size_t) {
    std::array<double, 2> xy{};
    item.Required("centroid", &xy);
    if (!item.ok()) return;
    if (!std::isfinite(xy[0]) || !std::isfinite(xy[1])) return item.Error("centroid", "must be finite");
    dead_ends.push_back({xy[0], xy[1]});
    inside(item, "centroid", "the dead end", dead_ends.back());
  });
  struct ListedRoom {
    std::vector<int64_t> place_ids;
    std::string where;
  };
  std::map<int64_t, ListedRoom> listed;
  std::set<int64_t> in_a_room;
  const bool has_rooms = r.Has("rooms");
  r.List("rooms", /*required=*/false, [&](common::ConfigReader& item, size_t i) {
    int64_t id = 0;
    std::vector<int64_t> ids;
    item.Required("id", &id, kId).Required("place_ids", &ids);
    if (!item.ok()) return;
    for (int64_t p : ids) {
      if (!position.count(p)) return item.Error("place_ids", absl::StrCat("no place ", p, " in places"));
      if (!in_a_room.insert(p).second) {
        return item.Error("place_ids", absl::StrCat("place ", p, " is in two rooms"));
      }
    }
    std::sort(ids.begin(), ids.end());
    const std::string where = absl::StrCat(item.Where("place_ids"), ": rooms[", i, "]");
    if (!listed.emplace(id, ListedRoom{std::move(ids), where}).second) {
      return item.Error("id", absl::StrCat("duplicate room id ", id));
    }
  });
  AVS_RETURN_IF_ERROR(r.Finish());
  // The listed rooms lend their ids to the regrouped ones (a room keeps its id
  // through regroupings, so a saved id need not be its smallest place id).
  std::vector<place_map::Room> rooms;
  for (const auto& [id, room] : listed) rooms.push_back({id, room.place_ids});
  absl::StatusOr<place_map::PlaceMap> map = place_map::PlaceMap::Restore(
      options, std::move(places), std::move(paths), std::move(doors), std::move(dead_ends), rooms);
  if (!map.ok()) return absl::InvalidArgumentError(absl::StrCat(name, ": ", map.status().message()));
  if (!has_rooms) return map;
  // The listed rooms must be the grouping of the places by the doors.
  auto ids_text = [](const std::vector<int64_t>& ids) {
    std::string s;
    for (int64_t id : ids) absl::StrAppend(&s, s.empty() ? "" : ", ", id);
    return s;
  };
  const std::string why = absl::StrFormat(
      "rooms are the places joined by paths through no door with p(d) >= %g (door_room_threshold): were the doors "
      "or paths edited, or the threshold changed?",
      options.door_room_threshold);
  for (const place_map::Room& room : map->rooms()) {
    auto it = listed.find(room.id);
    if (it == listed.end() || it->second.place_ids != room.place_ids) {
      const std::string where = it != listed.end() ? it->second.where : r.Where("rooms") + ": rooms";
      return absl::InvalidArgumentError(absl::StrCat(where, ": the places and doors make a room ", room.id,
                                                     " of places {", ids_text(room.place_ids), "}",
                                                     it != listed.end() ? absl::StrCat(", listed as {",
                                                                                       ids_text(it->second.place_ids), "}")
                                                                        : ", not listed",
                                                     "; ", why));
    }
    listed.erase(it);
  }
  if (!listed.empty()) {
    const auto& [id, room] = *listed.begin();
    return absl::InvalidArgumentError(absl::StrCat(room.where, ": room ", id, " of places {", ids_text(room.place_ids),
                                                   "} is not a room of these places and doors; ", why));
  }
  return map;
}

// ---- known_map.yaml -----------------------------------------------------------------

std::string KnownMapManifestText(const KnownMapManifest& m) {
  std::string out = absl::StrCat(
      "# AVS known-map archive (offboard/world_model/known_map.h); file names are relative to this file.\n"
      "format: ",
      kFormat, "\nversion: ", m.version, "\n");
  if (m.saved_stamp_s) absl::StrAppend(&out, "saved_stamp_s: ", Num(*m.saved_stamp_s), "\n");
  if (m.X_map_base_at_save) {
    const mapping::Pose2& X = *m.X_map_base_at_save;
    absl::StrAppend(&out, "robot_pose_at_save: [", Num(X.p.x), ", ", Num(X.p.y), ", ", Num(X.yaw_rad),
                    "]  # x, y, yaw of base_link in the map frame\n");
  }
  absl::StrAppend(&out, "grid:\n  map_server: ", Quoted(m.grid_map_server.name), "\n");
  if (m.grid_log_odds.present()) absl::StrAppend(&out, "  log_odds: ", Quoted(m.grid_log_odds.name), "\n");
  if (m.places.present()) absl::StrAppend(&out, "places: ", Quoted(m.places.name), "\n");
  if (m.octomap_bt.present() || m.octomap_ot.present()) {
    absl::StrAppend(&out, "octomap:\n");
    if (m.octomap_bt.present()) absl::StrAppend(&out, "  bt: ", Quoted(m.octomap_bt.name), "\n");
    if (m.octomap_ot.present()) absl::StrAppend(&out, "  ot: ", Quoted(m.octomap_ot.name), "\n");
  }
  return out;
}

absl::StatusOr<KnownMapManifest> ParseKnownMapManifest(std::string_view text, const std::string& name) {
  AVS_ASSIGN_OR_RETURN(common::ConfigDocument doc, common::ParseConfigString(text, name));
  common::ConfigReader r(doc);
  KnownMapManifest m;
  std::string format;
  r.Required("format", &format);
  if (r.ok() && format != kFormat) {
    r.Error("format", absl::StrCat("expected '", kFormat, "', got '", format, "'"));
  }
  int version = 0;
  r.Required("version", &version);
  // Before anything else: a newer archive may have keys this program does not know.
  if (r.ok() && version != kKnownMapVersion) {
    r.Error("version", absl::StrFormat("archive format version %d; this program reads version %d", version,
                                       kKnownMapVersion));
  }
  if (!r.ok()) return r.Finish();
  m.version = version;
  if (r.Has("saved_stamp_s")) {
    double stamp = 0;
    r.Required("saved_stamp_s", &stamp);
    m.saved_stamp_s = stamp;
  }
  if (r.Has("robot_pose_at_save")) {
    std::array<double, 3> pose{};
    r.Required("robot_pose_at_save", &pose);
    m.X_map_base_at_save = mapping::Pose2{{pose[0], pose[1]}, pose[2]};
  }
  auto file = [](common::ConfigReader& section, const char* key, bool required, KnownMapFileRef* ref) {
    section.Optional(key, &ref->name);
    if (!section.Has(key)) {
      if (required) section.Required(key, &ref->name);  // reports the missing key
      return;
    }
    ref->where = absl::StrCat(section.Where(key), ": ", section.path().empty() ? "" : section.path() + ".", key);
    if (section.ok() && ref->name.empty()) section.Error(key, "must name a file");
    for (char c : ref->name) {
      if (section.ok() && (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)) {
        section.Error(key, "a file name must not contain control characters");
      }
    }
  };
  r.Section("grid", /*required=*/true, [&](common::ConfigReader& g) {
    file(g, "map_server", true, &m.grid_map_server);
    file(g, "log_odds", false, &m.grid_log_odds);
  });
  file(r, "places", false, &m.places);
  r.Section("octomap", /*required=*/false, [&](common::ConfigReader& o) {
    file(o, "bt", false, &m.octomap_bt);
    file(o, "ot", false, &m.octomap_ot);
  });
  AVS_RETURN_IF_ERROR(r.Finish());
  return m;
}

// ---- the directory ------------------------------------------------------------------

absl::Status SaveKnownMap(const std::string& dir, const KnownMapContents& contents) {
  if (contents.grid == nullptr) return absl::InvalidArgumentError("known map: no occupancy grid to save");
  AVS_ASSIGN_OR_RETURN(std::string log_odds, EncodeGridLogOdds(*contents.grid));
  const fs::path root(dir);
  std::error_code ec;
  fs::create_directories(root, ec);
  if (ec) return absl::InternalError(absl::StrCat(dir, ": cannot create the directory: ", ec.message()));
  // An earlier archive's manifest goes first: until the new one is complete, nothing loads.
  fs::remove(root / kKnownMapManifestName, ec);
  if (ec) return absl::InternalError(absl::StrCat((root / kKnownMapManifestName).string(), ": ", ec.message()));

  KnownMapManifest m;
  m.saved_stamp_s = contents.stamp_s;
  m.X_map_base_at_save = contents.X_map_base;
  google::protobuf::Timestamp stamp;
  if (contents.stamp_s) {
    stamp.set_seconds(static_cast<int64_t>(std::floor(*contents.stamp_s)));
    stamp.set_nanos(static_cast<int32_t>((*contents.stamp_s - std::floor(*contents.stamp_s)) * 1e9));
  }
  AVS_ASSIGN_OR_RETURN(avs::v1::OccupancyGrid grid, OccupancyGridToProto(*contents.grid, stamp));
  AVS_RETURN_IF_ERROR(WriteMapServerFiles(grid, (root / "grid").string()));
  m.grid_map_server.name = "grid.yaml";
  AVS_RETURN_IF_ERROR(mapping::WriteFileBytes((root / "grid.logodds").string(), log_odds));
  m.grid_log_odds.name = "grid.logodds";
  if (contents.places != nullptr) {
    AVS_RETURN_IF_ERROR(mapping::WriteFileBytes((root / "places.yaml").string(), PlacesFileText(*contents.places)));
    m.places.name = "places.yaml";
  }
  if (contents.octree != nullptr && contents.octree->size() > 0) {
    AVS_ASSIGN_OR_RETURN(std::string bt, OcTreeToBinary(*contents.octree));
    AVS_RETURN_IF_ERROR(mapping::WriteFileBytes((root / "octomap.bt").string(), bt));
    m.octomap_bt.name = "octomap.bt";
    AVS_ASSIGN_OR_RETURN(std::string ot, OcTreeToFullFile(*contents.octree));
    AVS_RETURN_IF_ERROR(mapping::WriteFileBytes((root / "octomap.ot").string(), ot));
    m.octomap_ot.name = "octomap.ot";
  }
  const fs::path manifest = root / kKnownMapManifestName;
  const fs::path partial = root / (std::string(kKnownMapManifestName) + ".partial");
  AVS_RETURN_IF_ERROR(mapping::WriteFileBytes(partial.string(), KnownMapManifestText(m)));
  fs::rename(partial, manifest, ec);
  if (ec) return absl::InternalError(absl::StrCat(manifest.string(), ": cannot write file: ", ec.message()));
  return absl::OkStatus();
}

absl::StatusOr<KnownMap> LoadKnownMap(const std::string& dir, const KnownMapOptions& options) {
  const fs::path root(dir);
  const fs::path manifest_path = root / kKnownMapManifestName;
  absl::StatusOr<std::string> text = ReadFileBytes(manifest_path, "");
  if (!text.ok()) {
    return absl::Status(text.status().code(),
                        absl::StrCat(text.status().message(), " (is '", dir, "' a known-map archive?)"));
  }
  AVS_ASSIGN_OR_RETURN(KnownMapManifest manifest, ParseKnownMapManifest(*text, manifest_path.string()));
  auto path_of = [&](const KnownMapFileRef& ref) {
    const fs::path p(ref.name);
    return p.is_absolute() ? p : root / p;
  };
  auto read = [&](const KnownMapFileRef& ref) { return ReadFileBytes(path_of(ref), ref.where); };

  // The occupancy grid: the map_server pair, and the exact grid where the archive has
  // it — which must agree with the image (an image edited by hand, as map_server maps
  // often are, is refused rather than silently overridden).
  const fs::path map_server = path_of(manifest.grid_map_server);
  if (std::error_code ec; !fs::is_regular_file(map_server, ec)) {
    return absl::NotFoundError(
        absl::StrCat(manifest.grid_map_server.where, ": cannot open '", map_server.string(), "'"));
  }
  AVS_ASSIGN_OR_RETURN(OccupancyGrid image, mapping::LoadMapServerFiles(map_server.string(), options.grid));
  std::optional<OccupancyGrid> grid;
  bool grid_exact = false;
  if (manifest.grid_log_odds.present()) {
    const std::string exact_name = path_of(manifest.grid_log_odds).string();
    AVS_ASSIGN_OR_RETURN(std::string bytes, read(manifest.grid_log_odds));
    AVS_ASSIGN_OR_RETURN(grid, DecodeGridLogOdds(bytes, exact_name, options.grid));
    if (absl::Status s = CompareStates(*grid, image); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat(
          manifest.grid_log_odds.where, ": '", exact_name, "' and the map_server map '", map_server.string(),
          "' disagree (", s.message(), "): was the image edited? Remove grid.log_odds from the manifest to load it"));
    }
    grid_exact = true;
  } else {
    grid = std::move(image);
  }

  std::optional<place_map::PlaceMap> places;
  if (manifest.places.present()) {
    AVS_ASSIGN_OR_RETURN(std::string bytes, read(manifest.places));
    AVS_ASSIGN_OR_RETURN(places, ParsePlacesFile(bytes, path_of(manifest.places).string(), options.place_map, &*grid));
  }

  std::unique_ptr<octomap::OcTree> octree;
  bool octree_exact = false;
  const KnownMapFileRef& tree_ref = manifest.octomap_ot.present() ? manifest.octomap_ot : manifest.octomap_bt;
  if (tree_ref.present()) {
    octree_exact = manifest.octomap_ot.present();
    AVS_ASSIGN_OR_RETURN(std::string bytes, read(tree_ref));
    const std::string tree_name = path_of(tree_ref).string();
    const views::OcTreeOptions& o = options.octree;
    octree = std::make_unique<octomap::OcTree>(o.resolution_m);
    ApplySensorModel(o, octree.get());
    AVS_ASSIGN_OR_RETURN(OcTreeFileFormat format, ReadOcTreeFile(bytes, tree_name, octree.get()));
    const OcTreeFileFormat want = octree_exact ? OcTreeFileFormat::kFull : OcTreeFileFormat::kBinary;
    if (format != want) {
      return absl::InvalidArgumentError(absl::StrCat(tree_ref.where, ": '", tree_name, "' is a ",
                                                     format == OcTreeFileFormat::kFull ? ".ot" : ".bt",
                                                     " file, the key wants a ", octree_exact ? ".ot" : ".bt"));
    }
    const double res = octree->getResolution();
    if (!(std::abs(res - o.resolution_m) <= 1e-6 * o.resolution_m)) {
      return absl::InvalidArgumentError(absl::StrCat(tree_name, ": ", res, " m cells; the depth map uses ",
                                                     o.resolution_m, " m (depth.octree.resolution_m)"));
    }
  }
  return KnownMap{std::move(manifest), std::move(*grid), grid_exact, std::move(places), std::move(octree),
                  octree_exact};
}

absl::StatusOr<KnownMap> LoadMapServerMap(const std::string& yaml_path, const KnownMapOptions& options) {
  AVS_ASSIGN_OR_RETURN(OccupancyGrid grid, mapping::LoadMapServerFiles(yaml_path, options.grid));
  KnownMapManifest manifest;
  manifest.grid_map_server = {yaml_path, yaml_path};
  return KnownMap{std::move(manifest), std::move(grid), false, std::nullopt, nullptr, false};
}

}  // namespace avs::offboard::world_model
