#include "tools/sim/world/diff_drive.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace avs::sim {
namespace {
constexpr double kContactReleaseM = 0.01;
}  // namespace

Pose2 IntegrateArc(const Pose2& X, double ds, double dth) {
  double dx, dy;
  if (std::fabs(dth) < 1e-9) {
    const double mid = X.yaw_rad + 0.5 * dth;
    dx = ds * std::cos(mid);
    dy = ds * std::sin(mid);
  } else {
    const double radius = ds / dth;
    dx = radius * (std::sin(X.yaw_rad + dth) - std::sin(X.yaw_rad));
    dy = -radius * (std::cos(X.yaw_rad + dth) - std::cos(X.yaw_rad));
  }
  return {{X.p.x + dx, X.p.y + dy}, WrapAngle(X.yaw_rad + dth)};
}

DiffDriveRobot::DiffDriveRobot(const DiffDriveOptions& options, const Pose2& X_map_base, uint64_t seed)
    : options_(options), X_map_base_(X_map_base), rng_(seed), normal_(0.0, 1.0) {
  assert(options.wheel_radius_m > 0 && options.track_width_m > 0 && options.body_radius_m > 0);
  scale_error_ = options.odometry_noise.distance_scale_stddev * normal_(rng_);
  drift_rad_per_m_ = options.odometry_noise.heading_drift_stddev_rad_per_m * normal_(rng_);
}

void DiffDriveRobot::SetWheelVelocityCommand(double left_radps, double right_radps) {
  cmd_left_radps_ = std::isfinite(left_radps) ? left_radps : 0.0;
  cmd_right_radps_ = std::isfinite(right_radps) ? right_radps : 0.0;
}

double DiffDriveRobot::linear_velocity_mps() const {
  return options_.wheel_radius_m * 0.5 * (wheels_.left_velocity_radps + wheels_.right_velocity_radps);
}

double DiffDriveRobot::angular_velocity_radps() const {
  return options_.wheel_radius_m * (wheels_.right_velocity_radps - wheels_.left_velocity_radps) /
         options_.track_width_m;
}

DriveStepResult DiffDriveRobot::Step(const World& world, double dt_s) {
  DriveStepResult result;
  if (!(dt_s > 0)) return result;
  const double vmax = options_.max_wheel_speed_radps;
  const double dv = options_.max_wheel_accel_radps2 * dt_s;
  auto track = [&](double current, double command) {
    const double target = std::clamp(command, -vmax, vmax);
    return current + std::clamp(target - current, -dv, dv);
  };
  const double vl = track(wheels_.left_velocity_radps, cmd_left_radps_);
  const double vr = track(wheels_.right_velocity_radps, cmd_right_radps_);
  const double dphi_l = 0.5 * (wheels_.left_velocity_radps + vl) * dt_s;
  const double dphi_r = 0.5 * (wheels_.right_velocity_radps + vr) * dt_s;

  // Encoder-implied motion, and the true motion with slip.
  const double r = options_.wheel_radius_m, b = options_.track_width_m;
  const double ds = r * 0.5 * (dphi_l + dphi_r);
  const double dth = r * (dphi_r - dphi_l) / b;
  const double travel = r * 0.5 * (std::fabs(dphi_l) + std::fabs(dphi_r));
  const OdometryNoise& noise = options_.odometry_noise;
  const double n1 = normal_(rng_), n2 = normal_(rng_);
  const double ds_true = ds * (1.0 + scale_error_) + noise.distance_stddev_m_per_sqrt_m * std::sqrt(std::fabs(ds)) * n1;
  const double dth_true = dth + drift_rad_per_m_ * travel + noise.heading_stddev_rad_per_sqrt_m * std::sqrt(travel) * n2;

  const ObstacleMap& map = world.obstacles();
  const HeightBand body{0.0, options_.body_height_m};
  const double radius = options_.body_radius_m;
  const Vec2 from = X_map_base_.p;
  // A robot already overlapping an obstacle (teleported, or a door closed on it)
  // may only move to where it overlaps less.
  std::optional<double> clearance_now;
  auto blocked = [&](double fraction, int32_t* what) {
    const Pose2 to = IntegrateArc(X_map_base_, fraction * ds_true, fraction * dth_true);
    if (Norm(to.p - from) < 1e-12) return false;  // turning in place
    const std::optional<int32_t> hit = map.CapsuleCollision(from, to.p, radius, body);
    if (!hit) return false;
    if (!clearance_now) clearance_now = map.DistanceToNearest(from, body, radius);
    if (*clearance_now < radius && map.DistanceToNearest(to.p, body, radius) > *clearance_now) return false;
    *what = *hit;
    return true;
  };

  double fraction = 1.0;
  int32_t hit = -1;
  if (blocked(1.0, &hit)) {
    // Largest free fraction of the step, to within 1/256 of it.
    double lo = 0.0, hi = 1.0;
    int32_t ignored;
    for (int k = 0; k < 8; ++k) {
      const double mid = 0.5 * (lo + hi);
      (blocked(mid, &ignored) ? hi : lo) = mid;
    }
    fraction = lo;
    result.collided = true;
    result.obstacle = hit;
    if (!in_contact_) ++collisions_;
    in_contact_ = true;
  }

  // A contact stops the body's translation only: the step's turn still happens in full (the
  // body is a circle; turning cannot press it further into anything), and the wheels spin on
  // — they slip, and the encoders count what they turned (as the drives' position counters
  // do). A robot pushing on against a desk while its path turns it away keeps turning.
  const Pose2 before = X_map_base_;
  X_map_base_ = IntegrateArc(X_map_base_, fraction * ds_true, fraction * dth_true);
  X_map_base_.yaw_rad = WrapAngle(X_map_base_.yaw_rad + (1.0 - fraction) * dth_true);
  X_odom_base_ = IntegrateArc(X_odom_base_, ds, dth);
  wheels_.left_angle_rad += dphi_l;
  wheels_.right_angle_rad += dphi_r;
  wheels_.left_velocity_radps = vl;
  wheels_.right_velocity_radps = vr;
  // A contact ends once the robot is clear of it by kContactReleaseM.
  if (in_contact_ && !result.collided &&
      map.DistanceToNearest(X_map_base_.p, body, radius + 2 * kContactReleaseM) > radius + kContactReleaseM) {
    in_contact_ = false;
  }
  result.distance_m = Norm(X_map_base_.p - before.p);
  distance_m_ += result.distance_m;
  return result;
}

}  // namespace avs::sim
