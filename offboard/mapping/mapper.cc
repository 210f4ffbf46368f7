#include "offboard/mapping/mapper.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_format.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::mapping {
namespace {

// Arc length a differential drive's wheels run when it turns in place by one
// radian (half a Pioneer's track): rotation counts as travel for the noise.
constexpr double kTurnTravelMPerRad = 0.17;

}  // namespace

absl::Status InsertScan(const Pose2& X, Vec2 p_base_laser, const ScanPoints& points, OccupancyGrid* grid) {
  std::vector<Vec2> hits, clears;
  hits.reserve(points.hits_base.size());
  clears.reserve(points.no_return_base.size());
  for (const Vec2& p : points.hits_base) hits.push_back(X * p);
  for (const Vec2& p : points.no_return_base) clears.push_back(X * p);
  return grid->InsertRays(X * p_base_laser, hits, clears);
}

absl::Status ValidateMapperOptions(const MapperOptions& o) {
  AVS_RETURN_IF_ERROR(ValidateGridOptions(o.grid));
  AVS_RETURN_IF_ERROR(ValidateScanMatcherOptions(o.matcher));
  auto bad = [](const char* field, double v, const char* expected) {
    return absl::InvalidArgumentError(absl::StrFormat("mapper options: %s: expected %s, got %g", field, expected, v));
  };
  if (!IsFinite(o.initial_X_map_odom))
    return absl::InvalidArgumentError("mapper options: initial_X_map_odom: not finite");
  if (std::isnan(o.no_return_clear_m) || o.no_return_clear_m < 0)
    return bad("no_return_clear_m", o.no_return_clear_m, ">= 0");
  if (!std::isfinite(o.odometry_history_s) || !(o.odometry_history_s > 0)) {
    return bad("odometry_history_s", o.odometry_history_s, "> 0");
  }
  if (!std::isfinite(o.max_odometry_lag_s) || o.max_odometry_lag_s < 0) {
    return bad("max_odometry_lag_s", o.max_odometry_lag_s, ">= 0");
  }
  const OdometryUncertainty& u = o.odometry;
  for (const auto& [name, v] :
       {std::pair<const char*, double>{"odometry.distance_stddev_m_per_sqrt_m", u.distance_stddev_m_per_sqrt_m},
        {"odometry.heading_stddev_rad_per_sqrt_m", u.heading_stddev_rad_per_sqrt_m},
        {"initial_stddev_m", o.initial_stddev_m},
        {"initial_stddev_rad", o.initial_stddev_rad}}) {
    if (!std::isfinite(v) || v < 0) return bad(name, v, ">= 0");
  }
  for (const auto& [name, v] : {std::pair<const char*, double>{"odometry.min_stddev_m", u.min_stddev_m},
                                {"odometry.min_stddev_rad", u.min_stddev_rad},
                                {"match_residual_stddev_m", o.match_residual_stddev_m}}) {
    if (!std::isfinite(v) || !(v > 0)) return bad(name, v, "> 0");
  }
  if (!std::isfinite(o.insert_min_travel_m) || o.insert_min_travel_m < 0) {
    return bad("insert_min_travel_m", o.insert_min_travel_m, ">= 0");
  }
  if (!std::isfinite(o.insert_min_turn_rad) || o.insert_min_turn_rad < 0) {
    return bad("insert_min_turn_rad", o.insert_min_turn_rad, ">= 0");
  }
  return absl::OkStatus();
}

Mapper::Mapper(const MapperOptions& options, OccupancyGrid grid, ScanMatcher matcher)
    : options_(options), grid_(std::move(grid)), matcher_(std::move(matcher)) {
  map_to_odom_.X_map_odom = options.initial_X_map_odom;
  const double sm = options.initial_stddev_m, sr = options.initial_stddev_rad;
  covariance_ = {sm * sm, 0, 0, 0, sm * sm, 0, 0, 0, sr * sr};
}

absl::StatusOr<Mapper> Mapper::Create(const MapperOptions& options) {
  AVS_RETURN_IF_ERROR(ValidateMapperOptions(options));
  AVS_ASSIGN_OR_RETURN(OccupancyGrid grid, OccupancyGrid::Create(options.grid));
  AVS_ASSIGN_OR_RETURN(ScanMatcher matcher, ScanMatcher::Create(options.matcher));
  return Mapper(options, std::move(grid), std::move(matcher));
}

absl::StatusOr<Mapper> Mapper::Create(const MapperOptions& options, OccupancyGrid map) {
  MapperOptions o = options;
  o.grid = map.options();
  AVS_RETURN_IF_ERROR(ValidateMapperOptions(o));
  AVS_ASSIGN_OR_RETURN(ScanMatcher matcher, ScanMatcher::Create(o.matcher));
  return Mapper(o, std::move(map), std::move(matcher));
}

absl::Status Mapper::AddOdometry(const OdometrySample& odom) {
  if (!std::isfinite(odom.stamp_s) || !IsFinite(odom.X_odom_base)) {
    ++stats_.odometry_rejected_invalid;
    return absl::InvalidArgumentError(
        absl::StrFormat("odometry at %.6f s: non-finite stamp or pose %s", odom.stamp_s, ToString(odom.X_odom_base)));
  }
  if (!odometry_.empty() && !(odom.stamp_s > odometry_.back().stamp_s)) {
    ++stats_.odometry_rejected_out_of_order;
    return absl::OutOfRangeError(absl::StrFormat("odometry at %.6f s is not after the previous one at %.6f s",
                                                 odom.stamp_s, odometry_.back().stamp_s));
  }
  odometry_.push_back(odom);
  while (odometry_.size() > 2 && odometry_.front().stamp_s < odom.stamp_s - options_.odometry_history_s) {
    odometry_.pop_front();
  }
  ++stats_.odometry_accepted;
  return absl::OkStatus();
}

absl::StatusOr<Pose2> Mapper::OdometryAt(double t) const {
  if (odometry_.empty()) return absl::FailedPreconditionError("no odometry received yet");
  const OdometrySample& newest = odometry_.back();
  if (t >= newest.stamp_s) {
    if (t - newest.stamp_s <= options_.max_odometry_lag_s) return newest.X_odom_base;
    return absl::FailedPreconditionError(
        absl::StrFormat("no odometry within %g s of the scan at %.6f s (newest at %.6f s)", options_.max_odometry_lag_s,
                        t, newest.stamp_s));
  }
  if (t < odometry_.front().stamp_s) {
    return absl::OutOfRangeError(absl::StrFormat("scan at %.6f s is older than the buffered odometry (from %.6f s)", t,
                                                 odometry_.front().stamp_s));
  }
  auto after = std::upper_bound(odometry_.begin(), odometry_.end(), t,
                                [](double s, const OdometrySample& o) { return s < o.stamp_s; });
  const OdometrySample& b = *after;
  const OdometrySample& a = *std::prev(after);
  return Interpolate(a.X_odom_base, b.X_odom_base, (t - a.stamp_s) / (b.stamp_s - a.stamp_s));
}

std::optional<Pose2> Mapper::LatestX_map_base() const {
  if (odometry_.empty()) return std::nullopt;
  return map_to_odom_.X_map_odom * odometry_.back().X_odom_base;
}

absl::StatusOr<ScanUpdate> Mapper::AddScan(const LaserScanSample& scan) {
  if (absl::Status s = ValidateScan(scan, expected_rays_); !s.ok()) {
    ++stats_.scans_rejected_invalid;
    return s;
  }
  if (last_scan_stamp_s_ && !(scan.stamp_s > *last_scan_stamp_s_)) {
    ++stats_.scans_rejected_out_of_order;
    return absl::OutOfRangeError(
        absl::StrFormat("scan at %.6f s is not after the previous one at %.6f s", scan.stamp_s, *last_scan_stamp_s_));
  }
  absl::StatusOr<Pose2> X_odom_base = OdometryAt(scan.stamp_s);
  if (!X_odom_base.ok()) {
    ++stats_.scans_rejected_no_odometry;
    return X_odom_base.status();
  }
  // A scan the grid refuses (InsertScan below) must leave the mapper as it was: the state
  // it changes on the way is saved here and put back then.
  const std::optional<double> saved_stamp_s = last_scan_stamp_s_;
  const int saved_expected_rays = expected_rays_;
  const MapToOdom saved_map_to_odom = map_to_odom_;
  const Matrix3 saved_covariance = covariance_;
  const std::optional<Pose2> saved_X_odom_base = last_X_odom_base_;
  const MapperStats saved_stats = stats_;
  last_scan_stamp_s_ = scan.stamp_s;
  expected_rays_ = static_cast<int>(scan.ranges_m.size());
  ++stats_.scans_processed;

  ScanUpdate update;
  update.stamp_s = scan.stamp_s;
  update.X_odom_base = *X_odom_base;
  update.X_map_base_predicted = map_to_odom_.X_map_odom * *X_odom_base;

  // Predict the covariance through the odometry increment (see the header).
  const Pose2& X = update.X_map_base_predicted;
  const Pose2 step = last_X_odom_base_ ? last_X_odom_base_->Inverse() * *X_odom_base : Pose2{};
  const Pose2 X_prev = X * step.Inverse();
  const OdometryUncertainty& u = options_.odometry;
  const double travel = Norm(step.p) + kTurnTravelMPerRad * std::fabs(step.yaw_rad);
  const double var_d =
      u.distance_stddev_m_per_sqrt_m * u.distance_stddev_m_per_sqrt_m * travel + u.min_stddev_m * u.min_stddev_m;
  const double var_yaw =
      u.heading_stddev_rad_per_sqrt_m * u.heading_stddev_rad_per_sqrt_m * travel + u.min_stddev_rad * u.min_stddev_rad;
  // Translation noise taken as isotropic (slip along and across the track alike).
  const Matrix3 Q = {var_d, 0, 0, 0, var_d, 0, 0, 0, var_yaw};
  const Matrix3 J = {1, 0, -(X.p.y - X_prev.p.y), 0, 1, X.p.x - X_prev.p.x, 0, 0, 1};
  Matrix3 prior = Multiply(Multiply(J, covariance_), Transpose(J));
  for (int i = 0; i < 9; ++i) prior[i] += Q[i];
  Matrix3 information;
  const double var_r = options_.match_residual_stddev_m * options_.match_residual_stddev_m;
  if (!Invert(prior, &information)) information = {};
  for (double& v : information) v *= var_r;

  const ScanPoints points = ScanToPoints(scan, options_.no_return_clear_m);
  update.match = matcher_.Match(grid_, update.X_map_base_predicted, information, points.hits_base);
  update.X_map_base = update.match.X_map_base;
  covariance_ = prior;
  if (update.match.outcome == MatchOutcome::kMatched) {
    Matrix3 posterior_information = information;
    for (int i = 0; i < 9; ++i) posterior_information[i] += update.match.hessian[i];
    Matrix3 posterior;
    if (Invert(posterior_information, &posterior)) {
      for (int i = 0; i < 9; ++i) covariance_[i] = posterior[i] * var_r;
    }
  }
  last_X_odom_base_ = *X_odom_base;
  update.covariance = covariance_;

  bool insert = options_.update_map;
  switch (update.match.outcome) {
    case MatchOutcome::kMatched:
      ++stats_.matches_accepted;
      map_to_odom_.X_map_odom = update.X_map_base * X_odom_base->Inverse();
      break;
    case MatchOutcome::kLowScore:
      ++stats_.matches_rejected_low_score;
      insert = false;
      break;
    case MatchOutcome::kNoOverlap:
      ++stats_.matches_skipped_no_overlap;
      break;
  }
  map_to_odom_.stamp_s = scan.stamp_s;
  update.map_to_odom = map_to_odom_;
  if (insert && update.match.outcome == MatchOutcome::kMatched && last_inserted_X_map_base_) {
    const Pose2 moved = last_inserted_X_map_base_->Inverse() * update.X_map_base;
    if (Norm(moved.p) < options_.insert_min_travel_m && std::fabs(moved.yaw_rad) < options_.insert_min_turn_rad) {
      insert = false;
      ++stats_.scans_not_inserted_motion_filter;
    }
  }

  if (insert) {
    if (absl::Status s = InsertScan(update.X_map_base, scan.X_base_laser.p, points, &grid_); !s.ok()) {
      last_scan_stamp_s_ = saved_stamp_s;
      expected_rays_ = saved_expected_rays;
      map_to_odom_ = saved_map_to_odom;
      covariance_ = saved_covariance;
      last_X_odom_base_ = saved_X_odom_base;
      stats_ = saved_stats;
      ++stats_.scans_rejected_map_extent;
      return s;
    }
    update.inserted = true;
    last_inserted_X_map_base_ = update.X_map_base;
    ++stats_.scans_inserted;
  }
  return update;
}

}  // namespace avs::offboard::mapping
