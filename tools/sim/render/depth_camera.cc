#include "tools/sim/render/depth_camera.h"

#include <cmath>
#include <limits>
#include <random>

#include "onboard/common/status_macros.h"

namespace avs::sim::render {

absl::Status DepthCameraOptions::Validate() const {
  AVS_RETURN_IF_ERROR(intrinsics.Validate());
  if (!(std::isfinite(range_min_m) && std::isfinite(range_max_m) && range_min_m >= 0 && range_max_m > range_min_m)) {
    return absl::InvalidArgumentError("depth camera: need 0 <= range_min_m < range_max_m, both finite");
  }
  if (!(rate_hz > 0 && std::isfinite(rate_hz))) return absl::InvalidArgumentError("depth camera: rate_hz must be positive");
  if (point_stride_px < 1 || point_stride_px > 64) {
    return absl::InvalidArgumentError("depth camera: point_stride_px must be in [1, 64]");
  }
  if (!(noise_stddev_per_m2 >= 0 && std::isfinite(noise_stddev_per_m2))) {
    return absl::InvalidArgumentError("depth camera: noise_stddev_per_m2 must be finite and >= 0");
  }
  return absl::OkStatus();
}

std::vector<Vec3> PointsInMap(const DepthPoints& points) {
  std::vector<Vec3> out;
  out.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) out.push_back(points.PointMap(i));
  return out;
}

absl::StatusOr<DepthCamera> DepthCamera::Create(const DepthCameraOptions& options, uint64_t seed) {
  AVS_RETURN_IF_ERROR(options.Validate());
  return DepthCamera(options, seed);
}

namespace {
constexpr size_t kNormalTableSize = 1 << 16;
}  // namespace

DepthCamera::DepthCamera(const DepthCameraOptions& options, uint64_t seed) : options_(options), rng_(seed) {
  if (options_.noise_stddev_per_m2 <= 0) return;
  std::mt19937_64 engine(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  normal_table_.resize(kNormalTableSize);
  for (float& x : normal_table_) x = normal(engine);
}

absl::StatusOr<Rigid3> DepthCamera::PoseOnBase(const sim::Pose2& X_map_base) const {
  return FixedCameraPose(X_map_base, options_.mount);
}

float DepthCamera::Noisy(float z) {
  if (normal_table_.empty()) return z;
  if (bits_left_ == 0) bits_ = rng_.Next(), bits_left_ = 4;
  const float n = normal_table_[bits_ & (kNormalTableSize - 1)];
  bits_ >>= 16, --bits_left_;
  return z + static_cast<float>(options_.noise_stddev_per_m2) * z * z * n;
}

absl::Status DepthCamera::CapturePoints(Renderer& renderer, const sim::World& world, const Rigid3& X_map_optical,
                                        DepthPoints* out) {
  if (out == nullptr) return absl::InvalidArgumentError("CapturePoints: no output");
  const CameraIntrinsics K = point_intrinsics();
  AVS_ASSIGN_OR_RETURN(const std::vector<float>* inv, renderer.RenderInverseDepth(world, PinholeCamera(K, X_map_optical)));
  out->X_map_optical = X_map_optical;
  out->xyz_optical_m.clear();
  const float zmin = static_cast<float>(options_.range_min_m), zmax = static_cast<float>(options_.range_max_m);
  const double inv_fx = 1.0 / K.fx, inv_fy = 1.0 / K.fy;
  for (int j = 0; j < K.height_px; ++j) {
    const float ry = static_cast<float>((j - K.cy) * inv_fy);
    for (int i = 0; i < K.width_px; ++i) {
      const float w = (*inv)[static_cast<size_t>(j) * static_cast<size_t>(K.width_px) + static_cast<size_t>(i)];
      if (!(w > 0)) continue;
      const float z = Noisy(1.0f / w);
      if (!(z >= zmin && z <= zmax)) continue;
      const float rx = static_cast<float>((i - K.cx) * inv_fx);
      out->xyz_optical_m.push_back(rx * z);
      out->xyz_optical_m.push_back(ry * z);
      out->xyz_optical_m.push_back(z);
    }
  }
  return absl::OkStatus();
}

absl::Status DepthCamera::CaptureImage(Renderer& renderer, const sim::World& world, const Rigid3& X_map_optical,
                                       cv::Mat* depth_m) {
  if (depth_m == nullptr) return absl::InvalidArgumentError("CaptureImage: no output image");
  const CameraIntrinsics& K = options_.intrinsics;
  AVS_ASSIGN_OR_RETURN(const std::vector<float>* inv, renderer.RenderInverseDepth(world, PinholeCamera(K, X_map_optical)));
  depth_m->create(K.height_px, K.width_px, CV_32FC1);
  float* d = depth_m->ptr<float>();
  const float inf = std::numeric_limits<float>::infinity();
  const float zmin = static_cast<float>(options_.range_min_m), zmax = static_cast<float>(options_.range_max_m);
  for (size_t k = 0; k < inv->size(); ++k) {
    const float w = (*inv)[k];
    if (!(w > 0)) {
      d[k] = inf;
      continue;
    }
    const float z = Noisy(1.0f / w);
    d[k] = z < zmin ? -inf : (z > zmax ? inf : z);
  }
  return absl::OkStatus();
}

}  // namespace avs::sim::render
