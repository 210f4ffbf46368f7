// How rooms, furniture and doors look to the simulated RGB camera (DESIGN.md §6:
// "room appearance is drawn per category unless the world overrides it").
//
// Each room category has a distribution over looks — wall colours, floor
// colours, floor patterns and wall finishes (a palette of typical colours with
// weights, a jitter, and pattern/finish probabilities) — centred on the
// vocabulary's default appearance, so that appearance carries information about
// the category (the paper's appearance property, §VI-A) without determining it.
// DrawRoomLook draws one look per room, reproducibly from
// SeedFromName("<world name>/<room id>"). Keys the world file sets
// (rooms[i].appearance.wall_rgb / floor_rgb / floor_pattern) replace the drawn
// value; the wall finish has no world-file key (the schema has none) and is
// always drawn.
//
// The textures are procedural and deterministic given the look (which carries
// its own seed): walls (finish, skirting board; one texture spans the full wall
// height and repeats every metre along the wall), floors (plain, tiles, carpet,
// wood planks; repeat every metre), the ceiling (0.6 m acoustic tiles with light
// panels), furniture materials by type, and door leaves. All repeating textures
// are 256×256 (power of two).
//
// Thread-safety: pure functions.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "opencv2/core.hpp"
#include "tools/sim/world/vocabulary.h"
#include "tools/sim/world/world.h"

namespace avs::sim::render {

enum class WallFinish : uint8_t {
  kPaint,      // painted plaster
  kWallpaper,  // vertical-striped wallpaper
  kTiles,      // square tiles up to 1.5 m, paint above (kitchens, restrooms)
  kWainscot,   // wooden panelling up to 1 m, paint above
};
std::string_view Name(WallFinish finish);

struct RoomLook {
  std::array<int, 3> wall_rgb{200, 200, 200};
  std::array<int, 3> floor_rgb{150, 150, 150};
  sim::FloorPattern floor_pattern = sim::FloorPattern::kPlain;
  WallFinish wall_finish = WallFinish::kPaint;
  // Skirting boards, stripes, tile grout, panelling.
  std::array<int, 3> accent_rgb{90, 90, 90};
  // Seeds the texture details (tile size, plank tints, noise).
  uint64_t texture_seed = 0;
  friend bool operator==(const RoomLook&, const RoomLook&) = default;
};

// The look of world.rooms()[room]: drawn from the room category's distribution
// with seed SeedFromName("<world name>/<room id>"), then the world file's
// per-key overrides applied. `room` must be a valid index.
RoomLook DrawRoomLook(const sim::World& world, int room);
// The same from the parts (for tools and tests): the room's id and category,
// and the appearance keys its world file set, if any.
RoomLook DrawRoomLook(std::string_view world_name, const sim::RoomSpec& room);

// Repeating surface textures, 256×256 BGR, covering kSurfaceTextureMetres along
// each axis (walls: 1 m along the wall × the full wall height).
inline constexpr int kSurfaceTexturePx = 256;
inline constexpr double kSurfaceTextureMetres = 1.0;
inline constexpr double kCeilingTextureMetres = 1.2;  // 2 × 2 ceiling tiles

cv::Mat WallTexture(const RoomLook& look, double wall_height_m);
cv::Mat FloorTexture(const RoomLook& look);
cv::Mat CeilingTexture(uint64_t seed);
// The shell's outside faces (seen only from outside the floor).
cv::Mat ExteriorTexture();

// Furniture: a material per type and palette variant (0..kFurnitureVariants−1),
// 256×256 covering 1 m × 1 m. FurnitureVariant picks the variant of one piece
// from SeedFromName("<world name>/<furniture id>").
inline constexpr int kFurnitureVariants = 3;
int FurnitureVariant(std::string_view world_name, std::string_view furniture_id);
cv::Mat FurnitureTexture(sim::FurnitureType type, int variant);

// A door leaf seen from one side, covering the leaf exactly (128 × 256 for a
// 0.9 m × 2 m leaf; stretched to other sizes): panels, frame and handle.
cv::Mat DoorTexture(uint64_t seed);

}  // namespace avs::sim::render
