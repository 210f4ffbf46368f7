// Renders a sim::World as the robot's cameras see it: colour images (BGR),
// depth images and surface-id images, from the world's Scene (scene.h).
//
// Method: a z-buffer rasterizer of convex planar polygons. Each polygon is
// culled (closed-door test, back-face test, bounding sphere against the view
// frustum), clipped in the camera frame against the near plane and a guard band
// one image wide, and filled span by span with pixel centres at integer
// coordinates (camera.h). Visible polygons are drawn front to back (by the
// nearest point of their bounding spheres) so hidden pixels mostly fail the
// depth test before being shaded. 1/z, u/z and v/z are affine in the pixel
// coordinates of a planar polygon, so they come straight from the polygon's
// plane and texture axes: depth is exact at every pixel; texture coordinates
// are exact (perspective-correct) every 8 pixels along a span and linear in
// between (sub-texel error). Textures are sampled nearest at the mip level
// whose texels best match the pixel footprint (from the exact screen-space
// derivatives of u and v at each 8-pixel segment), which keeps distant and
// oblique surfaces free of aliasing shimmer and makes image features stable.
//
// Shading (deliberately simple and static, so features do not flicker): a
// colour is texel × FaceShade(normal) × DistanceFalloff(depth), with
// FaceShade = ambient + (1 − ambient)·(½ + ½·n·l) for a fixed light direction
// l (half-Lambert) and DistanceFalloff = 1 / (1 + k·depth²); both are
// quantised to 1/256.
//
// Door states are read from the World passed to each call, which must be the
// world the renderer was created from (same name, door and object counts;
// otherwise FailedPrecondition). Output images are (re)allocated to the camera's
// size. Nothing reads a clock; output is a pure function of world, doors and
// camera.
//
// Thread-safety: a Renderer owns scratch buffers; use one per thread. The Scene
// is immutable and may be shared.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "opencv2/core.hpp"
#include "tools/sim/render/camera.h"
#include "tools/sim/render/scene.h"
#include "tools/sim/world/world.h"

namespace avs::sim::render {

struct ShadingOptions {
  // Towards the light, map frame (normalised on use).
  Vec3 light_direction_map{0.3, 0.5, 0.81};
  double ambient = 0.35;           // [0, 1]
  double falloff_per_m2 = 0.004;   // k in 1 / (1 + k·depth²); 0 = none
  std::array<int, 3> background_rgb{0, 0, 0};  // where no surface is hit
  double near_clip_m = 0.02;       // surfaces closer than this are not drawn
  // OK if the light direction is finite and non-zero, ambient in [0, 1],
  // falloff >= 0, colours in [0, 255], near clip in (0, 1].
  absl::Status Validate() const;
};

// The shading factors the renderer applies (exposed for tests and tools).
double FaceShade(const ShadingOptions& shading, Vec3 normal_map);
double DistanceFalloff(const ShadingOptions& shading, double depth_m);

class Renderer {
 public:
  // Builds the scene of `world`. InvalidArgument for invalid shading options.
  static absl::StatusOr<Renderer> Create(const sim::World& world, const ShadingOptions& shading = {});

  // Colour image (CV_8UC3, BGR) of what `camera` sees; optionally the surface
  // id of every pixel (CV_32SC1, EncodeSurfaceId or kNoSurface).
  absl::Status RenderColor(const sim::World& world, const PinholeCamera& camera, cv::Mat* bgr,
                           cv::Mat* surface_ids = nullptr);
  // Depth image (CV_32FC1): z in camera_optical (metres) of the nearest
  // surface, +inf where no surface is hit. No range limits, no noise (see
  // depth_camera.h for the sensor model).
  absl::Status RenderDepth(const sim::World& world, const PinholeCamera& camera, cv::Mat* depth_m);
  // Inverse depth (1/z, 0 where nothing) of every pixel, row-major, valid until
  // the next call: the raw z-buffer, for sensor models that post-process it.
  absl::StatusOr<const std::vector<float>*> RenderInverseDepth(const sim::World& world, const PinholeCamera& camera);

  const Scene& scene() const { return scene_; }
  const ShadingOptions& shading() const { return shading_; }

 private:
  Renderer(Scene scene, const ShadingOptions& shading);
  absl::Status Check(const sim::World& world, const PinholeCamera& camera) const;
  // Fills inv_depth_ (and colour / ids when given).
  void Rasterize(const sim::World& world, const PinholeCamera& camera, cv::Mat* bgr, cv::Mat* ids);

  Scene scene_;
  ShadingOptions shading_;
  std::vector<uint16_t> face_shade_q8_;  // per polygon, 0..256
  std::vector<uint16_t> falloff_q8_;     // by depth, kFalloffStepsPerM per metre
  std::vector<float> inv_depth_;
  struct VisiblePolygon {
    float key;  // distance to the nearest point of the bounding sphere
    uint32_t index;
  };
  std::vector<VisiblePolygon> visible_;
};

}  // namespace avs::sim::render
