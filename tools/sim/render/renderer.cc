#include "tools/sim/render/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "absl/strings/str_cat.h"
#include "onboard/common/status_macros.h"

namespace avs::sim::render {
namespace {

constexpr int kFalloffStepsPerM = 16;
constexpr int kFalloffSteps = 64 * kFalloffStepsPerM;  // beyond 64 m the last entry
constexpr int kMaxClipVertices = kMaxPolygonVertices + 6;
constexpr int kMaxMipLevels = 16;

int Q8(double f) { return static_cast<int>(std::lround(std::clamp(f, 0.0, 1.0) * 256.0)); }

inline int FloorToInt(float x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<float>(i) ? 1 : 0);
}

// floor(log2(x)) for a positive normal float, from its exponent bits.
inline int FloorLog2(float x) {
  uint32_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return static_cast<int>((bits >> 23) & 0xff) - 127;
}

struct ClipVertex {
  double x, y, z;
};

// Half-space a·x + b·y + c·z + d >= 0 in camera_optical.
struct ClipPlane {
  double a, b, c, d;
  double Eval(const ClipVertex& v) const { return a * v.x + b * v.y + c * v.z + d; }
};

// Sutherland–Hodgman: clips `in` (n vertices) against one plane into `out`.
int ClipAgainst(const ClipPlane& plane, const ClipVertex* in, int n, ClipVertex* out) {
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const ClipVertex& p = in[i];
    const ClipVertex& q = in[(i + 1) % n];
    const double dp = plane.Eval(p), dq = plane.Eval(q);
    if (dp >= 0) out[m++] = p;
    if ((dp >= 0) != (dq >= 0)) {
      const double t = dp / (dp - dq);
      out[m++] = {p.x + t * (q.x - p.x), p.y + t * (q.y - p.y), p.z + t * (q.z - p.z)};
    }
  }
  return m;
}

struct MipLevelView {
  const uint32_t* texels = nullptr;
  int width = 0;
  int height = 0;
};

// Per-polygon setup for the span loop: affine functions of pixel coordinates
// (i, j): W = 1/z, U = u/z, V = v/z.
struct SpanSetup {
  double Wi, Wj, W0;
  double Ui, Uj, U0;
  double Vi, Vj, V0;
  const MipLevelView* levels;
  int max_level;
  int shade_q8;
  int32_t surface_id;
};

struct Targets {
  int width = 0;
  int height = 0;
  float* inv_depth = nullptr;
  uint8_t* bgr = nullptr;  // row stride 3·width (continuous Mat)
  int32_t* ids = nullptr;
  const uint16_t* falloff_q8 = nullptr;
};

// Pixels between exact perspective divisions: u and v are exact at every
// kSegmentPx-th pixel of a span and linear in between (sub-texel error), the
// mip level and the distance falloff are taken once per segment. Depth (1/z)
// is exact at every pixel.
constexpr int kSegmentPx = 8;

template <bool kRepeat>
inline uint32_t Fetch(const MipLevelView& L, int level, float u, float v) {
  int iu = FloorToInt(u) >> level, iv = FloorToInt(v) >> level;
  if constexpr (kRepeat) {
    iu &= L.width - 1;
    iv &= L.height - 1;
  } else {
    iu = std::clamp(iu, 0, L.width - 1);
    iv = std::clamp(iv, 0, L.height - 1);
  }
  return L.texels[static_cast<size_t>(iv) * static_cast<size_t>(L.width) + static_cast<size_t>(iu)];
}

// Depth only: the z-buffer (and ids).
void FillSpanDepth(const SpanSetup& s, const Targets& t, int j, int i0, int i1) {
  float* zrow = t.inv_depth + static_cast<size_t>(j) * static_cast<size_t>(t.width);
  int32_t* idrow = t.ids ? t.ids + static_cast<size_t>(j) * static_cast<size_t>(t.width) : nullptr;
  const double Wrow = s.Wj * j + s.W0;
  for (int i = i0; i <= i1; ++i) {
    const float w = static_cast<float>(Wrow + s.Wi * i);
    if (!(w > zrow[i])) continue;
    zrow[i] = w;
    if (idrow) idrow[i] = s.surface_id;
  }
}

template <bool kRepeat>
void FillSpanColor(const SpanSetup& s, const Targets& t, int j, int i0, int i1) {
  float* zrow = t.inv_depth + static_cast<size_t>(j) * static_cast<size_t>(t.width);
  int32_t* idrow = t.ids ? t.ids + static_cast<size_t>(j) * static_cast<size_t>(t.width) : nullptr;
  uint8_t* crow = t.bgr + 3 * static_cast<size_t>(j) * static_cast<size_t>(t.width);
  const double Wrow = s.Wj * j + s.W0, Urow = s.Uj * j + s.U0, Vrow = s.Vj * j + s.V0;
  auto exact = [&](int i, double* z, double* u, double* v) {
    *z = 1.0 / (Wrow + s.Wi * i);
    *u = (Urow + s.Ui * i) * *z;
    *v = (Vrow + s.Vi * i) * *z;
  };
  double z0, u0, v0;
  exact(i0, &z0, &u0, &v0);
  for (int i = i0;;) {
    const int ie = std::min(i + kSegmentPx, i1);
    double z1 = z0, u1 = u0, v1 = v0;
    if (ie > i) exact(ie, &z1, &u1, &v1);
    const bool last = ie == i1;
    const int steps = ie - i, count = last ? steps + 1 : steps;
    // Footprint of a pixel in texels from the exact screen-space derivatives of
    // (u, v) at the segment start; the mip level is ≈ round(log2 ρ).
    const float dudi = static_cast<float>((s.Ui - u0 * s.Wi) * z0), dvdi = static_cast<float>((s.Vi - v0 * s.Wi) * z0);
    const float dudj = static_cast<float>((s.Uj - u0 * s.Wj) * z0), dvdj = static_cast<float>((s.Vj - v0 * s.Wj) * z0);
    const float rho2 = std::max(dudi * dudi + dvdi * dvdi, dudj * dudj + dvdj * dvdj);
    const int level = std::min(rho2 > 0.5f ? (FloorLog2(2.0f * rho2) >> 1) : 0, s.max_level);
    const MipLevelView& L = s.levels[level];
    const int zq = std::min(static_cast<int>(z0 * kFalloffStepsPerM), kFalloffSteps - 1);
    const uint32_t shade = static_cast<uint32_t>(s.shade_q8 * t.falloff_q8[zq]) >> 8;
    const float du = steps > 0 ? static_cast<float>((u1 - u0) / steps) : 0.0f;
    const float dv = steps > 0 ? static_cast<float>((v1 - v0) / steps) : 0.0f;
    float u = static_cast<float>(u0), v = static_cast<float>(v0);
    for (int k = 0; k < count; ++k, u += du, v += dv) {
      const int px = i + k;
      const float w = static_cast<float>(Wrow + s.Wi * px);
      if (!(w > zrow[px])) continue;
      zrow[px] = w;
      if (idrow) idrow[px] = s.surface_id;
      const uint32_t texel = Fetch<kRepeat>(L, level, u, v);
      uint8_t* out = crow + 3 * px;
      out[0] = static_cast<uint8_t>(((texel & 0xff) * shade) >> 8);
      out[1] = static_cast<uint8_t>((((texel >> 8) & 0xff) * shade) >> 8);
      out[2] = static_cast<uint8_t>((((texel >> 16) & 0xff) * shade) >> 8);
    }
    if (last) break;
    i = ie, z0 = z1, u0 = u1, v0 = v1;
  }
}

}  // namespace

absl::Status ShadingOptions::Validate() const {
  if (!IsFinite(light_direction_map) || Norm(light_direction_map) < 1e-9) {
    return absl::InvalidArgumentError("shading: light direction must be finite and non-zero");
  }
  if (!(ambient >= 0 && ambient <= 1)) return absl::InvalidArgumentError("shading: ambient must be in [0, 1]");
  if (!(falloff_per_m2 >= 0 && std::isfinite(falloff_per_m2))) {
    return absl::InvalidArgumentError("shading: falloff_per_m2 must be finite and >= 0");
  }
  for (int c : background_rgb) {
    if (c < 0 || c > 255) return absl::InvalidArgumentError("shading: background colour components must be 0..255");
  }
  if (!(near_clip_m > 0 && near_clip_m <= 1)) return absl::InvalidArgumentError("shading: near_clip_m must be in (0, 1]");
  return absl::OkStatus();
}

double FaceShade(const ShadingOptions& shading, Vec3 normal_map) {
  const double nl = Dot(Normalized(normal_map), Normalized(shading.light_direction_map));
  return shading.ambient + (1.0 - shading.ambient) * (0.5 + 0.5 * nl);
}

double DistanceFalloff(const ShadingOptions& shading, double depth_m) {
  return 1.0 / (1.0 + shading.falloff_per_m2 * depth_m * depth_m);
}

absl::StatusOr<Renderer> Renderer::Create(const sim::World& world, const ShadingOptions& shading) {
  AVS_RETURN_IF_ERROR(shading.Validate());
  AVS_ASSIGN_OR_RETURN(Scene scene, BuildScene(world));
  return Renderer(std::move(scene), shading);
}

Renderer::Renderer(Scene scene, const ShadingOptions& shading) : scene_(std::move(scene)), shading_(shading) {
  face_shade_q8_.reserve(scene_.polygons.size());
  for (const ScenePolygon& p : scene_.polygons) face_shade_q8_.push_back(static_cast<uint16_t>(Q8(FaceShade(shading_, p.normal))));
  falloff_q8_.resize(kFalloffSteps);
  for (int k = 0; k < kFalloffSteps; ++k) {
    const double z = (k + 0.5) / kFalloffStepsPerM;  // the middle of the step
    falloff_q8_[static_cast<size_t>(k)] = static_cast<uint16_t>(Q8(DistanceFalloff(shading_, z)));
  }
}

absl::Status Renderer::Check(const sim::World& world, const PinholeCamera& camera) const {
  if (world.name() != scene_.world_name || static_cast<int>(world.doors().size()) != scene_.door_count ||
      static_cast<int>(world.objects().size()) != scene_.object_count) {
    return absl::FailedPreconditionError(absl::StrCat("renderer was built for world '", scene_.world_name, "' (",
                                                      scene_.door_count, " doors, ", scene_.object_count,
                                                      " objects), asked to render world '", world.name(), "' (",
                                                      world.doors().size(), " doors, ", world.objects().size(),
                                                      " objects)"));
  }
  AVS_RETURN_IF_ERROR(camera.intrinsics().Validate());
  return ValidatePose(camera.X_map_optical());
}

void Renderer::Rasterize(const sim::World& world, const PinholeCamera& camera, cv::Mat* bgr, cv::Mat* ids) {
  const CameraIntrinsics& K = camera.intrinsics();
  const int W = K.width_px, H = K.height_px;
  inv_depth_.assign(static_cast<size_t>(W) * static_cast<size_t>(H), 0.0f);
  Targets t;
  t.width = W;
  t.height = H;
  t.inv_depth = inv_depth_.data();
  t.falloff_q8 = falloff_q8_.data();
  if (bgr) {
    bgr->create(H, W, CV_8UC3);  // every pixel is written: by a surface or, at the end, the background
    t.bgr = bgr->ptr<uint8_t>();
  }
  if (ids) {
    ids->create(H, W, CV_32SC1);
    ids->setTo(cv::Scalar(kNoSurface));
    t.ids = ids->ptr<int32_t>();
  }

  const Rigid3& X_om = camera.X_optical_map();
  const Vec3 cam = camera.position_map();
  const double fx = K.fx, fy = K.fy, cx = K.cx, cy = K.cy;
  const double near = shading_.near_clip_m;
  // Clip planes: near, and a guard band one image wide around the image.
  const double gx = W, gy = H;
  const ClipPlane clip[] = {
      {0, 0, 1, -near},
      {fx, 0, cx + 0.5 + gx, 0},
      {-fx, 0, W - 0.5 + gx - cx, 0},
      {0, fy, cy + 0.5 + gy, 0},
      {0, -fy, H - 0.5 + gy - cy, 0},
  };
  // Frustum side planes through the image edges (unit normals, inside >= 0).
  ClipPlane frustum[4] = {
      {fx, 0, cx + 0.5, 0}, {-fx, 0, W - 0.5 - cx, 0}, {0, fy, cy + 0.5, 0}, {0, -fy, H - 0.5 - cy, 0}};
  for (ClipPlane& p : frustum) {
    const double n = std::sqrt(p.a * p.a + p.b * p.b + p.c * p.c);
    p.a /= n, p.b /= n, p.c /= n;
  }

  std::array<MipLevelView, kMaxMipLevels> levels_storage;
  const Texture* bound_texture = nullptr;

  // Cull (closed doors, back faces, frustum), then draw front to back by the
  // nearest point of each polygon's bounding sphere, so that hidden pixels
  // mostly fail the cheap depth test instead of being shaded and overwritten.
  visible_.clear();
  for (size_t pi = 0; pi < scene_.polygons.size(); ++pi) {
    const ScenePolygon& poly = scene_.polygons[pi];
    if (poly.door >= 0 && world.door_open(poly.door)) continue;
    const double side = Dot(poly.normal, cam) - poly.offset;  // > 0: camera in front
    if (!(side > 1e-9)) continue;
    const Vec3 c = X_om * poly.center;
    if (c.z < near - poly.radius) continue;
    bool outside = false;
    for (const ClipPlane& p : frustum) {
      if (p.a * c.x + p.b * c.y + p.c * c.z < -poly.radius) {
        outside = true;
        break;
      }
    }
    if (outside) continue;
    visible_.push_back({static_cast<float>(Norm(c) - poly.radius), static_cast<uint32_t>(pi)});
  }
  std::sort(visible_.begin(), visible_.end(), [](const VisiblePolygon& a, const VisiblePolygon& b) {
    return a.key < b.key || (a.key == b.key && a.index < b.index);
  });

  for (const VisiblePolygon& vis : visible_) {
    const size_t pi = vis.index;
    const ScenePolygon& poly = scene_.polygons[pi];

    // Vertices in camera_optical, clipped.
    ClipVertex buf_a[kMaxClipVertices], buf_b[kMaxClipVertices];
    int n = poly.num_vertices;
    for (int k = 0; k < n; ++k) {
      const Vec3 v = X_om * poly.vertices[static_cast<size_t>(k)];
      buf_a[k] = {v.x, v.y, v.z};
    }
    ClipVertex* in = buf_a;
    ClipVertex* out = buf_b;
    for (const ClipPlane& plane : clip) {
      bool all_inside = true;
      for (int k = 0; k < n && all_inside; ++k) all_inside = plane.Eval(in[k]) >= 0;
      if (all_inside) continue;
      n = ClipAgainst(plane, in, n, out);
      std::swap(in, out);
      if (n < 3) break;
    }
    if (n < 3) continue;

    // Screen-space vertices and the polygon's row range.
    double sx[kMaxClipVertices], sy[kMaxClipVertices];
    double ymin = std::numeric_limits<double>::infinity(), ymax = -ymin;
    for (int k = 0; k < n; ++k) {
      sx[k] = fx * in[k].x / in[k].z + cx;
      sy[k] = fy * in[k].y / in[k].z + cy;
      ymin = std::min(ymin, sy[k]);
      ymax = std::max(ymax, sy[k]);
    }
    const int j0 = std::max(0, static_cast<int>(std::ceil(ymin)));
    const int j1 = std::min(H - 1, static_cast<int>(std::ceil(ymax)) - 1);
    if (j0 > j1) continue;

    // Plane and texture axes in camera_optical: n_c·P = d_c; u = tu_c·P + ku.
    const Vec3 n_c = X_om.Rotate(poly.normal);
    const double d_c = poly.offset - Dot(poly.normal, cam);
    SpanSetup s{};
    s.Wi = n_c.x / (fx * d_c);
    s.Wj = n_c.y / (fy * d_c);
    s.W0 = (n_c.z - n_c.x * cx / fx - n_c.y * cy / fy) / d_c;
    s.surface_id = poly.surface_id;
    s.shade_q8 = face_shade_q8_[pi];
    const bool color = bgr != nullptr;
    if (color) {
      const Texture& tex = *scene_.textures[static_cast<size_t>(poly.texture)];
      if (&tex != bound_texture) {
        bound_texture = &tex;
        const int nl = std::min(tex.num_levels(), kMaxMipLevels);
        for (int l = 0; l < nl; ++l) {
          const Texture::Level& L = tex.level(l);
          levels_storage[static_cast<size_t>(l)] = {L.texels.data(), L.width, L.height};
        }
      }
      s.levels = levels_storage.data();
      s.max_level = std::min(tex.num_levels(), kMaxMipLevels) - 1;
      double ku = Dot(poly.tu, cam) + poly.u0, kv = Dot(poly.tv, cam) + poly.v0;
      if (poly.repeat) {  // shift by whole periods to keep |u|, |v| small near the polygon
        const double uc = Dot(poly.tu, poly.center) + poly.u0, vc = Dot(poly.tv, poly.center) + poly.v0;
        ku -= tex.width() * std::floor(uc / tex.width());
        kv -= tex.height() * std::floor(vc / tex.height());
      }
      const Vec3 tu_c = X_om.Rotate(poly.tu), tv_c = X_om.Rotate(poly.tv);
      s.Ui = tu_c.x / fx + ku * s.Wi;
      s.Uj = tu_c.y / fy + ku * s.Wj;
      s.U0 = tu_c.z - tu_c.x * cx / fx - tu_c.y * cy / fy + ku * s.W0;
      s.Vi = tv_c.x / fx + kv * s.Wi;
      s.Vj = tv_c.y / fy + kv * s.Wj;
      s.V0 = tv_c.z - tv_c.x * cx / fx - tv_c.y * cy / fy + kv * s.W0;
    }

    // Edges, top to bottom (a canonical direction, so shared edges of
    // neighbouring polygons give bit-identical crossings).
    struct Edge {
      double y_top, y_bottom, x_top, dxdy;
    };
    Edge edges[kMaxClipVertices];
    int num_edges = 0;
    for (int k = 0; k < n; ++k) {
      const int a = k, b = (k + 1) % n;
      if (sy[a] == sy[b]) continue;
      const int top = sy[a] < sy[b] ? a : b, bottom = top == a ? b : a;
      edges[num_edges++] = {sy[top], sy[bottom], sx[top], (sx[bottom] - sx[top]) / (sy[bottom] - sy[top])};
    }
    for (int j = j0; j <= j1; ++j) {
      double xl = std::numeric_limits<double>::infinity(), xr = -xl;
      for (int e = 0; e < num_edges; ++e) {
        const Edge& E = edges[e];
        if (j < E.y_top || j >= E.y_bottom) continue;
        const double x = E.x_top + (j - E.y_top) * E.dxdy;
        xl = std::min(xl, x);
        xr = std::max(xr, x);
      }
      if (!(xr > xl)) continue;
      const int i0 = std::max(0, static_cast<int>(std::ceil(xl)));
      const int i1 = std::min(W - 1, static_cast<int>(std::ceil(xr)) - 1);
      if (i0 > i1) continue;
      if (!color) {
        FillSpanDepth(s, t, j, i0, i1);
      } else if (poly.repeat) {
        FillSpanColor<true>(s, t, j, i0, i1);
      } else {
        FillSpanColor<false>(s, t, j, i0, i1);
      }
    }
  }
  if (bgr) {
    const uint8_t b = static_cast<uint8_t>(shading_.background_rgb[2]), g = static_cast<uint8_t>(shading_.background_rgb[1]),
                  r = static_cast<uint8_t>(shading_.background_rgb[0]);
    for (size_t k = 0; k < inv_depth_.size(); ++k) {
      if (inv_depth_[k] > 0) continue;
      t.bgr[3 * k] = b, t.bgr[3 * k + 1] = g, t.bgr[3 * k + 2] = r;
    }
  }
}

absl::Status Renderer::RenderColor(const sim::World& world, const PinholeCamera& camera, cv::Mat* bgr,
                                   cv::Mat* surface_ids) {
  if (bgr == nullptr) return absl::InvalidArgumentError("RenderColor: no output image");
  AVS_RETURN_IF_ERROR(Check(world, camera));
  Rasterize(world, camera, bgr, surface_ids);
  return absl::OkStatus();
}

absl::StatusOr<const std::vector<float>*> Renderer::RenderInverseDepth(const sim::World& world,
                                                                     const PinholeCamera& camera) {
  AVS_RETURN_IF_ERROR(Check(world, camera));
  Rasterize(world, camera, nullptr, nullptr);
  return &inv_depth_;
}

absl::Status Renderer::RenderDepth(const sim::World& world, const PinholeCamera& camera, cv::Mat* depth_m) {
  if (depth_m == nullptr) return absl::InvalidArgumentError("RenderDepth: no output image");
  AVS_ASSIGN_OR_RETURN(const std::vector<float>* inv, RenderInverseDepth(world, camera));
  const CameraIntrinsics& K = camera.intrinsics();
  depth_m->create(K.height_px, K.width_px, CV_32FC1);
  float* out = depth_m->ptr<float>();
  const float inf = std::numeric_limits<float>::infinity();
  for (size_t k = 0; k < inv->size(); ++k) out[k] = (*inv)[k] > 0 ? 1.0f / (*inv)[k] : inf;
  return absl::OkStatus();
}

}  // namespace avs::sim::render
