#include "tools/sim/render/scene.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "absl/strings/str_cat.h"
#include "tools/sim/render/label_texture.h"

namespace avs::sim::render {
namespace {

using sim::Furniture;
using sim::FurnitureType;
using sim::Object;
using sim::Pose2;
using sim::Vec2;

constexpr Vec3 kUp{0, 0, 1};
constexpr double kSurfaceTexelsPerM = kSurfaceTexturePx / kSurfaceTextureMetres;

Vec3 Lift(Vec2 p, double z) { return {p.x, p.y, z}; }

class SceneBuilder {
 public:
  explicit SceneBuilder(Scene* scene) : scene_(scene) {}

  int AddTexture(std::shared_ptr<const Texture> texture) {
    scene_->textures.push_back(std::move(texture));
    return static_cast<int>(scene_->textures.size()) - 1;
  }
  int AddTexture(const cv::Mat& bgr) { return AddTexture(std::make_shared<const Texture>(bgr)); }

  // A rectangle seen from the front as an image: top-left corner `o`, `r` the
  // full top edge (left to right), `d` the full left edge (top to bottom). Its
  // normal is d × r. Texture coordinates start at (u_start, v_start) at `o`
  // and grow by u_scale, v_scale texels per metre along r and d.
  void AddFace(Vec3 o, Vec3 r, Vec3 d, int texture, bool repeat, double u_scale, double v_scale, int32_t surface_id,
               int door = -1, double u_start = 0.0, double v_start = 0.0) {
    const double r_len = Norm(r), d_len = Norm(d);
    if (r_len < 1e-9 || d_len < 1e-9) return;
    ScenePolygon poly;
    poly.vertices = {o, o + r, o + r + d, o + d};
    poly.num_vertices = 4;
    poly.normal = Normalized(Cross(d, r));
    const Vec3 r_hat = (1.0 / r_len) * r, d_hat = (1.0 / d_len) * d;
    poly.tu = u_scale * r_hat;
    poly.u0 = u_start - u_scale * Dot(r_hat, o);
    poly.tv = v_scale * d_hat;
    poly.v0 = v_start - v_scale * Dot(d_hat, o);
    Finish(poly, texture, repeat, surface_id, door);
  }

  // A convex polygon with normal `normal` and texture axes tu, tv (texels per
  // metre, map frame) through the origin.
  void AddPolygon(const std::vector<Vec3>& vertices, Vec3 normal, Vec3 tu, Vec3 tv, int texture, int32_t surface_id) {
    ScenePolygon poly;
    poly.num_vertices = static_cast<int>(vertices.size());
    for (size_t i = 0; i < vertices.size(); ++i) poly.vertices[i] = vertices[i];
    poly.normal = normal;
    poly.tu = tu;
    poly.tv = tv;
    Finish(poly, texture, /*repeat=*/true, surface_id, -1);
  }

  // An oriented box (footprint pose, extents, heights) with one texture per
  // face, as chosen by `face_texture(face) -> {texture, repeat, u_scale, v_scale}`.
  template <typename FaceMaterial>
  void AddBox(const Pose2& X_map_box, double sx, double sy, double z0, double z1, int32_t surface_id,
              FaceMaterial&& face_texture) {
    const Vec3 ex{std::cos(X_map_box.yaw_rad), std::sin(X_map_box.yaw_rad), 0};
    const Vec3 ey{-ex.y, ex.x, 0};
    const Vec3 c = Lift(X_map_box.p, 0);
    const double hx = 0.5 * sx, hy = 0.5 * sy, h = z1 - z0;
    struct FaceGeom {
      ObjectFace face;
      Vec3 o, r, d;
    };
    const FaceGeom faces[] = {
        {ObjectFace::kFront, c - hx * ex - hy * ey + z1 * kUp, 2 * hx * ex, -h * kUp},
        {ObjectFace::kBack, c + hx * ex + hy * ey + z1 * kUp, -2 * hx * ex, -h * kUp},
        {ObjectFace::kLeft, c - hx * ex + hy * ey + z1 * kUp, -2 * hy * ey, -h * kUp},
        {ObjectFace::kRight, c + hx * ex - hy * ey + z1 * kUp, 2 * hy * ey, -h * kUp},
        {ObjectFace::kTop, c - hx * ex + hy * ey + z1 * kUp, 2 * hx * ex, -2 * hy * ey},
        {ObjectFace::kBottom, c - hx * ex - hy * ey + z0 * kUp, 2 * hx * ex, 2 * hy * ey},
    };
    for (const FaceGeom& f : faces) {
      if (f.face == ObjectFace::kBottom && z0 <= 1e-6) continue;  // resting on the floor: never visible
      const auto [texture, repeat, u_scale, v_scale] = face_texture(f.face, Norm(f.r), Norm(f.d));
      AddFace(f.o, f.r, f.d, texture, repeat, u_scale, v_scale, surface_id);
    }
  }

 private:
  void Finish(ScenePolygon& poly, int texture, bool repeat, int32_t surface_id, int door) {
    poly.offset = Dot(poly.normal, poly.vertices[0]);
    poly.texture = texture;
    poly.repeat = repeat;
    poly.surface_id = surface_id;
    poly.door = door;
    Vec3 c;
    for (int i = 0; i < poly.num_vertices; ++i) c = c + poly.vertices[static_cast<size_t>(i)];
    poly.center = (1.0 / poly.num_vertices) * c;
    for (int i = 0; i < poly.num_vertices; ++i) {
      poly.radius = std::max(poly.radius, Norm(poly.vertices[static_cast<size_t>(i)] - poly.center));
    }
    scene_->polygons.push_back(poly);
  }

  Scene* scene_;
};

struct Material {
  int texture;
  bool repeat;
  double u_scale;
  double v_scale;
};

// Shelves and bookcases as open-fronted carcasses, in the furniture frame.
std::vector<sim::Solid> CarcassSolids(const Furniture& f, int index) {
  const double sx = f.size_m[0], sy = f.size_m[1], sz = f.size_m[2];
  const double t = std::min({sim::kShelfBoardThicknessM, 0.25 * sx, 0.25 * sy});
  std::vector<sim::Solid> out;
  auto box = [&](Vec2 c_local, double bx, double by, double z0, double z1) {
    if (z1 > z0 && bx > 0 && by > 0) out.push_back({f.X_map_furniture * Pose2{c_local, 0.0}, bx, by, z0, z1});
  };
  box({-0.5 * sx + 0.5 * t, 0}, t, sy, 0, sz);  // sides
  box({0.5 * sx - 0.5 * t, 0}, t, sy, 0, sz);
  box({0, 0.5 * sy - 0.5 * t}, sx - 2 * t, t, 0, sz);  // back
  box({0, 0}, sx - 2 * t, sy, sz - t, sz);              // top
  const std::vector<sim::SupportSurface> levels = sim::FurnitureSupportSurfaces(f, index);
  bool plinth = false;
  for (const sim::SupportSurface& s : levels) {
    if (!std::isfinite(s.clearance_m)) continue;  // the top itself
    if (!plinth) {
      box({0, 0}, sx - 2 * t, sy, 0, s.z_m);  // the plinth under the first board
      plinth = true;
    } else {
      box({0, 0}, sx - 2 * t, sy, std::max(0.0, s.z_m - t), s.z_m);
    }
  }
  return out;
}

bool IsCarcass(FurnitureType type) { return type == FurnitureType::kShelf || type == FurnitureType::kBookcase; }

}  // namespace

absl::StatusOr<Scene> BuildScene(const sim::World& world) {
  if (world.rooms().empty()) return absl::InvalidArgumentError("cannot render a world without rooms");
  Scene scene;
  scene.world_name = world.name();
  scene.door_count = static_cast<int>(world.doors().size());
  scene.object_count = static_cast<int>(world.objects().size());
  SceneBuilder b(&scene);
  const double H = world.wall_height_m(), door_h = world.door_height_m();
  const double wall_v_scale = kSurfaceTexturePx / H;

  // ---- Rooms: floors, ceilings, and a wall texture per room.
  std::vector<int> wall_texture, floor_texture;
  const int ceiling_texture = b.AddTexture(CeilingTexture(SeedFromName(world.name())));
  const double ceiling_scale = kSurfaceTexturePx / kCeilingTextureMetres;
  for (size_t i = 0; i < world.rooms().size(); ++i) {
    const RoomLook look = DrawRoomLook(world, static_cast<int>(i));
    scene.room_looks.push_back(look);
    wall_texture.push_back(b.AddTexture(WallTexture(look, H)));
    floor_texture.push_back(b.AddTexture(FloorTexture(look)));
    const int32_t floor_id = EncodeSurfaceId(SurfaceKind::kFloor, static_cast<int>(i));
    const int32_t ceiling_id = EncodeSurfaceId(SurfaceKind::kCeiling, static_cast<int>(i));
    for (const sim::Triangle& tri : sim::Triangulate(world.rooms()[i].polygon)) {
      b.AddPolygon({Lift(tri[0], 0), Lift(tri[1], 0), Lift(tri[2], 0)}, kUp, {kSurfaceTexelsPerM, 0, 0},
                   {0, -kSurfaceTexelsPerM, 0}, floor_texture.back(), floor_id);
      b.AddPolygon({Lift(tri[2], H), Lift(tri[1], H), Lift(tri[0], H)}, -kUp, {ceiling_scale, 0, 0},
                   {0, ceiling_scale, 0}, ceiling_texture, ceiling_id);
    }
  }
  const int exterior_texture = b.AddTexture(ExteriorTexture());
  auto side_texture = [&](int room) { return room >= 0 ? wall_texture[static_cast<size_t>(room)] : exterior_texture; };

  // A vertical rectangle from a to b between heights z0 < z1, both sides: the
  // side facing left of a→b with texture tex_left, the other with tex_right.
  auto add_wall = [&](Vec2 a, Vec2 bb, double z0, double z1, int tex_left, int tex_right, int32_t id) {
    const Vec3 A = Lift(a, z1), B = Lift(bb, z1);
    const Vec3 down = -(z1 - z0) * kUp;
    const double v_start = (H - z1) * wall_v_scale;  // v continues the full-height wall texture
    b.AddFace(B, A - B, down, tex_left, true, kSurfaceTexelsPerM, wall_v_scale, id, -1, 0.0, v_start);
    b.AddFace(A, B - A, down, tex_right, true, kSurfaceTexelsPerM, wall_v_scale, id, -1, 0.0, v_start);
  };

  // ---- Walls.
  for (size_t i = 0; i < world.walls().size(); ++i) {
    const sim::Wall& w = world.walls()[i];
    add_wall(w.a, w.b, 0.0, H, side_texture(w.rooms[0]), side_texture(w.rooms[1]),
             EncodeSurfaceId(SurfaceKind::kWall, static_cast<int>(i)));
  }

  // ---- Doors: lintels and leaves.
  for (size_t k = 0; k < world.doors().size(); ++k) {
    const sim::Door& d = world.doors()[k];
    const Vec2 u = (1.0 / sim::Norm(d.jamb_b - d.jamb_a)) * (d.jamb_b - d.jamb_a);
    const Vec2 left{-u.y, u.x};
    const int room_left = world.RoomAt(d.center + 0.05 * left);
    const int room_right = world.RoomAt(d.center - 0.05 * left);
    if (door_h < H) {
      add_wall(d.jamb_a, d.jamb_b, door_h, H, side_texture(room_left), side_texture(room_right),
               EncodeSurfaceId(SurfaceKind::kWall, -1 - static_cast<int>(k)));
    }
    const int leaf = b.AddTexture(DoorTexture(SeedFromName(absl::StrCat(world.name(), "/", d.id))));
    const Texture& t = *scene.textures[static_cast<size_t>(leaf)];
    const double us = t.width() / d.width_m, vs = t.height() / door_h;
    const Vec3 A = Lift(d.jamb_a, door_h), B = Lift(d.jamb_b, door_h);
    const int32_t id = EncodeSurfaceId(SurfaceKind::kDoor, static_cast<int>(k));
    b.AddFace(B, A - B, -door_h * kUp, leaf, false, us, vs, id, static_cast<int>(k));
    b.AddFace(A, B - A, -door_h * kUp, leaf, false, us, vs, id, static_cast<int>(k));
  }

  // ---- Furniture.
  std::map<std::pair<FurnitureType, int>, int> furniture_textures;
  for (size_t k = 0; k < world.furniture().size(); ++k) {
    const Furniture& f = world.furniture()[k];
    const int variant = FurnitureVariant(world.name(), f.id);
    auto [it, fresh] = furniture_textures.try_emplace({f.type, variant}, -1);
    if (fresh) it->second = b.AddTexture(FurnitureTexture(f.type, variant));
    const Material m{it->second, true, kSurfaceTexelsPerM, kSurfaceTexelsPerM};
    const int32_t id = EncodeSurfaceId(SurfaceKind::kFurniture, static_cast<int>(k));
    const std::vector<sim::Solid> solids =
        IsCarcass(f.type) ? CarcassSolids(f, static_cast<int>(k)) : sim::FurnitureSolids(f);
    for (const sim::Solid& s : solids) {
      b.AddBox(s.X_map_solid, s.size_x_m, s.size_y_m, s.z_min_m, s.z_max_m, id,
               [&m](ObjectFace, double, double) { return m; });
    }
  }

  // ---- Objects.
  std::map<std::pair<sim::ObjectLabel, ObjectFace>, int> label_textures;
  for (size_t k = 0; k < world.objects().size(); ++k) {
    const Object& o = world.objects()[k];
    auto material = [&](ObjectFace face, double width_m, double height_m) {
      auto [it, fresh] = label_textures.try_emplace({o.label, face}, -1);
      if (fresh) it->second = b.AddTexture(LabelFaceTextureShared(o.label, face));
      const Texture& t = *scene.textures[static_cast<size_t>(it->second)];
      return Material{it->second, false, t.width() / width_m, t.height() / height_m};
    };
    b.AddBox(o.X_map_object, o.size_m[0], o.size_m[1], o.z_m, o.z_m + o.size_m[2],
             EncodeSurfaceId(SurfaceKind::kObject, static_cast<int>(k)), material);
  }
  return scene;
}

}  // namespace avs::sim::render
