#include "offboard/place_properties/training_data.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "absl/strings/str_cat.h"
#include "offboard/knowledge/annotate.h"
#include "onboard/common/status_macros.h"
#include "onboard/perception/appearance.h"
#include "tools/sim/render/renderer.h"
#include "tools/sim/render/rgb_camera.h"
#include "tools/sim/world/laser.h"
#include "tools/sim/world/vocabulary.h"
#include "tools/sim/worldgen/random.h"
#include "tools/sim/worldgen/worldgen.h"

namespace avs::offboard::place_properties {
namespace {

using knowledge::Property;
namespace worldgen = sim::worldgen;

constexpr uint64_t kStreamPlaces = 101;  // worldgen::Rng stream ids of our own draws
constexpr uint64_t kStreamLaser = 102;
constexpr double kMaxTiltRad = 15.0 * std::numbers::pi / 180.0;
constexpr int kMaxAttemptsPerPlace = 200;
constexpr sim::HeightBand kRobotBody{0.0, 1.5};

worldgen::WorldGenOptions WorldOptions(uint64_t seed, bool enrich_categories) {
  worldgen::WorldGenOptions o;
  o.seed = seed;
  constexpr worldgen::Layout kLayouts[] = {worldgen::Layout::kDoubleLoaded, worldgen::Layout::kLShaped,
                                           worldgen::Layout::kTwoCorridorsLobby};
  o.layout = kLayouts[seed % 3];
  o.rooms = 6 + static_cast<int>((seed * 7) % 15);  // 6..20
  o.closed_door_fraction = 0.0;
  o.vary_appearance = true;
  if (enrich_categories) {
    const int each = std::max(1, o.rooms / 7);
    o.mix = {.kitchens = each, .meeting_rooms = each, .printer_rooms = each, .restrooms = each, .storage_rooms = each};
  }
  return o;
}

mapping::LaserScanSample ToSample(const sim::LaserScan& s) {
  mapping::LaserScanSample out;
  out.stamp_s = s.stamp_s;
  out.X_base_laser = {{s.mount.X_base_laser.p.x, s.mount.X_base_laser.p.y}, s.mount.X_base_laser.yaw_rad};
  out.angle_min_rad = s.angle_min_rad;
  out.angle_increment_rad = s.angle_increment_rad;
  out.angle_max_rad = s.AngleRad(s.ranges_m.empty() ? 0 : s.ranges_m.size() - 1);
  out.range_min_m = s.range_min_m;
  out.range_max_m = s.range_max_m;
  out.ranges_m = s.ranges_m;
  return out;
}

// The room's classes by annotate.h, as indices into the knowledge's class lists.
absl::StatusOr<std::array<int, knowledge::kNumProperties>> RoomLabels(const sim::Room& room,
                                                                      const knowledge::Knowledge& k) {
  std::vector<knowledge::Point2> polygon;
  for (const sim::Vec2& v : room.polygon) polygon.push_back({v.x, v.y});
  // The reference looks: the default appearance of every category the knowledge has.
  std::vector<knowledge::RoomLook> looks;
  std::vector<std::string> look_category;
  for (const sim::RoomCategoryInfo& info : sim::AllRoomCategories()) {
    if (k.FindCategory(info.name) < 0) continue;
    looks.push_back({info.default_appearance.wall_rgb, info.default_appearance.floor_rgb,
                     static_cast<int>(info.default_appearance.floor_pattern)});
    look_category.emplace_back(info.name);
  }
  const knowledge::RoomLook look{room.appearance.wall_rgb, room.appearance.floor_rgb,
                                 static_cast<int>(room.appearance.floor_pattern)};
  const int nearest = knowledge::NearestLook(look, looks);
  if (nearest < 0) return absl::InvalidArgumentError("no knowledge category matches the simulator's vocabulary");
  const std::string names[knowledge::kNumProperties] = {
      knowledge::ShapeClassNames()[static_cast<size_t>(knowledge::ShapeClass(polygon))],
      knowledge::SizeClassNames()[static_cast<size_t>(knowledge::SizeClass(knowledge::PolygonArea(polygon)))],
      knowledge::AppearanceClassNames(std::vector<std::string>{look_category[static_cast<size_t>(nearest)]})[0]};
  std::array<int, knowledge::kNumProperties> labels{};
  for (int p = 0; p < knowledge::kNumProperties; ++p) {
    labels[static_cast<size_t>(p)] = k.FindClass(static_cast<Property>(p), names[p]);
    if (labels[static_cast<size_t>(p)] < 0) {
      return absl::InvalidArgumentError(absl::StrCat("the knowledge has no ", knowledge::kPropertyNames[static_cast<size_t>(p)],
                                                     " class '", names[p], "'"));
    }
  }
  return labels;
}

// A random point of the room where the robot fits, or false.
bool SamplePlace(const sim::World& world, int room_index, double clearance_m, worldgen::Rng& rng, sim::Vec2* out) {
  const sim::Room& room = world.rooms()[static_cast<size_t>(room_index)];
  for (int attempt = 0; attempt < kMaxAttemptsPerPlace; ++attempt) {
    const sim::Vec2 p{rng.Uniform(room.bounds.min.x, room.bounds.max.x), rng.Uniform(room.bounds.min.y, room.bounds.max.y)};
    if (world.RoomAt(p) != room_index) continue;
    if (sim::DistanceToBoundary(p, room.polygon) < clearance_m) continue;
    if (world.obstacles().DistanceToNearest(p, kRobotBody, clearance_m) < clearance_m) continue;
    *out = p;
    return true;
  }
  return false;
}

absl::Status AddWorld(const DatasetOptions& options, const knowledge::Knowledge& k, int world_index, uint64_t seed,
                      Dataset* out) {
  absl::StatusOr<worldgen::GeneratedWorld> gen = worldgen::GenerateWorld(WorldOptions(seed, options.enrich_categories));
  if (!gen.ok()) return absl::InternalError(absl::StrCat("world seed ", seed, ": ", gen.status().message()));
  const sim::World& world = gen->world;
  sim::LaserSim laser(sim::LaserOptions{}, worldgen::Rng::Stream(seed, kStreamLaser).Next());
  std::optional<sim::render::Renderer> renderer;
  std::optional<sim::render::RgbCamera> camera;
  if (options.render) {
    absl::StatusOr<sim::render::Renderer> r = sim::render::Renderer::Create(world);
    if (!r.ok()) return absl::InternalError(absl::StrCat(world.name(), ": ", r.status().message()));
    renderer.emplace(*std::move(r));
    absl::StatusOr<sim::render::RgbCamera> c = sim::render::RgbCamera::Create();
    if (!c.ok()) return absl::InternalError(std::string(c.status().message()));
    camera.emplace(*c);
  }
  cv::Mat bgr;
  double stamp_s = 0.0;
  for (size_t r = 0; r < world.rooms().size(); ++r) {
    const sim::Room& room = world.rooms()[r];
    AVS_ASSIGN_OR_RETURN(const auto labels, RoomLabels(room, k));
    ++out->rooms;
    worldgen::Rng rng = worldgen::Rng::Stream(seed, kStreamPlaces, r);
    for (int i = 0; i < options.places_per_room; ++i) {
      sim::Vec2 p;
      if (!SamplePlace(world, static_cast<int>(r), options.clearance_m, rng, &p)) break;
      PlaceSample s;
      s.world = world_index;
      s.seed = seed;
      s.world_name = world.name();
      s.room_id = room.id;
      s.category = std::string(sim::Name(room.category));
      s.label = labels;
      const double heading = rng.Uniform(-std::numbers::pi, std::numbers::pi);
      s.X_map_base = {p, heading};
      for (int turn = 0; turn < 2; ++turn) {
        const sim::Pose2 X_map_base{p, sim::WrapAngle(heading + turn * std::numbers::pi)};
        const sim::LaserScan scan = laser.Scan(world, X_map_base, stamp_s);
        stamp_s += laser.period_s();
        // The place frame: the place at the origin, axes along the map's.
        const PlaceScan ps{{{0.0, 0.0}, X_map_base.yaw_rad}, ToSample(scan)};
        if (turn == 0) s.one_scan.scans.push_back(ps);
        s.two_scans.scans.push_back(ps);
      }
      if (renderer) {
        for (int v = 0; v < options.views_per_place; ++v) {
          const sim::Pose2 X_map_view{p, rng.Uniform(-std::numbers::pi, std::numbers::pi)};
          const double tilt = rng.Uniform(0.0, kMaxTiltRad);
          if (absl::Status st = camera->Capture(*renderer, world, X_map_view, 0.0, tilt, &bgr); !st.ok()) {
            return absl::InternalError(absl::StrCat(world.name(), ": render: ", st.message()));
          }
          absl::StatusOr<AppearanceDescriptor> d = onboard::perception::ComputeAppearanceDescriptor(bgr);
          if (!d.ok()) return absl::InternalError(absl::StrCat(world.name(), ": descriptor: ", d.status().message()));
          s.views.push_back(*d);
        }
      }
      out->places.push_back(std::move(s));
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<Dataset> GenerateDataset(const DatasetOptions& options, const knowledge::Knowledge& k) {
  if (options.worlds < 1) return absl::InvalidArgumentError("worlds must be >= 1");
  if (options.places_per_room < 1) return absl::InvalidArgumentError("places_per_room must be >= 1");
  if (options.views_per_place < 1) return absl::InvalidArgumentError("views_per_place must be >= 1");
  if (!(options.clearance_m >= 0.25 && options.clearance_m <= 1.0)) {
    return absl::InvalidArgumentError("clearance_m must be in [0.25, 1]");
  }
  Dataset out;
  for (int w = 0; w < options.worlds; ++w) {
    AVS_RETURN_IF_ERROR(AddWorld(options, k, w, options.first_seed + static_cast<uint64_t>(w), &out));
  }
  return out;
}

absl::StatusOr<PropertySamples> ToSamples(const std::vector<PlaceSample>& places, Variants variants) {
  const bool single = variants != Variants::kFull, full = variants != Variants::kSingle;
  PropertySamples out;
  for (const PlaceSample& s : places) {
    std::vector<const ScanFeaturesInput*> scans;
    if (single) scans.push_back(&s.one_scan);
    if (full) scans.push_back(&s.two_scans);
    for (const ScanFeaturesInput* in : scans) {
      absl::StatusOr<ScanFeatures> f = ComputeScanFeatures(*in);
      if (!f.ok()) {
        return absl::InternalError(absl::StrCat(s.world_name, "/", s.room_id, ": ", f.status().message()));
      }
      const std::array<double, kNumScanFeatures> x = f->AsVector();
      for (Property p : {Property::kShape, Property::kSize}) {
        out.property[static_cast<size_t>(p)].Add(std::vector<double>(x.begin(), x.end()), s.label[static_cast<size_t>(p)],
                                                 s.world);
      }
    }
    if (s.views.empty()) continue;
    const std::span<const AppearanceDescriptor> all(s.views);
    std::vector<std::span<const AppearanceDescriptor>> view_sets;
    if (single) view_sets.push_back(all.first(1));
    if (full && (all.size() > 1 || !single)) view_sets.push_back(all);
    for (std::span<const AppearanceDescriptor> views : view_sets) {
      AVS_ASSIGN_OR_RETURN(const AppearanceDescriptor mean, MeanDescriptor(views));
      out.property[static_cast<size_t>(Property::kAppearance)].Add(std::vector<double>(mean.begin(), mean.end()),
                                                                   s.label[static_cast<size_t>(Property::kAppearance)],
                                                                   s.world);
    }
  }
  return out;
}

}  // namespace avs::offboard::place_properties
