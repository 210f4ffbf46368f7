// The renderable geometry of a world: every visible surface as a textured,
// planar, convex polygon in the map frame, built once from a sim::World.
//
// What is built (DESIGN.md §6):
//   - floors (room polygons at z = 0) and ceilings (at wall_height_m), with the
//     room's look (appearance.h);
//   - walls: both sides of every wall, each side with the look of the room it
//     faces (outside faces of the floor with an exterior material); over every
//     door opening a lintel from door_height_m to wall_height_m;
//   - doors: a leaf across the opening on both sides, drawn only while the door
//     is closed (ScenePolygon::door);
//   - furniture: the boxes of FurnitureSolids() (legged desks and tables,
//     chairs), except shelves and bookcases, which are drawn as open-fronted
//     carcasses (sides, back, top, plinth and a board under every support
//     level) so that objects on their boards can be seen — the collision model
//     (ObstacleMap) keeps them solid;
//   - objects: boxes of their label's size with the label's face textures
//     (label_texture.h) mapped exactly onto each face.
//
// Every polygon is one-sided: it faces along `normal` and is invisible from
// behind. Texture coordinates are affine in the map-frame point:
// u = tu·p + u0, v = tv·p + v0 (texels of level 0). Repeating textures
// (surfaces, furniture) are mapped at a fixed physical scale; object and door
// textures are clamped and cover their face exactly.
//
// Thread-safety: a built Scene is immutable; share it freely.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "tools/sim/render/appearance.h"
#include "tools/sim/render/geometry3d.h"
#include "tools/sim/render/texture.h"
#include "tools/sim/world/world.h"

namespace avs::sim::render {

enum class SurfaceKind : uint8_t { kFloor, kCeiling, kWall, kDoor, kFurniture, kObject };

// What a pixel shows, as stored in a surface-id image: kind and the index of
// the room (floor, ceiling), wall, door, furniture or object in the World's
// lists. Lintels over doors count as walls of index −1 − door. Background is
// kNoSurface.
inline constexpr int32_t kNoSurface = -1;
constexpr int32_t EncodeSurfaceId(SurfaceKind kind, int index) {
  return (static_cast<int32_t>(kind) << 24) | (index & 0xFFFFFF);
}
constexpr SurfaceKind SurfaceIdKind(int32_t id) { return static_cast<SurfaceKind>(id >> 24); }
constexpr int SurfaceIdIndex(int32_t id) {
  const int raw = id & 0xFFFFFF;
  return raw >= 0x800000 ? raw - 0x1000000 : raw;  // sign-extend 24 bits
}

inline constexpr int kMaxPolygonVertices = 4;

struct ScenePolygon {
  std::array<Vec3, kMaxPolygonVertices> vertices;  // map frame, a convex planar polygon
  int num_vertices = 0;
  Vec3 normal;          // unit, map frame; the side the polygon is seen from
  double offset = 0.0;  // Dot(normal, p) for every point p on the polygon
  Vec3 tu;              // u = Dot(tu, p) + u0
  double u0 = 0.0;
  Vec3 tv;              // v = Dot(tv, p) + v0
  double v0 = 0.0;
  int texture = -1;     // index into Scene::textures
  bool repeat = true;   // texture wraps (power-of-two) or clamps at its edges
  int door = -1;        // >= 0: a door leaf, drawn only while that door is closed
  int32_t surface_id = kNoSurface;
  Vec3 center;          // bounding sphere
  double radius = 0.0;
};

struct Scene {
  std::string world_name;
  int door_count = 0;
  int object_count = 0;
  std::vector<std::shared_ptr<const Texture>> textures;
  std::vector<ScenePolygon> polygons;
  std::vector<RoomLook> room_looks;  // by room index
};

// Builds the scene of `world`. Deterministic: the same world gives the same
// scene. InvalidArgument if the world has no rooms.
absl::StatusOr<Scene> BuildScene(const sim::World& world);

}  // namespace avs::sim::render
