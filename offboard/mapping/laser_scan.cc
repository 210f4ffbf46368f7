#include "offboard/mapping/laser_scan.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "absl/strings/str_format.h"

namespace avs::offboard::mapping {

absl::Status ValidateScan(const LaserScanSample& s, int expected_rays) {
  auto bad = [](const std::string& what) { return absl::InvalidArgumentError("laser scan: " + what); };
  if (!std::isfinite(s.stamp_s)) return bad("stamp is not finite");
  if (!IsFinite(s.X_base_laser)) return bad("sensor pose is not finite");
  if (!std::isfinite(s.angle_min_rad) || !std::isfinite(s.angle_max_rad) || !std::isfinite(s.angle_increment_rad)) {
    return bad("angles are not finite");
  }
  if (!std::isfinite(s.range_min_m) || !std::isfinite(s.range_max_m) || s.range_min_m < 0.0 ||
      !(s.range_max_m > s.range_min_m)) {
    return bad(absl::StrFormat("range interval [%g, %g] m is invalid", s.range_min_m, s.range_max_m));
  }
  if (s.angle_increment_rad == 0.0) return bad("angle_increment is 0");
  const size_t n = s.ranges_m.size();
  if (n == 0) return bad("no ranges");
  if (n > static_cast<size_t>(kMaxScanRays))
    return bad(absl::StrFormat("%d ranges exceed the limit of %d", n, kMaxScanRays));
  const double span = s.angle_max_rad - s.angle_min_rad;
  if (std::fabs(span) > 2.0 * std::numbers::pi + std::fabs(s.angle_increment_rad)) {
    return bad(absl::StrFormat("field of view %g rad exceeds a full turn", std::fabs(span)));
  }
  const double implied = span / s.angle_increment_rad + 1.0;
  if (!(implied > 0.0) || std::fabs(implied - static_cast<double>(n)) > 1.0) {
    return bad(absl::StrFormat("%d ranges, but angle_min %g, angle_max %g and angle_increment %g imply %.1f", n,
                               s.angle_min_rad, s.angle_max_rad, s.angle_increment_rad, implied));
  }
  if (expected_rays > 0 && static_cast<int>(n) != expected_rays) {
    return bad(absl::StrFormat("%d ranges, this laser's scans have %d", n, expected_rays));
  }
  for (size_t i = 0; i < n; ++i) {
    if (std::isnan(s.ranges_m[i])) return bad(absl::StrFormat("ranges[%d] is NaN", i));
  }
  return absl::OkStatus();
}

ScanPoints ScanToPoints(const LaserScanSample& s, double no_return_clear_m) {
  ScanPoints out;
  out.hits_base.reserve(s.ranges_m.size());
  const double clear = std::min(no_return_clear_m, s.range_max_m);
  for (size_t i = 0; i < s.ranges_m.size(); ++i) {
    const double r = s.ranges_m[i];
    const double a = s.angle_min_rad + static_cast<double>(i) * s.angle_increment_rad;
    const Vec2 dir{std::cos(a), std::sin(a)};
    if (r > s.range_max_m) {  // +inf included
      if (clear > 0.0) out.no_return_base.push_back(s.X_base_laser * (clear * dir));
    } else if (r >= s.range_min_m) {  // -inf and too-close returns fail this
      out.hits_base.push_back(s.X_base_laser * (r * dir));
    }
  }
  return out;
}

}  // namespace avs::offboard::mapping
