#include "onboard/app/sim_hardware.h"

#include <chrono>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "onboard/common/status_macros.h"

namespace avs::onboard::app {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

sim::LaserOptions LaserOptionsFromConfig(const RobotConfig& config) {
  sim::LaserOptions o;  // URG-04LX-like defaults: 240°, 0.36°, 0.02-5.6 m, 10 Hz
  o.range_noise_stddev_m = config.sim.laser_range_noise_m;
  o.mount.X_base_laser = sim::Pose2{{config.laser_mount[0], config.laser_mount[1]}, config.laser_mount[2]};
  o.mount.z_m = config.laser_height_m;
  return o;
}

sim::SimRobotOptions SimRobotOptionsFromConfig(const RobotConfig& config, const sim::World& world) {
  sim::SimRobotOptions o;
  o.start = world.robot_start();
  if (config.sim.has_start) o.start = sim::Pose2{{config.sim.start[0], config.sim.start[1]}, config.sim.start[2]};
  o.body.wheel_radius_m = config.control.wheel_radius_m;
  o.body.track_width_m = config.control.track_width_m;
  o.body.body_radius_m = config.control.robot_radius_m;
  // The drives limit speed and acceleration; the body follows the wheels they turn.
  o.body.max_wheel_speed_radps = 1e3;
  o.body.max_wheel_accel_radps2 = 1e6;
  o.body.odometry_noise.distance_stddev_m_per_sqrt_m = config.sim.odometry_noise_fraction;
  o.body.odometry_noise.heading_stddev_rad_per_sqrt_m = config.sim.odometry_heading_noise_deg_per_m * kPi / 180.0;
  o.drives = config.drives;
  o.drive_dynamics = config.sim_drives;
  o.laser = LaserOptionsFromConfig(config);
  o.laser.rate_hz = 0;  // the laser has its own thread here (SimLaser)
  o.seed = config.sim.seed;
  return o;
}

SimBase::SimBase(const RobotConfig& config, const sim::World* world) : config_(config), world_(world) {}

SimBase::~SimBase() { Deactivate(); }

absl::Status SimBase::Configure() {
  hal::InProcessBus* in_process = nullptr;
  if (config_.can.transport == hal::CanTransport::kInProcess) {
    bus_ = std::make_unique<hal::InProcessBus>();
    in_process = bus_.get();
    hal::InProcessEndpointOptions drives_side = config_.can.in_process;
    drives_side.name = "sim-drives";
    sim_endpoint_ = bus_->CreateEndpoint(drives_side);
    AVS_RETURN_IF_ERROR(sim_endpoint_->Configure());
  }
  auto robot = sim::SimRobot::Create(world_, SimRobotOptionsFromConfig(config_, *world_), sim_endpoint_.get());
  if (!robot.ok()) return absl::InvalidArgumentError(absl::StrCat(config_.source_file, ": ", robot.status().message()));
  robot_ = std::move(*robot);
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
  if (t0_s_ < 0) t0_s_ = now_s;
  const double t = now_s - t0_s_;
  control::IoResult result;
  if (robot_->drives() != nullptr) {
    // The drives act on the frames the master sent last cycle and report back.
    robot_->StepTo(t);
    result = drive_base_->Read(now_s, period_s, out);
  } else {
    // Drives in another process: the body follows the speeds they report.
    result = drive_base_->Read(now_s, period_s, out);
    robot_->StepTo(t, out->left_radps, out->right_radps);
  }
  collisions_.store(static_cast<uint64_t>(robot_->collisions()), std::memory_order_relaxed);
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

absl::Status SimLaser::Configure() {
  const int rays = sim::LaserSim(LaserOptionsFromConfig(config_), 0).num_rays();
  if (rays > control::LaserFrame::kMaxRays) {
    return absl::InvalidArgumentError(
        absl::StrCat("the simulated laser has ", rays, " rays, more than ", control::LaserFrame::kMaxRays));
  }
  return absl::OkStatus();
}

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
  sim::LaserSim laser(LaserOptionsFromConfig(config_), config_.sim.seed ^ 0x9e3779b97f4a7c15ULL);
  sim::LaserScan scan;
  control::LaserFrame frame;
  frame.mount_x_m = config_.laser_mount[0];
  frame.mount_y_m = config_.laser_mount[1];
  frame.mount_yaw_rad = config_.laser_mount[2];
  TruePose pose;
  bool have_pose = false;
  auto next = std::chrono::steady_clock::now();
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(laser.period_s()));
  while (running_) {
    TruePose p;
    while (base_->poses().TryPop(&p)) {
      pose = p;
      have_pose = true;
    }
    if (have_pose) {
      laser.ScanInto(*world_, sim::Pose2{{pose.x, pose.y}, pose.yaw}, pose.stamp_s, &scan);
      frame.stamp_s = scan.stamp_s;
      frame.angle_min_rad = static_cast<float>(scan.angle_min_rad);
      frame.angle_increment_rad = static_cast<float>(scan.angle_increment_rad);
      frame.range_min_m = static_cast<float>(scan.range_min_m);
      frame.range_max_m = static_cast<float>(scan.range_max_m);
      frame.scan_time_s = static_cast<float>(scan.scan_period_s);
      frame.count = static_cast<int>(scan.ranges_m.size());
      std::copy(scan.ranges_m.begin(), scan.ranges_m.end(), frame.ranges_m.begin());
      scans_.TryPush(frame);
      if (publish_) publish_(frame);
    }
    next += period;
    std::this_thread::sleep_until(next);
  }
}

}  // namespace avs::onboard::app
