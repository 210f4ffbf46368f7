// Simulated depth camera, Kinect-like (DESIGN.md §6): 640×480 over 57° × 43°,
// 0.5–4 m, 10 Hz, rendered from the same scene as the RGB camera
// (renderer.h), downsampled to a grid of 3-D points for mapping (DESIGN.md §3:
// DepthPoints, packed float32 xyz + sensor pose).
//
// Range semantics: "range" is the depth z along the optical axis, which is what
// a structured-light sensor measures and limits. A reading outside
// [range_min_m, range_max_m] is dropped from the points; in depth images it is
// −inf (closer than the minimum) or +inf (beyond the maximum, or no surface),
// following the laser's REP-117 convention.
//
// Noise: optional Gaussian depth noise with a standard deviation growing with
// the square of depth, σ(z) = noise_stddev_per_m2 · z² (Khoshelham & Elberink
// 2012 model the Kinect's random error this way; ≈1.5 mm/m² fits their data),
// applied before the range check, so noisy readings near the limits may drop.
// A point keeps its pixel's ray: its xyz scale with the noisy depth.
//
// Points: the pixels (stride·i, stride·j) of the full image, rendered directly
// at that resolution (CameraIntrinsics::Subsampled samples exactly those
// pixels), in camera_optical.
//
// Determinism: at construction the seed fills a table of 65 536 standard-normal
// draws (std::normal_distribution over std::mt19937_64) and seeds a SplitMix64
// stream (texture.h Rng) that picks table entries, 16 bits per sample: iid
// draws from a fine empirical Gaussian at about a nanosecond each. The same
// seed, world, doors and poses give the same frames. Not thread-safe (owns its
// RNG); use one per simulated robot.
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "opencv2/core.hpp"
#include "tools/sim/render/camera.h"
#include "tools/sim/render/renderer.h"
#include "tools/sim/render/texture.h"

namespace avs::sim::render {

struct DepthCameraOptions {
  CameraIntrinsics intrinsics = DefaultDepthIntrinsics();
  double range_min_m = 0.5;
  double range_max_m = 4.0;
  double rate_hz = 10.0;
  int point_stride_px = 8;            // every 8th pixel in both directions: 80 × 60 points at most
  double noise_stddev_per_m2 = 0.0;   // σ(z) = k·z²; 0 = noise-free; Kinect ≈ 0.0015
  // Where the camera sits on the base when it is not on the pan-tilt unit: on
  // the mast at 1.0 m, looking 20° down, so it sees the floor from ≈1.3 m out
  // and table tops (what the laser misses, tools/sim/README.md).
  FixedMount mount{{0.10, 0.0, 1.0}, 0.0, 20.0 * kDegToRad};
  // OK if the intrinsics are valid, 0 <= range_min < range_max finite,
  // rate > 0, stride in [1, 64], noise >= 0.
  absl::Status Validate() const;
};

// A downsampled depth frame as 3-D points in camera_optical, with the sensor
// pose (map frame) at capture time.
struct DepthPoints {
  Rigid3 X_map_optical;
  std::vector<float> xyz_optical_m;  // packed x, y, z per point
  size_t size() const { return xyz_optical_m.size() / 3; }
  Vec3 PointOptical(size_t i) const {
    return {xyz_optical_m[3 * i], xyz_optical_m[3 * i + 1], xyz_optical_m[3 * i + 2]};
  }
  Vec3 PointMap(size_t i) const { return X_map_optical * PointOptical(i); }
};

// All points of `points` in the map frame.
std::vector<Vec3> PointsInMap(const DepthPoints& points);

class DepthCamera {
 public:
  static absl::StatusOr<DepthCamera> Create(const DepthCameraOptions& options, uint64_t seed);

  // The camera's pose with the robot at X_map_base on the fixed mount.
  absl::StatusOr<Rigid3> PoseOnBase(const sim::Pose2& X_map_base) const;

  // Points of one frame seen from X_map_optical (e.g. PoseOnBase, or a pan-tilt
  // pose). `out` is reused (no allocation once sized).
  absl::Status CapturePoints(Renderer& renderer, const sim::World& world, const Rigid3& X_map_optical,
                             DepthPoints* out);
  // The full-resolution depth image (CV_32FC1, metres, ±inf outside the range)
  // with the same noise model.
  absl::Status CaptureImage(Renderer& renderer, const sim::World& world, const Rigid3& X_map_optical,
                            cv::Mat* depth_m);

  const DepthCameraOptions& options() const { return options_; }
  double period_s() const { return 1.0 / options_.rate_hz; }
  // The camera that renders the points (the subsampled grid).
  CameraIntrinsics point_intrinsics() const { return options_.intrinsics.Subsampled(options_.point_stride_px); }

 private:
  DepthCamera(const DepthCameraOptions& options, uint64_t seed);
  float Noisy(float z);

  DepthCameraOptions options_;
  std::vector<float> normal_table_;  // kNormalTableSize standard-normal draws
  Rng rng_;
  uint64_t bits_ = 0;  // unused 16-bit table indices left from the last rng_ draw
  int bits_left_ = 0;
};

}  // namespace avs::sim::render
