#include "tools/sim/world/laser.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace avs::sim {

LaserSim::LaserSim(const LaserOptions& options, uint64_t seed)
    : options_(options), rng_(seed), noise_(0.0, 1.0) {
  assert(options.angle_increment_rad > 0 && options.fov_rad > 0 && options.rate_hz > 0);
  assert(options.range_max_m > options.range_min_m && options.range_min_m >= 0);
  // Rays symmetric about the x axis, as many as fit in the field of view.
  const int n = static_cast<int>(std::floor(options.fov_rad / options.angle_increment_rad + 1e-9)) + 1;
  angle_min_rad_ = -0.5 * (n - 1) * options.angle_increment_rad;
  cos_.resize(static_cast<size_t>(n));
  sin_.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double a = angle_min_rad_ + i * options.angle_increment_rad;
    cos_[static_cast<size_t>(i)] = std::cos(a);
    sin_[static_cast<size_t>(i)] = std::sin(a);
  }
}

LaserScan LaserSim::Scan(const World& world, const Pose2& X_map_base, double stamp_s) {
  LaserScan scan;
  ScanInto(world, X_map_base, stamp_s, &scan);
  return scan;
}

void LaserSim::ScanInto(const World& world, const Pose2& X_map_base, double stamp_s, LaserScan* out) {
  out->stamp_s = stamp_s;
  out->angle_min_rad = angle_min_rad_;
  out->angle_increment_rad = options_.angle_increment_rad;
  out->range_min_m = options_.range_min_m;
  out->range_max_m = options_.range_max_m;
  out->scan_period_s = period_s();
  out->mount = options_.mount;
  out->ranges_m.resize(cos_.size());

  const Pose2 X_map_laser = X_map_base * options_.mount.X_base_laser;
  const double c = std::cos(X_map_laser.yaw_rad), s = std::sin(X_map_laser.yaw_rad);
  const HeightBand band = HeightBand::At(options_.mount.z_m);
  const ObstacleMap& map = world.obstacles();
  const double sigma = options_.range_noise_stddev_m;
  for (size_t i = 0; i < cos_.size(); ++i) {
    const Vec2 dir{c * cos_[i] - s * sin_[i], s * cos_[i] + c * sin_[i]};
    const std::optional<RayHit> hit = map.CastRay(X_map_laser.p, dir, options_.range_max_m, band);
    float range;
    if (!hit) {
      range = std::numeric_limits<float>::infinity();
    } else if (hit->range_m < options_.range_min_m) {
      range = -std::numeric_limits<float>::infinity();
    } else {
      double r = hit->range_m;
      if (sigma > 0) r += sigma * noise_(rng_);
      range = static_cast<float>(std::clamp(r, options_.range_min_m, options_.range_max_m));
    }
    out->ranges_m[i] = range;
  }
}

}  // namespace avs::sim
