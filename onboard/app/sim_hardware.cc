#include "onboard/app/sim_hardware.h"

#include <chrono>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "onboard/common/status_macros.h"

namespace avs::onboard::app {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::chrono::nanoseconds ToNs(double s) { return std::chrono::nanoseconds(static_cast<int64_t>(s * 1e9)); }

sim::DiffDriveOptions RobotOptions(const RobotConfig& config) {
  sim::DiffDriveOptions o;
  o.wheel_radius_m = config.control.wheel_radius_m;
  o.track_width_m = config.control.track_width_m;
  o.body_radius_m = config.control.robot_radius_m;
  // The drives limit speed and acceleration; the body follows the wheels they report.
  o.max_wheel_speed_radps = 1e3;
  o.max_wheel_accel_radps2 = 1e6;
  o.odometry_noise.distance_stddev_m_per_sqrt_m = config.sim.odometry_noise_fraction;
  o.odometry_noise.heading_stddev_rad_per_sqrt_m = config.sim.odometry_heading_noise_deg_per_m * kPi / 180.0;
  return o;
}

}  // namespace

SimBase::SimBase(const RobotConfig& config, const sim::World* world) : config_(config), world_(world) {}

SimBase::~SimBase() { Deactivate(); }

absl::Status SimBase::Configure() {
  const sim::Pose2 start = world_->robot_start();
  sim::Pose2 pose = start;
  if (config_.sim.has_start) pose = sim::Pose2{{config_.sim.start[0], config_.sim.start[1]}, config_.sim.start[2]};
  if (world_->RoomAt(pose.p) < 0) {
    return absl::InvalidArgumentError(absl::StrCat(config_.source_file, ": hardware.sim.start (", pose.p.x, ", ",
                                                   pose.p.y, ") is outside every room of the world"));
  }
  if (world_->obstacles()
          .CircleCollision(pose.p, config_.control.robot_radius_m, sim::HeightBand{0.0, RobotOptions(config_).body_height_m})
          .has_value()) {
    return absl::InvalidArgumentError(
        absl::StrCat(config_.source_file, ": the robot's start pose collides with an obstacle"));
  }
  robot_ = std::make_unique<sim::DiffDriveRobot>(RobotOptions(config_), pose, config_.sim.seed);

  hal::InProcessBus* in_process = nullptr;
  if (config_.can.transport == hal::CanTransport::kInProcess) {
    bus_ = std::make_unique<hal::InProcessBus>();
    in_process = bus_.get();
    hal::InProcessEndpointOptions drives_side = config_.can.in_process;
    drives_side.name = "sim-drives";
    sim_endpoint_ = bus_->CreateEndpoint(drives_side);
    AVS_RETURN_IF_ERROR(sim_endpoint_->Configure());
    AVS_ASSIGN_OR_RETURN(sim_drives_, sim::SimDriveGroup::Create(config_.drives, config_.sim_drives, sim_endpoint_.get()));
  }
  AVS_ASSIGN_OR_RETURN(master_bus_, hal::CreateCanBus(config_.can, in_process));
  drive_base_ = std::make_unique<DriveBase>(config_.drives, master_bus_.get());
  return drive_base_->Configure();
}

absl::Status SimBase::Activate() {
  if (sim_endpoint_ != nullptr) AVS_RETURN_IF_ERROR(sim_endpoint_->Activate());
  return drive_base_->Activate();
}

void SimBase::Deactivate() {
  if (drive_base_ != nullptr) drive_base_->Deactivate();
  if (sim_endpoint_ != nullptr) sim_endpoint_->Deactivate().IgnoreError();
}

void SimBase::RequestFaultReset() noexcept { drive_base_->RequestFaultReset(); }

control::IoResult SimBase::Read(double now_s, double period_s, control::WheelFeedback* out) noexcept {
  const double dt = last_s_ < 0 ? 0.0 : std::min(now_s - last_s_, 5 * period_s);
  last_s_ = now_s;
  // The drives act on the frames the master sent last cycle and report back.
  if (sim_drives_ != nullptr && dt > 0) sim_drives_->Step(ToNs(now_s), ToNs(dt));
  const control::IoResult result = drive_base_->Read(now_s, period_s, out);
  // The body follows the wheels: the simulated drives' own speeds in-process,
  // else what the drives report over the bus.
  double left = out->left_radps, right = out->right_radps;
  if (sim_drives_ != nullptr) {
    left = sim_drives_->drive(drive_base_->left_axis()).wheel_velocity_radps();
    right = sim_drives_->drive(drive_base_->right_axis()).wheel_velocity_radps();
  }
  robot_->SetWheelVelocityCommand(left, right);
  if (dt > 0) {
    robot_->Step(*world_, dt);
    collisions_.store(static_cast<uint64_t>(robot_->collision_count()));
  }
  const sim::Pose2& p = robot_->X_map_base();
  poses_.TryPush({now_s, p.p.x, p.p.y, p.yaw_rad});
  return result;
}

control::IoResult SimBase::Write(double now_s, double period_s, double left_radps, double right_radps,
                                 bool quick_stop) noexcept {
  return drive_base_->Write(now_s, period_s, left_radps, right_radps, quick_stop);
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
