// libFuzzer target for the known-map archive's decoders (DESIGN.md §10): any input is
// either decoded or refused with a status — the manifest and places.yaml (YAML),
// grid.logodds and OctoMap .bt/.ot — and a manifest or places file that parses is
// written back as text that parses again (else the target traps).
// The first byte picks the decoder. Seed corpus: a saved archive's files, each
// prefixed with its selector byte (0 manifest, 1 places, 2 grid, 3 octomap).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

#include "offboard/world_model/known_map.h"
#include "offboard/world_model/octree_io.h"

namespace {

namespace wm = avs::offboard::world_model;

// A small observed grid for the places' consistency check.
const avs::offboard::mapping::OccupancyGrid& Grid() {
  static const avs::offboard::mapping::OccupancyGrid grid = [] {
    auto g = avs::offboard::mapping::OccupancyGrid::Create({});
    for (int x = -40; x < 40; ++x) {
      for (int y = -40; y < 40; ++y) (void)g->SetProbability({x, y}, 0.2);
    }
    return std::move(*g);
  }();
  return grid;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1 || size > (1u << 16)) return 0;
  const std::string_view input(reinterpret_cast<const char*>(data) + 1, size - 1);
  switch (data[0] % 4) {
    case 0: {
      auto manifest = wm::ParseKnownMapManifest(input, "known_map.yaml");
      // What parses is written so that it parses again.
      if (manifest.ok() && !wm::ParseKnownMapManifest(wm::KnownMapManifestText(*manifest), "again.yaml").ok()) {
        __builtin_trap();
      }
      break;
    }
    case 1: {
      const avs::offboard::mapping::OccupancyGrid* grid = data[0] & 4 ? &Grid() : nullptr;
      auto places = wm::ParsePlacesFile(input, "places.yaml", {}, grid);
      if (places.ok() && !wm::ParsePlacesFile(wm::PlacesFileText(*places), "again.yaml", {}, grid).ok()) {
        __builtin_trap();
      }
      break;
    }
    case 2: {
      auto grid = wm::DecodeGridLogOdds(input, "grid.logodds", {});
      if (grid.ok()) (void)grid->CountStates();
      break;
    }
    case 3: {
      octomap::OcTree tree(0.1);
      if (wm::ReadOcTreeFile(input, "octomap.bt", &tree).ok()) (void)tree.calcNumNodes();
      break;
    }
  }
  return 0;
}
