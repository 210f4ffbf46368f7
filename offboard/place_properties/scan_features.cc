#include "offboard/place_properties/scan_features.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "absl/strings/str_cat.h"
#include "offboard/knowledge/annotate.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::place_properties {
namespace {

using mapping::Pose2;
using mapping::Vec2;

constexpr double kBinRad = 2.0 * std::numbers::pi / kBearingBins;

// The range profile: per bearing bin the nearest beam end point (place frame).
struct Bin {
  bool observed = false;
  bool open = false;  // the nearest beam had no return
  Vec2 p;
  double d = std::numeric_limits<double>::infinity();
};
using Profile = std::array<Bin, kBearingBins>;

int BinOf(Vec2 p) {
  double a = std::atan2(p.y, p.x);
  if (a < 0.0) a += 2.0 * std::numbers::pi;
  int b = static_cast<int>(a / kBinRad);
  return std::clamp(b, 0, kBearingBins - 1);
}

absl::StatusOr<Profile> BuildProfile(const ScanFeaturesInput& input) {
  if (input.scans.empty()) return absl::InvalidArgumentError("no laser scans at the place");
  Profile bins;
  for (size_t s = 0; s < input.scans.size(); ++s) {
    const PlaceScan& ps = input.scans[s];
    const std::string where = absl::StrCat("scans[", s, "]: ");
    if (!mapping::IsFinite(ps.X_place_base)) return absl::InvalidArgumentError(where + "X_place_base is not finite");
    if (absl::Status st = mapping::ValidateScan(ps.scan); !st.ok()) {
      return absl::InvalidArgumentError(where + std::string(st.message()));
    }
    const Pose2 X_place_laser = ps.X_place_base * ps.scan.X_base_laser;
    const mapping::LaserScanSample& scan = ps.scan;
    for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
      const double r = scan.ranges_m[i];
      if (!(r >= scan.range_min_m)) continue;  // too close to measure (and -inf)
      const bool open = r > scan.range_max_m;  // no return (and +inf)
      const double a = scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
      const double range = open ? scan.range_max_m : r;
      const Vec2 p = X_place_laser * Vec2{range * std::cos(a), range * std::sin(a)};
      const double d = mapping::Norm(p);
      if (!(d > 1e-9)) continue;  // no bearing: at the origin
      Bin& bin = bins[static_cast<size_t>(BinOf(p))];
      if (d < bin.d) bin = Bin{true, open, p, d};
    }
  }
  int observed = 0;
  for (const Bin& b : bins) observed += b.observed ? 1 : 0;
  if (observed < kMinObservedBins) {
    return absl::InvalidArgumentError(absl::StrCat("only ", observed, " of ", kBearingBins,
                                                   " bearing bins have a usable beam; at least ", kMinObservedBins,
                                                   " are needed"));
  }
  return bins;
}

// Grey-scale closing of the observed bins' distances (max filter, then min filter, over
// kClosingWindowBins bins; unobserved bins take no part). Each point keeps its bearing.
Profile Closed(const Profile& raw) {
  constexpr int kHalf = kClosingWindowBins / 2;
  auto filter = [](const Profile& in, bool take_max) {
    Profile out = in;
    for (int i = 0; i < kBearingBins; ++i) {
      if (!in[i].observed) continue;
      double best = in[i].d;
      for (int k = -kHalf; k <= kHalf; ++k) {
        const Bin& b = in[static_cast<size_t>((i + k + kBearingBins) % kBearingBins)];
        if (!b.observed) continue;
        best = take_max ? std::max(best, b.d) : std::min(best, b.d);
      }
      out[i].p = (best / in[i].d) * in[i].p;
      out[i].d = best;
    }
    return out;
  };
  return filter(filter(raw, /*take_max=*/true), /*take_max=*/false);
}

// The polygon of a profile: observed end points in bearing order, the origin at every run of
// more than kMaxBridgedGapBins unobserved bins. Starts right after a wide gap when there is
// one, so each gap contributes the origin exactly once.
std::vector<Vec2> PolygonOf(const Profile& bins) {
  int start = 0;
  int best_gap = 0;
  for (int i = 0, run = 0; i < 2 * kBearingBins; ++i) {
    if (!bins[static_cast<size_t>(i % kBearingBins)].observed) {
      if (++run > best_gap && run <= kBearingBins) {
        best_gap = run;
        start = (i + 1) % kBearingBins;
      }
    } else {
      run = 0;
    }
  }
  std::vector<Vec2> poly;
  int gap = 0;
  for (int k = 0; k < kBearingBins; ++k) {
    const Bin& b = bins[static_cast<size_t>((start + k) % kBearingBins)];
    if (!b.observed) {
      ++gap;
      continue;
    }
    if (gap > kMaxBridgedGapBins && !poly.empty()) poly.push_back({0.0, 0.0});
    gap = 0;
    poly.push_back(b.p);
  }
  // The gap that ends where the walk started (the widest one, or none for a full turn).
  if (best_gap > kMaxBridgedGapBins) poly.push_back({0.0, 0.0});
  return poly;
}

struct Moments {
  double area = 0.0;
  double cx = 0.0, cy = 0.0;
  double mxx = 0.0, myy = 0.0, mxy = 0.0;  // central second moments / area
};

// Area, centroid and covariance of a simple counter-clockwise polygon (Green's theorem).
Moments PolygonMoments(const std::vector<Vec2>& poly) {
  double a2 = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, syy = 0.0, sxy = 0.0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Vec2& p = poly[i];
    const Vec2& q = poly[(i + 1) % poly.size()];
    const double c = p.x * q.y - q.x * p.y;
    a2 += c;
    sx += (p.x + q.x) * c;
    sy += (p.y + q.y) * c;
    sxx += (p.x * p.x + p.x * q.x + q.x * q.x) * c;
    syy += (p.y * p.y + p.y * q.y + q.y * q.y) * c;
    sxy += (p.x * q.y + 2.0 * p.x * p.y + 2.0 * q.x * q.y + q.x * p.y) * c;
  }
  Moments m;
  m.area = 0.5 * a2;
  if (!(m.area > 0.0)) return m;
  m.cx = sx / (3.0 * a2);
  m.cy = sy / (3.0 * a2);
  m.mxx = sxx / 12.0 / m.area - m.cx * m.cx;
  m.myy = syy / 12.0 / m.area - m.cy * m.cy;
  m.mxy = sxy / 24.0 / m.area - m.cx * m.cy;
  return m;
}

double Perimeter(const std::vector<Vec2>& poly) {
  double p = 0.0;
  for (size_t i = 0; i < poly.size(); ++i) p += mapping::Norm(poly[(i + 1) % poly.size()] - poly[i]);
  return p;
}

std::vector<knowledge::Point2> AsPoints(const std::vector<Vec2>& poly) {
  std::vector<knowledge::Point2> out;
  out.reserve(poly.size());
  for (const Vec2& v : poly) out.push_back({v.x, v.y});
  return out;
}

}  // namespace

std::array<double, kNumScanFeatures> ScanFeatures::AsVector() const {
  return {coverage_fraction, open_fraction, range_mean_m,   range_std_m,     range_max_hit_m, area_m2,
          perimeter_m,       compactness,   eccentricity,   major_extent_m,  minor_extent_m,  convexity,
          rectangle_aspect,  centroid_offset_m, clutter_ratio, roughness_m, jumps_per_turn};
}

std::vector<std::string> ScanFeatureNames() {
  return {"coverage_fraction", "open_fraction",  "range_mean_m",    "range_std_m",       "range_max_hit_m",
          "area_m2",           "perimeter_m",    "compactness",     "eccentricity",      "major_extent_m",
          "minor_extent_m",    "convexity",      "rectangle_aspect", "centroid_offset_m", "clutter_ratio",
          "roughness_m",       "jumps_per_turn"};
}

absl::StatusOr<std::vector<Vec2>> ScanPolygon(const ScanFeaturesInput& input) {
  AVS_ASSIGN_OR_RETURN(const Profile raw, BuildProfile(input));
  return PolygonOf(Closed(raw));
}

absl::StatusOr<ScanFeatures> ComputeScanFeatures(const ScanFeaturesInput& input) {
  AVS_ASSIGN_OR_RETURN(const Profile raw, BuildProfile(input));
  ScanFeatures f;

  // Range statistics over the raw profile, in bearing order for the neighbour terms.
  int observed = 0, open = 0, pairs = 0, jumps = 0;
  double sum = 0.0, sum2 = 0.0, rough = 0.0;
  const Bin* prev = nullptr;
  const Bin* first = nullptr;
  for (const Bin& b : raw) {
    if (!b.observed) continue;
    ++observed;
    open += b.open ? 1 : 0;
    sum += b.d;
    sum2 += b.d * b.d;
    if (!b.open) f.range_max_hit_m = std::max(f.range_max_hit_m, b.d);
    if (prev != nullptr) {
      const double dd = std::fabs(b.d - prev->d);
      rough += dd;
      jumps += dd > kJumpThresholdM ? 1 : 0;
      ++pairs;
    } else {
      first = &b;
    }
    prev = &b;
  }
  if (observed == kBearingBins && prev != nullptr && first != nullptr) {  // a full turn wraps around
    const double dd = std::fabs(first->d - prev->d);
    rough += dd;
    jumps += dd > kJumpThresholdM ? 1 : 0;
    ++pairs;
  }
  f.coverage_fraction = static_cast<double>(observed) / kBearingBins;
  f.open_fraction = static_cast<double>(open) / observed;
  f.range_mean_m = sum / observed;
  f.range_std_m = std::sqrt(std::max(0.0, sum2 / observed - f.range_mean_m * f.range_mean_m));
  f.roughness_m = pairs > 0 ? rough / pairs : 0.0;
  f.jumps_per_turn = static_cast<double>(jumps) / f.coverage_fraction;

  // Outline features on the closed polygon.
  const Profile closed = Closed(raw);
  const std::vector<Vec2> poly = PolygonOf(closed);
  const Moments m = PolygonMoments(poly);
  f.area_m2 = std::max(0.0, m.area);
  f.perimeter_m = Perimeter(poly);
  f.compactness = f.perimeter_m > 0.0 ? 4.0 * std::numbers::pi * f.area_m2 / (f.perimeter_m * f.perimeter_m) : 0.0;
  // Eigenvalues of the 2×2 covariance [[mxx, mxy], [mxy, myy]].
  const double tr = m.mxx + m.myy;
  const double disc = std::sqrt(std::max(0.0, 0.25 * (m.mxx - m.myy) * (m.mxx - m.myy) + m.mxy * m.mxy));
  const double l1 = std::max(0.0, 0.5 * tr + disc), l2 = std::max(0.0, 0.5 * tr - disc);
  f.eccentricity = l1 > 0.0 ? std::sqrt(std::clamp(1.0 - l2 / l1, 0.0, 1.0)) : 0.0;
  f.major_extent_m = std::sqrt(12.0 * l1);
  f.minor_extent_m = std::sqrt(12.0 * l2);
  const std::vector<knowledge::Point2> pts = AsPoints(poly);
  const double hull_area = knowledge::PolygonArea(knowledge::ConvexHull(pts));
  f.convexity = hull_area > 0.0 ? std::min(1.0, f.area_m2 / hull_area) : 1.0;
  // The outline's aspect from the beam end points alone: the origin vertices of a partial
  // view are not part of the room's outline.
  std::vector<knowledge::Point2> ends;
  for (const Bin& b : closed) {
    if (b.observed) ends.push_back({b.p.x, b.p.y});
  }
  f.rectangle_aspect = knowledge::MinAreaRectangleAspect(ends);
  f.centroid_offset_m = std::hypot(m.cx, m.cy);
  const double raw_area = PolygonMoments(PolygonOf(raw)).area;
  f.clutter_ratio = f.area_m2 > 0.0 ? std::clamp(raw_area / f.area_m2, 0.0, 1.0) : 1.0;
  return f;
}

absl::StatusOr<mapping::LaserScanSample> ScanFromProto(const avs::v1::LaserScan& msg) {
  mapping::LaserScanSample s;
  s.stamp_s = static_cast<double>(msg.header().stamp().seconds()) + 1e-9 * msg.header().stamp().nanos();
  s.X_base_laser = {{msg.sensor_pose().x(), msg.sensor_pose().y()}, msg.sensor_pose().yaw()};
  s.angle_min_rad = msg.angle_min();
  s.angle_max_rad = msg.angle_max();
  s.angle_increment_rad = msg.angle_increment();
  s.range_min_m = msg.range_min();
  s.range_max_m = msg.range_max();
  s.ranges_m.assign(msg.ranges().begin(), msg.ranges().end());
  AVS_RETURN_IF_ERROR(mapping::ValidateScan(s));
  return s;
}

}  // namespace avs::offboard::place_properties
