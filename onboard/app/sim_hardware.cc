#include "onboard/app/sim_hardware.h"

#include <chrono>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace avs::onboard::app {
namespace {

constexpr double kPi = 3.14159265358979323846;
// The robot body spans the floor to 1.5 m: it hits table tops, not just legs.
constexpr sim::HeightBand kBody{0.0, 1.5};

double Ramp(double current, double target, double step) {
  return current + std::clamp(target - current, -step, step);
}

}  // namespace

SimBase::SimBase(const RobotConfig& config, const sim::World* world)
    : config_(config), world_(world), rng_(config.sim.seed) {}

absl::Status SimBase::Configure() {
  const sim::Pose2 start = world_->robot_start();
  x_ = config_.sim.has_start ? config_.sim.start[0] : start.p.x;
  y_ = config_.sim.has_start ? config_.sim.start[1] : start.p.y;
  yaw_ = config_.sim.has_start ? config_.sim.start[2] : start.yaw_rad;
  if (world_->RoomAt({x_, y_}) < 0) {
    return absl::InvalidArgumentError(absl::StrCat(config_.source_file, ": hardware.sim.start (", x_, ", ", y_,
                                                   ") is outside every room of the world"));
  }
  if (world_->obstacles().CircleCollision({x_, y_}, config_.control.robot_radius_m, kBody).has_value()) {
    return absl::InvalidArgumentError(
        absl::StrCat(config_.source_file, ": the robot's start pose collides with an obstacle"));
  }
  return absl::OkStatus();
}

absl::Status SimBase::Activate() { return absl::OkStatus(); }

control::IoResult SimBase::Read(double now_s, double period_s, control::WheelFeedback* out) noexcept {
  const double dt = last_s_ < 0 ? 0.0 : std::min(now_s - last_s_, 5 * period_s);
  last_s_ = now_s;
  const control::ControlConfig& c = config_.control;
  // Wheel speeds follow the command within the acceleration limit.
  const double wheel_accel = c.max_linear_accel_mps2 / c.wheel_radius_m;
  left_radps_ = Ramp(left_radps_, left_cmd_, wheel_accel * dt);
  right_radps_ = Ramp(right_radps_, right_cmd_, wheel_accel * dt);
  const double v = 0.5 * (left_radps_ + right_radps_) * c.wheel_radius_m;
  const double w = (right_radps_ - left_radps_) * c.wheel_radius_m / c.track_width_m;
  const double yaw_mid = yaw_ + 0.5 * w * dt;
  const double nx = x_ + v * dt * std::cos(yaw_mid);
  const double ny = y_ + v * dt * std::sin(yaw_mid);
  const bool blocked = world_->obstacles().CircleCollision({nx, ny}, c.robot_radius_m, kBody).has_value();
  double dl = 0, dr = 0;
  if (blocked) {
    if (!in_collision_) collisions_.fetch_add(1);
    in_collision_ = true;
    left_radps_ = right_radps_ = 0;
  } else {
    in_collision_ = false;
    x_ = nx;
    y_ = ny;
    yaw_ = std::remainder(yaw_ + w * dt, 2 * kPi);
    dl = left_radps_ * dt;
    dr = right_radps_ * dt;
  }
  // Encoder noise: each wheel's travel scaled by (1 + ε); ε ~ N(0, σ·sqrt(1/ds))
  // so the error grows like the configured fraction of distance (random walk).
  const double sigma = config_.sim.odometry_noise_fraction;
  const double heading_sigma = config_.sim.odometry_heading_noise_deg_per_m * kPi / 180 * c.track_width_m / 2;
  const double ds_l = std::abs(dl * c.wheel_radius_m), ds_r = std::abs(dr * c.wheel_radius_m);
  left_enc_rad_ += dl + (sigma * std::sqrt(ds_l) * unit_(rng_) + heading_sigma * std::sqrt(ds_l) * unit_(rng_)) /
                            c.wheel_radius_m * (dl >= 0 ? 1 : -1);
  right_enc_rad_ += dr + (sigma * std::sqrt(ds_r) * unit_(rng_) - heading_sigma * std::sqrt(ds_r) * unit_(rng_)) /
                             c.wheel_radius_m * (dr >= 0 ? 1 : -1);
  out->left_rad = left_enc_rad_;
  out->right_rad = right_enc_rad_;
  out->left_radps = left_radps_;
  out->right_radps = right_radps_;
  out->enabled = true;
  out->fault = false;
  out->heartbeat_lost = false;
  poses_.TryPush({now_s, x_, y_, yaw_});
  return control::IoResult::kOk;
}

control::IoResult SimBase::Write(double, double, double left_radps, double right_radps, bool quick_stop) noexcept {
  left_cmd_ = quick_stop ? 0 : left_radps;
  right_cmd_ = quick_stop ? 0 : right_radps;
  if (quick_stop) left_radps_ = right_radps_ = 0;
  return control::IoResult::kOk;
}

SimLaser::SimLaser(const RobotConfig& config, const sim::World* world, SimBase* base,
                   std::function<void(const control::LaserFrame&)> publish)
    : config_(config), world_(world), base_(base), publish_(std::move(publish)) {}

SimLaser::~SimLaser() { Deactivate(); }

absl::Status SimLaser::Configure() { return absl::OkStatus(); }

absl::Status SimLaser::Activate() {
  running_ = true;
  thread_ = std::thread([this] { Run(); });
  return absl::OkStatus();
}

void SimLaser::Deactivate() {
  if (!running_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
}

control::IoResult SimLaser::Read(double, control::LaserFrame* out) noexcept {
  bool got = false;
  while (scans_.TryPop(out)) got = true;  // newest wins
  return got ? control::IoResult::kOk : control::IoResult::kNoData;
}

void SimLaser::Run() {
  // Hokuyo URG-04LX-like: 240° in 0.36° steps (667 rays), 0.02-5.6 m, 10 Hz.
  constexpr int kRays = 667;
  constexpr double kFov = 240.0 * kPi / 180.0;
  constexpr double kRangeMax = 5.6;
  std::mt19937_64 rng(config_.sim.seed ^ 0x9e3779b97f4a7c15ULL);
  std::normal_distribution<double> noise(0.0, config_.sim.laser_range_noise_m);
  control::LaserFrame frame;
  frame.count = kRays;
  frame.angle_min_rad = static_cast<float>(-kFov / 2);
  frame.angle_increment_rad = static_cast<float>(kFov / (kRays - 1));
  frame.range_min_m = 0.02f;
  frame.range_max_m = static_cast<float>(kRangeMax);
  frame.scan_time_s = 0.1f;
  frame.mount_x_m = config_.laser_mount[0];
  frame.mount_y_m = config_.laser_mount[1];
  frame.mount_yaw_rad = config_.laser_mount[2];
  TruePose pose;
  bool have_pose = false;
  auto next = std::chrono::steady_clock::now();
  while (running_) {
    TruePose p;
    while (base_->poses().TryPop(&p)) {
      pose = p;
      have_pose = true;
    }
    if (have_pose) {
      const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
      const sim::Vec2 origin{pose.x + c * frame.mount_x_m - s * frame.mount_y_m,
                             pose.y + s * frame.mount_x_m + c * frame.mount_y_m};
      for (int i = 0; i < kRays; ++i) {
        const double a = pose.yaw + frame.mount_yaw_rad + frame.angle_min_rad + i * frame.angle_increment_rad;
        auto hit = world_->obstacles().CastRay(origin, {std::cos(a), std::sin(a)}, kRangeMax,
                                               sim::HeightBand::At(config_.laser_height_m));
        frame.ranges_m[i] = hit ? static_cast<float>(std::max(0.02, hit->range_m + noise(rng)))
                                : std::numeric_limits<float>::infinity();
      }
      frame.stamp_s = pose.stamp_s;
      scans_.TryPush(frame);
      if (publish_) publish_(frame);
    }
    next += std::chrono::milliseconds(100);
    std::this_thread::sleep_until(next);
  }
}

}  // namespace avs::onboard::app
