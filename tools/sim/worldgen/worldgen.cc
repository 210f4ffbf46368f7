#include "tools/sim/worldgen/worldgen.h"

#include <algorithm>
#include <cmath>
#include <cctype>
#include <deque>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "onboard/common/status_macros.h"
#include "tools/sim/world/world_file.h"
#include "tools/sim/worldgen/furnishing.h"
#include "tools/sim/worldgen/world_yaml.h"

namespace avs::sim::worldgen {
namespace {

using enum RoomCategory;

constexpr double kWallHeightM = 2.6;
constexpr double kDoorHeightM = 2.0;
constexpr double kStartClearanceM = 0.5;  // from anything standing in the start room

constexpr RoomCategory kMixOrder[] = {kKitchen, kMeetingRoom, kPrinterRoom, kRestroom, kStorage};

int* Slot(CategoryCounts& c, RoomCategory category) {
  switch (category) {
    case kOffice: return &c.offices;
    case kKitchen: return &c.kitchens;
    case kMeetingRoom: return &c.meeting_rooms;
    case kPrinterRoom: return &c.printer_rooms;
    case kRestroom: return &c.restrooms;
    case kStorage: return &c.storage_rooms;
    case kCorridor: break;
  }
  return nullptr;
}

const std::optional<int>& Explicit(const CategoryMix& m, RoomCategory category) {
  switch (category) {
    case kKitchen: return m.kitchens;
    case kMeetingRoom: return m.meeting_rooms;
    case kPrinterRoom: return m.printer_rooms;
    case kRestroom: return m.restrooms;
    default: return m.storage_rooms;
  }
}

const char* FlagOf(RoomCategory category) {
  switch (category) {
    case kKitchen: return "kitchens";
    case kMeetingRoom: return "meeting-rooms";
    case kPrinterRoom: return "printer-rooms";
    case kRestroom: return "restrooms";
    default: return "storage-rooms";
  }
}

bool ValidName(const std::string& name) {
  if (name.empty() || name.size() > 100) return false;
  for (unsigned char c : name) {
    if (!std::isalnum(c) && c != '_' && c != '-' && c != '.') return false;
  }
  return true;
}

// Picks which requests open onto which (RoomRequest::host), see worldgen.h.
void ChooseInnerRooms(std::vector<RoomRequest>& requests, double fraction, Rng& rng) {
  const int k = static_cast<int>(requests.size());
  const int wanted = static_cast<int>(std::lround(fraction * k));
  std::vector<int> candidates;
  for (int i = 0; i < k; ++i) {
    const RoomCategory c = requests[static_cast<size_t>(i)].category;
    if (c == kOffice || c == kPrinterRoom || c == kStorage) candidates.push_back(i);
  }
  rng.Shuffle(candidates);
  std::vector<bool> inner(static_cast<size_t>(k), false);
  int count = 0;
  int hosts = 0;
  for (const RoomRequest& r : requests) hosts += r.category != kRestroom;
  for (int c : candidates) {
    if (count == wanted) break;
    // Making c inner removes it from the hosts; keep enough hosts for all inner rooms.
    if (hosts - 1 < count + 1) continue;
    inner[static_cast<size_t>(c)] = true;
    --hosts;
    ++count;
  }
  std::vector<int> host_list;
  for (int i = 0; i < k; ++i) {
    if (!inner[static_cast<size_t>(i)] && requests[static_cast<size_t>(i)].category != kRestroom) host_list.push_back(i);
  }
  rng.Shuffle(host_list);
  size_t next = 0;
  for (int i = 0; i < k; ++i) {
    if (inner[static_cast<size_t>(i)]) requests[static_cast<size_t>(i)].host = host_list[next++];
  }
}

std::array<int, 3> Jitter(std::array<int, 3> rgb, int amount, Rng& rng) {
  for (int& c : rgb) c = std::clamp(c + rng.UniformInt(-amount, amount), 0, 255);
  return rgb;
}

RoomSpec ToRoomSpec(const PlannedRoom& room, bool vary, Rng& rng) {
  RoomSpec spec;
  spec.id = room.id;
  spec.category = room.category;
  spec.polygon = room.polygon;
  if (vary) {
    const Appearance& base = Info(room.category).default_appearance;
    spec.wall_rgb = Jitter(base.wall_rgb, 10, rng);
    if (room.category == kOffice && rng.Bernoulli(0.2)) {
      spec.floor_rgb = Jitter({150, 110, 70}, 10, rng);
      spec.floor_pattern = FloorPattern::kWood;
    } else {
      spec.floor_rgb = Jitter(base.floor_rgb, 10, rng);
    }
  }
  return spec;
}

// The doorways of a rectangular room, with the normal pointing into it.
std::vector<Doorway> DoorwaysOf(const FloorPlan& plan, int room) {
  const Box2& b = plan.rooms[static_cast<size_t>(room)].box;
  std::vector<Doorway> out;
  for (const PlannedDoor& d : plan.doors) {
    if (d.rooms[0] != room && d.rooms[1] != room) continue;
    const Vec2 c = d.center;
    Vec2 inward{0, 0};
    if (std::fabs(c.y - b.max.y) < 1e-6) inward = {0, -1};
    else if (std::fabs(c.y - b.min.y) < 1e-6) inward = {0, 1};
    else if (std::fabs(c.x - b.max.x) < 1e-6) inward = {-1, 0};
    else inward = {1, 0};
    out.push_back({c, d.width_m, inward});
  }
  return out;
}

// Rooms reachable from the circulation spaces through doors with open[d].
std::vector<bool> ReachableInPlan(const FloorPlan& plan, const std::vector<bool>& open) {
  std::vector<bool> seen(plan.rooms.size(), false);
  std::deque<int> queue;
  for (size_t r = 0; r < plan.rooms.size(); ++r) {
    if (plan.rooms[r].circulation) seen[r] = true, queue.push_back(static_cast<int>(r));
  }
  while (!queue.empty()) {
    const int r = queue.front();
    queue.pop_front();
    for (size_t d = 0; d < plan.doors.size(); ++d) {
      const auto& rooms = plan.doors[d].rooms;
      if (!open[d] || (rooms[0] != r && rooms[1] != r)) continue;
      const int other = rooms[0] == r ? rooms[1] : rooms[0];
      if (!seen[static_cast<size_t>(other)]) seen[static_cast<size_t>(other)] = true, queue.push_back(other);
    }
  }
  return seen;
}

bool AnyRoomReachable(const FloorPlan& plan, const std::vector<bool>& open) {
  const std::vector<bool> seen = ReachableInPlan(plan, open);
  for (size_t r = 0; r < plan.rooms.size(); ++r) {
    if (!plan.rooms[r].circulation && seen[r]) return true;
  }
  return false;
}

// Door states by the rule in worldgen.h.
std::vector<bool> ChooseClosedDoors(const FloorPlan& plan, double fraction, Rng& rng) {
  std::vector<bool> open(plan.doors.size(), true);
  std::vector<int> closable;
  for (size_t d = 0; d < plan.doors.size(); ++d) {
    if (!plan.doors[d].circulation) closable.push_back(static_cast<int>(d));
  }
  rng.Shuffle(closable);
  const size_t n = static_cast<size_t>(std::lround(fraction * static_cast<double>(closable.size())));
  for (size_t i = 0; i < n; ++i) open[static_cast<size_t>(closable[i])] = false;
  if (n > 0 && !AnyRoomReachable(plan, open)) {
    for (size_t i = 0; i < n; ++i) {
      const PlannedDoor& d = plan.doors[static_cast<size_t>(closable[i])];
      if (plan.rooms[static_cast<size_t>(d.rooms[0])].circulation) {
        open[static_cast<size_t>(closable[i])] = true;
        break;
      }
    }
  }
  return open;
}

// Quarter-turn yaw constants as written in world files.
double YawAlong(Vec2 dir) {
  if (std::fabs(dir.x) >= std::fabs(dir.y)) return dir.x >= 0 ? 0.0 : 3.141593;
  return dir.y >= 0 ? 1.570796 : -1.570796;
}

absl::StatusOr<Pose2> ChooseStart(const FloorPlan& plan, const std::vector<std::vector<Box2>>& footprints, Rng& rng) {
  std::vector<double> cumulative;
  double total = 0;
  for (const StartSegment& s : plan.start_segments) cumulative.push_back(total += Norm(s.b - s.a));
  for (int attempt = 0; attempt < 200; ++attempt) {
    const double pick = rng.Uniform(0.0, total);
    size_t k = 0;
    while (k + 1 < cumulative.size() && cumulative[k] <= pick) ++k;
    const StartSegment& s = plan.start_segments[k];
    const double len = Norm(s.b - s.a);
    const double t = len > 0 ? rng.Quantized(0.0, 0.05 * std::floor(len / 0.05), 0.05) / len : 0.0;
    const Vec2 p{RoundMm(s.a.x + t * (s.b.x - s.a.x)), RoundMm(s.a.y + t * (s.b.y - s.a.y))};
    bool clear = true;
    for (const Box2& b : footprints[static_cast<size_t>(s.room)]) {
      const double dx = std::max({b.min.x - p.x, 0.0, p.x - b.max.x});
      const double dy = std::max({b.min.y - p.y, 0.0, p.y - b.max.y});
      clear &= std::hypot(dx, dy) >= kStartClearanceM;
    }
    if (!clear) continue;
    const Vec2 dir = rng.Bernoulli(0.5) ? s.b - s.a : s.a - s.b;
    return Pose2{p, YawAlong(dir)};
  }
  return absl::InternalError("no clear start position on the corridor centre lines");
}

std::string CountsText(const CategoryCounts& c) {
  std::vector<std::string> parts;
  for (RoomCategory cat : {kOffice, kKitchen, kMeetingRoom, kPrinterRoom, kRestroom, kStorage}) {
    if (c.Of(cat) > 0) parts.push_back(absl::StrCat(c.Of(cat), " ", std::string(Name(cat))));
  }
  return absl::StrJoin(parts, ", ");
}

}  // namespace

int CategoryCounts::Of(RoomCategory category) const {
  CategoryCounts copy = *this;
  const int* slot = Slot(copy, category);
  return slot == nullptr ? 0 : *slot;
}

CategoryCounts DefaultCategoryCounts(int rooms) {
  auto per = [rooms](int every, int from) { return rooms >= from ? std::max(1, rooms / every) : 0; };
  CategoryCounts c;
  c.kitchens = per(15, 2);
  c.meeting_rooms = per(10, 4);
  c.printer_rooms = per(20, 6);
  c.restrooms = per(15, 8);
  c.storage_rooms = per(20, 10);
  c.offices = rooms - (c.kitchens + c.meeting_rooms + c.printer_rooms + c.restrooms + c.storage_rooms);
  return c;
}

absl::StatusOr<CategoryCounts> ResolveCategoryMix(int rooms, const CategoryMix& mix) {
  CategoryCounts c = DefaultCategoryCounts(rooms);
  int explicit_total = 0;
  for (RoomCategory cat : kMixOrder) {
    const std::optional<int>& v = Explicit(mix, cat);
    if (!v) continue;
    if (*v < 0) return absl::InvalidArgumentError(absl::StrCat(FlagOf(cat), ": must not be negative, got ", *v));
    *Slot(c, cat) = *v;
    explicit_total += *v;
  }
  if (explicit_total > rooms) {
    return absl::InvalidArgumentError(absl::StrCat("the category mix asks for ", explicit_total,
                                                   " rooms besides offices, but the floor has only ", rooms));
  }
  auto others = [&] { return c.kitchens + c.meeting_rooms + c.printer_rooms + c.restrooms + c.storage_rooms; };
  // Automatic counts give way to explicit ones, storage first.
  while (others() > rooms) {
    for (auto it = std::rbegin(kMixOrder); it != std::rend(kMixOrder); ++it) {
      int& slot = *Slot(c, *it);
      if (!Explicit(mix, *it) && slot > 0) {
        --slot;
        break;
      }
    }
  }
  c.offices = rooms - others();
  return c;
}

absl::Status ValidateOptions(const WorldGenOptions& o) {
  if (o.rooms < 1 || o.rooms > kMaxRooms) {
    return absl::InvalidArgumentError(absl::StrCat("rooms: must be in [1, ", kMaxRooms, "], got ", o.rooms));
  }
  if (!(o.closed_door_fraction >= 0.0 && o.closed_door_fraction <= 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("closed-doors: must be a fraction in [0, 1], got ", o.closed_door_fraction));
  }
  if (!(o.inner_room_fraction >= 0.0 && o.inner_room_fraction <= 0.5)) {
    return absl::InvalidArgumentError(
        absl::StrCat("inner-rooms: must be a fraction in [0, 0.5], got ", o.inner_room_fraction));
  }
  if (!o.name.empty() && !ValidName(o.name)) {
    return absl::InvalidArgumentError(
        absl::StrCat("name: '", o.name, "' must be 1-100 characters from A-Z a-z 0-9 _ - ."));
  }
  return ResolveCategoryMix(o.rooms, o.mix).status();
}

std::string DefaultWorldName(const WorldGenOptions& o) {
  return absl::StrCat("gen_", std::string(LayoutName(o.layout)), "_k", o.rooms, "_s", o.seed);
}

std::string RegenerateCommand(const WorldGenOptions& o, const CategoryCounts& c) {
  std::string cmd = absl::StrCat("avs-worldgen --seed ", o.seed, " --rooms ", o.rooms, " --layout ",
                                 std::string(LayoutName(o.layout)), " --closed-doors ",
                                 FormatNumber(o.closed_door_fraction), " --inner-rooms ",
                                 FormatNumber(o.inner_room_fraction));
  for (RoomCategory cat : kMixOrder) absl::StrAppend(&cmd, " --", FlagOf(cat), " ", c.Of(cat));
  if (!o.name.empty()) absl::StrAppend(&cmd, " --name ", o.name);
  if (!o.vary_appearance) absl::StrAppend(&cmd, " --no-vary-appearance");
  return cmd;
}

absl::StatusOr<GeneratedWorld> GenerateWorld(const WorldGenOptions& o) {
  AVS_RETURN_IF_ERROR(ValidateOptions(o));
  GeneratedWorld out;
  AVS_ASSIGN_OR_RETURN(out.counts, ResolveCategoryMix(o.rooms, o.mix));

  // What rooms the floor holds, in random order along the rows.
  std::vector<RoomRequest> requests;
  for (RoomCategory cat : {kKitchen, kMeetingRoom, kPrinterRoom, kRestroom, kStorage, kOffice}) {
    for (int i = 0; i < out.counts.Of(cat); ++i) requests.push_back({cat, -1});
  }
  Rng category_rng = Rng::Stream(o.seed, kStreamCategories);
  category_rng.Shuffle(requests);
  ChooseInnerRooms(requests, o.inner_room_fraction, category_rng);

  Rng plan_rng = Rng::Stream(o.seed, kStreamPlan);
  AVS_ASSIGN_OR_RETURN(const FloorPlan plan, PlanFloor(o.layout, requests, plan_rng));

  WorldSpec& spec = out.spec;
  spec.name = o.name.empty() ? DefaultWorldName(o) : o.name;
  spec.wall_height_m = kWallHeightM;
  spec.door_height_m = kDoorHeightM;
  for (size_t r = 0; r < plan.rooms.size(); ++r) {
    Rng rng = Rng::Stream(o.seed, kStreamAppearance, r);
    spec.rooms.push_back(ToRoomSpec(plan.rooms[r], o.vary_appearance, rng));
  }

  Rng door_rng = Rng::Stream(o.seed, kStreamDoors);
  const std::vector<bool> open = ChooseClosedDoors(plan, o.closed_door_fraction, door_rng);
  for (size_t d = 0; d < plan.doors.size(); ++d) {
    const PlannedDoor& pd = plan.doors[d];
    spec.doors.push_back({pd.id,
                          {plan.rooms[static_cast<size_t>(pd.rooms[0])].id, plan.rooms[static_cast<size_t>(pd.rooms[1])].id},
                          pd.center,
                          pd.width_m,
                          open[d]});
    if (!open[d]) out.closed_doors.push_back(pd.id);
  }

  std::vector<std::vector<Box2>> footprints(plan.rooms.size());
  for (size_t r = 0; r < plan.rooms.size(); ++r) {
    const PlannedRoom& room = plan.rooms[r];
    if (!room.rectangular) continue;  // the L-shaped corridor stays bare
    Rng rng = Rng::Stream(o.seed, kStreamFurniture, r);
    auto furnished = FurnishRoom(room.id, room.category, room.lobby ? RoomStyle::kLobby : RoomStyle::kByCategory,
                                 room.box, DoorwaysOf(plan, static_cast<int>(r)), rng);
    if (!furnished.ok()) {
      return absl::InternalError(absl::StrCat("world generator, seed ", o.seed, ": ", furnished.status().message()));
    }
    for (FurnitureSpec& f : furnished->furniture) spec.furniture.push_back(std::move(f));
    for (ObjectSpec& ob : furnished->objects) spec.objects.push_back(std::move(ob));
    footprints[r] = std::move(furnished->footprints);
  }

  Rng start_rng = Rng::Stream(o.seed, kStreamStart);
  AVS_ASSIGN_OR_RETURN(spec.robot_start, ChooseStart(plan, footprints, start_rng));

  // The header: how to regenerate, and what was decided.
  std::vector<std::string> circulation, inner, unreachable;
  const std::vector<bool> reachable = ReachableInPlan(plan, open);
  for (size_t r = 0; r < plan.rooms.size(); ++r) {
    const PlannedRoom& room = plan.rooms[r];
    if (room.circulation) circulation.push_back(room.id);
    if (room.host >= 0) {
      out.inner_rooms.push_back(room.id);
      inner.push_back(absl::StrCat(room.id, " (through ", plan.rooms[static_cast<size_t>(room.host)].id, ")"));
    }
    if (!reachable[r]) unreachable.push_back(room.id);
  }
  const std::string header = absl::StrCat(
      "Generated by avs-worldgen (tools/sim/worldgen); regenerate rather than edit:\n  ", RegenerateCommand(o, out.counts),
      "\nLayout ", std::string(LayoutName(o.layout)), ": ", std::string(LayoutDescription(o.layout)), ".\n", o.rooms,
      " rooms: ", CountsText(out.counts), "; circulation: ", absl::StrJoin(circulation, ", "),
      ".\nRooms that open only onto another room: ", inner.empty() ? "none" : absl::StrJoin(inner, ", "),
      ".\nClosed doors: ", out.closed_doors.empty() ? "none" : absl::StrJoin(out.closed_doors, ", "),
      "; unreachable from the start: ", unreachable.empty() ? "none" : absl::StrJoin(unreachable, ", "),
      ".\nNo search targets: the benchmark places them per trial (tools/sim/README.md).");
  out.yaml = WorldSpecToYaml(spec, header);
  auto world = ParseWorld(out.yaml, spec.name + ".yaml");
  if (!world.ok()) {
    return absl::InternalError(absl::StrCat("world generator, seed ", o.seed, ": the generated world does not validate: ",
                                            world.status().message()));
  }
  out.world = *std::move(world);
  return out;
}

std::vector<bool> RoomsReachableFromStart(const World& world) {
  std::vector<bool> seen(world.rooms().size(), false);
  const int start = world.RoomAt(world.robot_start().p);
  if (start < 0) return seen;
  std::deque<int> queue = {start};
  seen[static_cast<size_t>(start)] = true;
  while (!queue.empty()) {
    const int r = queue.front();
    queue.pop_front();
    for (int d : world.rooms()[static_cast<size_t>(r)].doors) {
      if (!world.door_open(d)) continue;
      const auto& rooms = world.doors()[static_cast<size_t>(d)].rooms;
      const int other = rooms[0] == r ? rooms[1] : rooms[0];
      if (!seen[static_cast<size_t>(other)]) seen[static_cast<size_t>(other)] = true, queue.push_back(other);
    }
  }
  return seen;
}

}  // namespace avs::sim::worldgen
