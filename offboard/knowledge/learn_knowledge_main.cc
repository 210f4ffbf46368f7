// avs-learn-knowledge: counts the learned part of the default knowledge (category prior,
// room connectivity, p(shape | C), p(size | C), p(appearance | C); paper §VI-B) over
// annotated floor plans in the simulator's world-file format, and writes learned.yaml.
//
//   avs-learn-knowledge [flags] WORLD.yaml...
//
// Each room's category comes from its world file; its shape, size and appearance classes
// from annotate.h (outline, area, and the nearest default category look of
// tools/sim/world/vocabulary.h). Rooms sharing a door are connected. With --check the output
// is compared with the existing --out file instead of written (exit 1 if it differs), so CI
// can tell that the committed file is what this command produces.
//
// Exit codes: 0 ok, 1 runtime failure (cannot write, --check found a difference), 2 bad usage,
// unreadable or invalid world / commonsense file (the message names file, line and key).
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "offboard/knowledge/annotate.h"
#include "offboard/knowledge/knowledge.h"
#include "offboard/knowledge/learn.h"
#include "onboard/common/flags.h"
#include "tools/sim/world/world_file.h"

namespace avs::offboard::knowledge {
namespace {

struct Args {
  std::string commonsense = kDefaultCommonsensePath;
  std::string out = "-";
  double smoothing = 1.0;
  bool check = false;
  std::vector<std::string> worlds;
};

// The floor plan of one world file, annotated. Errors are InvalidArgument naming the file.
absl::StatusOr<AnnotatedFloor> AnnotateWorld(const std::string& path, const Knowledge& k,
                                             const std::vector<RoomLook>& reference_looks,
                                             const std::vector<int>& reference_category) {
  absl::StatusOr<sim::World> world = sim::LoadWorld(path);
  if (!world.ok()) return absl::InvalidArgumentError(std::string(world.status().message()));
  AnnotatedFloor floor;
  floor.source = path;
  for (size_t i = 0; i < world->rooms().size(); ++i) {
    const sim::Room& room = world->rooms()[i];
    AnnotatedRoom a;
    a.id = room.id;
    a.category = k.FindCategory(sim::Name(room.category));
    if (a.category < 0) {
      return absl::InvalidArgumentError(absl::StrCat(path, ": rooms[", i, "] '", room.id, "': category '",
                                                     std::string(sim::Name(room.category)), "' is not in the commonsense file"));
    }
    std::vector<Point2> polygon;
    for (const sim::Vec2& v : room.polygon) polygon.push_back({v.x, v.y});
    a.property_class[static_cast<int>(Property::kShape)] = ShapeClass(polygon);
    a.property_class[static_cast<int>(Property::kSize)] = SizeClass(PolygonArea(polygon));
    const RoomLook look{room.appearance.wall_rgb, room.appearance.floor_rgb,
                        static_cast<int>(room.appearance.floor_pattern)};
    a.property_class[static_cast<int>(Property::kAppearance)] =
        reference_category[NearestLook(look, reference_looks)];
    floor.rooms.push_back(std::move(a));
  }
  for (const sim::Door& door : world->doors()) floor.connections.push_back({door.rooms[0], door.rooms[1]});
  return floor;
}

int Run(const Args& args) {
  absl::StatusOr<Knowledge> k = LoadCommonsense(args.commonsense);
  if (!k.ok()) {
    std::cerr << "avs-learn-knowledge: " << k.status().message() << "\n";
    return 2;
  }
  // Reference looks: the simulator's default appearance of every category we know.
  std::vector<RoomLook> looks;
  std::vector<int> look_category;
  for (const sim::RoomCategoryInfo& info : sim::AllRoomCategories()) {
    const int c = k->FindCategory(info.name);
    if (c < 0) continue;
    looks.push_back({info.default_appearance.wall_rgb, info.default_appearance.floor_rgb,
                     static_cast<int>(info.default_appearance.floor_pattern)});
    look_category.push_back(c);
  }
  if (looks.empty()) {
    std::cerr << "avs-learn-knowledge: " << args.commonsense << ": no category matches the simulator's vocabulary\n";
    return 2;
  }
  std::vector<AnnotatedFloor> floors;
  for (const std::string& path : args.worlds) {
    absl::StatusOr<AnnotatedFloor> floor = AnnotateWorld(path, *k, looks, look_category);
    if (!floor.ok()) {
      std::cerr << "avs-learn-knowledge: " << floor.status().message() << "\n";
      return 2;
    }
    floors.push_back(*std::move(floor));
  }
  std::array<std::vector<std::string>, kNumProperties> classes;
  classes[static_cast<int>(Property::kShape)] = ShapeClassNames();
  classes[static_cast<int>(Property::kSize)] = SizeClassNames();
  classes[static_cast<int>(Property::kAppearance)] = AppearanceClassNames(k->categories);
  absl::StatusOr<LearnedTables> tables = Learn(floors, k->categories, classes, {.smoothing = args.smoothing});
  if (!tables.ok()) {
    std::cerr << "avs-learn-knowledge: " << tables.status().message() << "\n";
    return 2;
  }
  std::ostringstream smoothing;
  smoothing << args.smoothing;
  const std::string command =
      absl::StrCat("avs-learn-knowledge --commonsense ", args.commonsense, " --smoothing ", smoothing.str(), " --out ",
                   args.out, " ", absl::StrJoin(args.worlds, " "));
  const std::string yaml = FormatLearnedYaml(*tables, command);

  if (args.check) {
    std::ifstream in(args.out, std::ios::binary);
    std::ostringstream existing;
    existing << in.rdbuf();
    if (!in || existing.str() != yaml) {
      std::cerr << "avs-learn-knowledge: " << args.out << " is not what this command produces; regenerate with:\n  "
                << command << "\n";
      return 1;
    }
    std::cout << args.out << " is up to date (" << tables->rooms << " rooms, " << tables->connections
              << " connections from " << floors.size() << " floor plans)\n";
    return 0;
  }
  if (args.out == "-") {
    std::cout << yaml;
    return std::cout.good() ? 0 : 1;
  }
  std::ofstream out(args.out, std::ios::binary | std::ios::trunc);
  out << yaml;
  out.close();
  if (!out) {
    std::cerr << "avs-learn-knowledge: cannot write " << args.out << "\n";
    return 1;
  }
  std::cerr << "avs-learn-knowledge: wrote " << args.out << " (" << tables->rooms << " rooms, " << tables->connections
            << " connections from " << floors.size() << " floor plans)\n";
  return 0;
}

}  // namespace
}  // namespace avs::offboard::knowledge

int main(int argc, char** argv) {
  using avs::offboard::knowledge::Args;
  Args args;
  avs::common::FlagParser flags(
      "avs-learn-knowledge", "avs-learn-knowledge [flags] WORLD.yaml...",
      "Counts the category prior, room connectivity and p(shape|C), p(size|C), p(appearance|C) over annotated\n"
      "floor plans (world files) and writes learned.yaml (paper §VI-B). See offboard/knowledge/README.md.");
  flags.AddString("commonsense", &args.commonsense, "commonsense.yaml with the category list");
  flags.AddString("out", &args.out, "output file, '-' for stdout");
  flags.AddDouble("smoothing", &args.smoothing, "additive smoothing added to every count");
  flags.AddBool("check", &args.check, "compare with the existing --out file instead of writing it (exit 1 if it differs)");
  int exit_code = 0;
  if (!flags.Parse(argc, argv, &exit_code)) return exit_code;
  args.worlds = flags.positional();
  if (args.worlds.empty()) {
    std::cerr << "avs-learn-knowledge: no world files given\n(run 'avs-learn-knowledge --help' for usage)\n";
    return 2;
  }
  if (args.smoothing < 0.0) {
    std::cerr << "avs-learn-knowledge: --smoothing must be >= 0\n";
    return 2;
  }
  if (args.check && args.out == "-") {
    std::cerr << "avs-learn-knowledge: --check needs --out FILE\n";
    return 2;
  }
  return avs::offboard::knowledge::Run(args);
}
