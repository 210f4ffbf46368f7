// The simulated robot base: a differential drive (Pioneer 3-DX-like defaults)
// driven by wheel angular velocity commands, with wheel speed and acceleration
// limits, a circular body that collides with the world, wheel encoders and the
// odometry computed from them. Stepped with an explicit dt; no clock, no threads.
//
// Kinematics (wheel radius r, track width b, wheel angles φ_l, φ_r): forward
// distance ds = r(dφ_l + dφ_r)/2, heading change dθ = r(dφ_r − dφ_l)/b, integrated
// exactly along the arc. Each step, wheel speeds move towards their commands by
// at most max_wheel_accel_radps2·dt, are clamped to ±max_wheel_speed_radps, and
// the wheels turn by the mean of their old and new speeds times dt.
//
// Odometry noise is wheel slip: the encoders measure the wheels exactly, and the
// *true* motion differs from what they imply. Over each metre of travel the
// true distance differs from the encoder distance by N(0, σ_d²) and the true
// heading change by N(0, σ_θ²) (defaults σ_d = 0.02 m = 2 %, σ_θ = 1°), independent
// from metre to metre, so after D metres σ grows as √D (a random walk, the same
// whatever dt). Rotating in place counts as travel (the wheels' mean arc length).
// Optional systematic errors (a distance scale error and a heading drift per
// metre, drawn once per robot) model miscalibrated wheels. The odometry pose
// X_odom_base is what a robot computes from its encoders with the nominal r, b;
// the odom frame is the start pose (REP-105).
//
// Collisions: the body is a vertical cylinder (body_radius_m, body_height_m).
// A step whose swept disc would touch a wall, closed door, furniture or object
// overlapping [0, body_height_m] moves the body only as far as contact begins
// (found by bisection; the sweep follows the chord of the step's arc, exact for
// straight motion and close for the short steps of a 100 Hz loop); its turn
// still happens in full, and the wheels spin on: they slip, and X_odom_base
// counts what they turned, as the drives' encoders do. The contact counts as one
// collision — pushing on against the same obstacle in the following steps does
// not count again until the robot has been at least 1 cm clear of every
// obstacle. Turning in place never collides (the body is a circle).
//
// Determinism: noise comes from a std::mt19937_64 seeded at construction.
#pragma once

#include <cstdint>
#include <numbers>
#include <optional>
#include <random>

#include "tools/sim/world/geometry2d.h"
#include "tools/sim/world/world.h"

namespace avs::sim {

struct OdometryNoise {
  // Random walk: 1σ error accumulated over one metre of travel.
  double distance_stddev_m_per_sqrt_m = 0.02;
  double heading_stddev_rad_per_sqrt_m = 1.0 * std::numbers::pi / 180.0;
  // Systematic, drawn once per robot: true distance = (1 + ε)·encoder distance
  // with ε ~ N(0, distance_scale_stddev²); heading drift per metre of travel
  // ~ N(0, heading_drift_stddev_rad_per_m²).
  double distance_scale_stddev = 0.0;
  double heading_drift_stddev_rad_per_m = 0.0;
};

struct DiffDriveOptions {
  double wheel_radius_m = 0.0975;  // Pioneer 3-DX: 195 mm wheels
  double track_width_m = 0.33;
  double body_radius_m = 0.25;
  double body_height_m = 1.5;      // including the camera mast (camera at 1.4 m)
  double max_wheel_speed_radps = 12.0;   // ≈ 1.2 m/s
  double max_wheel_accel_radps2 = 15.0;  // ≈ 1.5 m/s²
  OdometryNoise odometry_noise;
};

struct WheelState {
  double left_angle_rad = 0.0;  // encoder positions, accumulated
  double right_angle_rad = 0.0;
  double left_velocity_radps = 0.0;
  double right_velocity_radps = 0.0;
};

struct DriveStepResult {
  bool collided = false;       // the step was cut short by contact
  int32_t obstacle = -1;       // ObstacleMap index of what was hit
  double distance_m = 0.0;     // true distance moved this step
};

class DiffDriveRobot {
 public:
  DiffDriveRobot(const DiffDriveOptions& options, const Pose2& X_map_base, uint64_t seed);

  // Target wheel speeds; held until changed. Positive turns the robot forward.
  void SetWheelVelocityCommand(double left_radps, double right_radps);
  // Advances by dt_s > 0 seconds in `world`.
  DriveStepResult Step(const World& world, double dt_s);

  // Moves the robot (e.g. to reset a trial); odometry and counters are kept.
  void Teleport(const Pose2& X_map_base) { X_map_base_ = X_map_base; }

  const Pose2& X_map_base() const { return X_map_base_; }   // ground truth
  const Pose2& X_odom_base() const { return X_odom_base_; } // wheel odometry
  const WheelState& wheels() const { return wheels_; }
  // Body-frame velocity implied by the current wheel speeds.
  double linear_velocity_mps() const;
  double angular_velocity_radps() const;
  int collision_count() const { return collisions_; }
  bool in_contact() const { return in_contact_; }
  double distance_travelled_m() const { return distance_m_; }  // true path length
  const DiffDriveOptions& options() const { return options_; }

 private:
  DiffDriveOptions options_;
  Pose2 X_map_base_;
  Pose2 X_odom_base_;
  WheelState wheels_;
  double cmd_left_radps_ = 0.0;
  double cmd_right_radps_ = 0.0;
  double scale_error_ = 0.0;
  double drift_rad_per_m_ = 0.0;
  int collisions_ = 0;
  bool in_contact_ = false;
  double distance_m_ = 0.0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
};

// X_a_b moved by a forward distance ds_m and heading change dtheta_rad along an arc.
Pose2 IntegrateArc(const Pose2& X_a_b, double ds_m, double dtheta_rad);

}  // namespace avs::sim
