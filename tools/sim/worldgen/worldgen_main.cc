// avs-worldgen: writes a generated office floor as a world file (DESIGN.md §6).
//
//   avs-worldgen --seed N --rooms K --layout double_loaded|l_shaped|two_corridors_lobby
//                [--closed-doors F] [--inner-rooms F] [--kitchens N] [--meeting-rooms N]
//                [--printer-rooms N] [--restrooms N] [--storage-rooms N] [--name NAME]
//                [--no-vary-appearance] [--out FILE]
//
// The YAML goes to stdout, or to FILE with --out. The same flags always give the
// same bytes. Exit codes: 0 ok, 1 runtime failure (cannot write the file, or a
// generator bug), 2 bad usage.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>

#include "onboard/common/flags.h"
#include "tools/sim/worldgen/worldgen.h"

namespace {

namespace wg = avs::sim::worldgen;

int Usage(const std::string& message) {
  std::cerr << "avs-worldgen: " << message << "\n(run 'avs-worldgen --help' for usage)\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  int64_t seed = 0, rooms = 0;
  std::string layout_name, out_path, name;
  double closed_doors = 0.0;
  double inner_rooms = wg::WorldGenOptions{}.inner_room_fraction;
  int64_t kitchens = -1, meeting_rooms = -1, printer_rooms = -1, restrooms = -1, storage_rooms = -1;
  bool vary_appearance = true;

  avs::common::FlagParser flags(
      "avs-worldgen",
      "avs-worldgen --seed N --rooms K --layout double_loaded|l_shaped|two_corridors_lobby [flags]",
      "Generates an office floor as a world file (schema: tools/sim/README.md) and writes it to stdout\n"
      "or --out. The same flags always give the same bytes. Layouts:\n"
      "  double_loaded        a straight corridor with rooms on both sides\n"
      "  l_shaped             an L-shaped corridor with rooms on both sides of each arm\n"
      "  two_corridors_lobby  two corridors joined by a lobby\n"
      "Categories besides offices default to a mix scaled with --rooms (12 rooms: 7 offices and one\n"
      "kitchen, meeting room, printer room, restroom and storage room); -1 means automatic.\n"
      "Closed doors never cut the start off from every room; rooms behind them are unreachable.");
  flags.AddInt("seed", &seed, "random seed, 0 or more (required)");
  flags.AddInt("rooms", &rooms, "number of rooms besides corridors and the lobby, 1-200 (required)");
  flags.AddString("layout", &layout_name, "double_loaded, l_shaped or two_corridors_lobby (required)");
  flags.AddDouble("closed-doors", &closed_doors, "fraction of the rooms' doors that are closed, 0-1");
  flags.AddDouble("inner-rooms", &inner_rooms, "fraction of rooms that open only onto another room, 0-0.5");
  flags.AddInt("kitchens", &kitchens, "number of kitchens (-1: automatic)");
  flags.AddInt("meeting-rooms", &meeting_rooms, "number of meeting rooms (-1: automatic)");
  flags.AddInt("printer-rooms", &printer_rooms, "number of printer rooms (-1: automatic)");
  flags.AddInt("restrooms", &restrooms, "number of restrooms (-1: automatic)");
  flags.AddInt("storage-rooms", &storage_rooms, "number of storage rooms (-1: automatic)");
  flags.AddString("name", &name, "world name (default gen_<layout>_k<rooms>_s<seed>)");
  flags.AddBool("vary-appearance", &vary_appearance, "jitter room colours; --no-vary-appearance keeps the category defaults");
  flags.AddString("out", &out_path, "write the world file here instead of stdout");
  int exit_code = 0;
  if (!flags.ParseFlagsOnly(argc, argv, &exit_code)) return exit_code;

  for (const char* required : {"seed", "rooms", "layout"}) {
    if (!flags.WasSet(required)) return Usage(std::string("--") + required + " is required");
  }
  wg::WorldGenOptions options;
  if (seed < 0) return Usage("--seed: must be 0 or more, got " + std::to_string(seed));
  options.seed = static_cast<uint64_t>(seed);
  if (rooms < 1 || rooms > wg::kMaxRooms) {
    return Usage("--rooms: must be in [1, " + std::to_string(wg::kMaxRooms) + "], got " + std::to_string(rooms));
  }
  options.rooms = static_cast<int>(rooms);
  const auto layout = wg::ParseLayout(layout_name);
  if (!layout) return Usage("--layout: unknown layout '" + layout_name + "' (double_loaded, l_shaped, two_corridors_lobby)");
  options.layout = *layout;
  options.closed_door_fraction = closed_doors;
  options.inner_room_fraction = inner_rooms;
  options.vary_appearance = vary_appearance;
  options.name = name;
  struct MixFlag {
    const char* flag;
    int64_t value;
    std::optional<int>* slot;
  };
  for (const MixFlag& m : {MixFlag{"kitchens", kitchens, &options.mix.kitchens},
                           MixFlag{"meeting-rooms", meeting_rooms, &options.mix.meeting_rooms},
                           MixFlag{"printer-rooms", printer_rooms, &options.mix.printer_rooms},
                           MixFlag{"restrooms", restrooms, &options.mix.restrooms},
                           MixFlag{"storage-rooms", storage_rooms, &options.mix.storage_rooms}}) {
    if (m.value == -1) continue;
    if (m.value < 0 || m.value > wg::kMaxRooms) {
      return Usage(std::string("--") + m.flag + ": must be -1 (automatic) or in [0, " + std::to_string(wg::kMaxRooms) +
                   "], got " + std::to_string(m.value));
    }
    *m.slot = static_cast<int>(m.value);
  }
  if (absl::Status s = wg::ValidateOptions(options); !s.ok()) return Usage(std::string(s.message()));

  auto generated = wg::GenerateWorld(options);
  if (!generated.ok()) {
    std::cerr << "avs-worldgen: " << generated.status().message() << "\n";
    return 1;
  }
  if (out_path.empty()) {
    std::cout << generated->yaml << std::flush;
    if (!std::cout) {
      std::cerr << "avs-worldgen: cannot write to stdout\n";
      return 1;
    }
    return 0;
  }
  std::ofstream out(out_path, std::ios::binary | std::ios::trunc);
  out << generated->yaml;
  out.close();
  if (!out) {
    std::cerr << "avs-worldgen: " << out_path << ": cannot write the world file\n";
    std::remove(out_path.c_str());
    return 1;
  }
  return 0;
}
