#include "onboard/app/sim_hardware.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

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

sim::render::RgbCameraOptions RgbCameraOptionsFromConfig(const RobotConfig& config) {
  const CameraConfig& c = config.cameras;
  sim::render::RgbCameraOptions o;
  o.intrinsics =
      sim::render::CameraIntrinsics::FromHorizontalFov(c.rgb.width_px, c.rgb.height_px, c.rgb.horizontal_fov_rad);
  o.pan_tilt.p_base_center_m = {c.pan_tilt.center_m[0], c.pan_tilt.center_m[1], c.pan_tilt.center_m[2]};
  o.pan_tilt.yaw_offset_rad = c.pan_tilt.yaw_offset_rad;
  o.pan_tilt.pan_min_rad = c.pan_tilt.pan_min_rad;
  o.pan_tilt.pan_max_rad = c.pan_tilt.pan_max_rad;
  // The render camera's tilt is positive down: its minimum is our maximum.
  o.pan_tilt.tilt_min_rad = ToSimTilt(c.pan_tilt.tilt_max_rad);
  o.pan_tilt.tilt_max_rad = ToSimTilt(c.pan_tilt.tilt_min_rad);
  return o;
}

sim::render::DepthCameraOptions DepthCameraOptionsFromConfig(const RobotConfig& config) {
  const DepthCameraConfig& d = config.cameras.depth;
  sim::render::DepthCameraOptions o;
  o.intrinsics =
      sim::render::CameraIntrinsics::FromFov(d.width_px, d.height_px, d.horizontal_fov_rad, d.vertical_fov_rad);
  o.range_min_m = d.range_min_m;
  o.range_max_m = d.range_max_m;
  o.rate_hz = d.rate_hz;
  o.point_stride_px = d.point_stride_px;
  o.noise_stddev_per_m2 = config.sim.depth_noise_per_m2;
  o.mount = {{d.mount_m[0], d.mount_m[1], d.mount_m[2]}, d.yaw_rad, ToSimTilt(d.tilt_rad)};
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
  o.cameras = false;    // and so do the cameras (SimCameras)
  o.rgb = RgbCameraOptionsFromConfig(config);
  o.rgb_rate_hz = config.cameras.rgb.rate_hz;
  o.depth = DepthCameraOptionsFromConfig(config);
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
  // Automatic fault resets (and faults left for a person) go to the log.
  drive_base_ = std::make_unique<DriveBase>(config_.drives, master_bus_.get(), [](const std::string& line) {
    std::fprintf(stderr, "avs-onboard: %s\n", line.c_str());
  });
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
  true_poses_.Push(now_s, {p.p.x, p.p.y, p.yaw_rad});
  return result;
}

control::IoResult SimBase::Write(double now_s, double period_s, double left_radps, double right_radps,
                                 bool quick_stop) noexcept {
  return drive_base_->Write(now_s, period_s, left_radps, right_radps, quick_stop);
}

SimLaser::SimLaser(const RobotConfig& config, const sim::World* world, SimBase* base,
                   std::function<void(const control::LaserFrame&)> publish, const control::LoopClock* clock)
    : config_(config),
      world_(world),
      base_(base),
      publish_(std::move(publish)),
      clock_(clock != nullptr ? clock : &default_clock_) {}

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
  double next = clock_->Now();  // loop time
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
    next += laser.period_s();
    if (next < clock_->Now()) next = clock_->Now();  // fell behind: skip, don't burst
    clock_->SleepUntil(next);
  }
}

// --- Pan-tilt unit -----------------------------------------------------------

absl::Status SimPanTilt::Configure() {
  if (config_.pan_min_rad > 0 || config_.pan_max_rad < 0 || config_.tilt_min_rad > 0 || config_.tilt_max_rad < 0) {
    return absl::InvalidArgumentError("cameras.pan_tilt: the limits must contain pan 0 and tilt 0");
  }
  return absl::OkStatus();
}

control::IoResult SimPanTilt::Read(double now_s, control::PanTiltState* out) noexcept {
  const double dt = last_s_ < 0 ? 0.0 : std::max(0.0, now_s - last_s_);
  last_s_ = now_s;
  const double step = config_.speed_radps * dt;
  // Land exactly on the target (in_position compares exactly).
  auto slew = [step](double from, double to) {
    return std::abs(to - from) <= step ? to : from + (to > from ? step : -step);
  };
  pan_ = slew(pan_, target_pan_);
  tilt_ = slew(tilt_, target_tilt_);
  pan_now_.store(pan_, std::memory_order_relaxed);
  tilt_now_.store(tilt_, std::memory_order_relaxed);
  out->pan_rad = pan_;
  out->tilt_rad = tilt_;
  out->in_position = pan_ == target_pan_ && tilt_ == target_tilt_;
  out->fault = false;
  return control::IoResult::kOk;
}

control::IoResult SimPanTilt::Write(double, double pan_rad, double tilt_rad) noexcept {
  if (!std::isfinite(pan_rad) || !std::isfinite(tilt_rad)) return control::IoResult::kError;
  target_pan_ = std::clamp(pan_rad, config_.pan_min_rad, config_.pan_max_rad);
  target_tilt_ = std::clamp(tilt_rad, config_.tilt_min_rad, config_.tilt_max_rad);
  return control::IoResult::kOk;
}

void SimPanTilt::Angles(double* pan_rad, double* tilt_rad) const {
  *pan_rad = pan_now_.load(std::memory_order_relaxed);
  *tilt_rad = tilt_now_.load(std::memory_order_relaxed);
}

// --- Cameras -----------------------------------------------------------------

SimCameras::SimCameras(const RobotConfig& config, const sim::World* world, SimBase* base, const SimPanTilt* pan_tilt,
                       const control::LoopClock* clock)
    : config_(config),
      world_(world),
      base_(base),
      pan_tilt_(pan_tilt),
      clock_(clock != nullptr ? clock : &default_clock_) {}

SimCameras::~SimCameras() { Deactivate(); }

absl::Status SimCameras::Configure() {
  auto fail = [&](const absl::Status& s) {
    return absl::InvalidArgumentError(absl::StrCat(config_.source_file, ": cameras: ", s.message()));
  };
  absl::StatusOr<sim::render::Renderer> renderer = sim::render::Renderer::Create(*world_);
  if (!renderer.ok()) return fail(renderer.status());
  renderer_ = std::make_unique<sim::render::Renderer>(std::move(*renderer));
  absl::StatusOr<sim::render::RgbCamera> rgb = sim::render::RgbCamera::Create(RgbCameraOptionsFromConfig(config_));
  if (!rgb.ok()) return fail(rgb.status());
  rgb_ = std::make_unique<sim::render::RgbCamera>(std::move(*rgb));
  sim::render::DepthCameraOptions depth = DepthCameraOptionsFromConfig(config_);
  absl::StatusOr<sim::render::DepthCamera> stream = sim::render::DepthCamera::Create(depth, config_.sim.seed ^ 0xd3);
  if (!stream.ok()) return fail(stream.status());
  depth_stream_ = std::make_unique<sim::render::DepthCamera>(std::move(*stream));
  depth.point_stride_px = config_.perception.capture_depth_stride_px;
  absl::StatusOr<sim::render::DepthCamera> capture = sim::render::DepthCamera::Create(depth, config_.sim.seed ^ 0xd4);
  if (!capture.ok()) return fail(capture.status());
  depth_capture_ = std::make_unique<sim::render::DepthCamera>(std::move(*capture));
  return absl::OkStatus();
}

void SimCameras::SetStreams(std::function<void(const RgbFrame&)> on_rgb,
                            std::function<void(const DepthFrame&)> on_depth) {
  on_rgb_ = std::move(on_rgb);
  on_depth_ = std::move(on_depth);
}

absl::Status SimCameras::Activate() {
  if (renderer_ == nullptr) return absl::FailedPreconditionError("cameras: Activate before Configure");
  running_ = true;
  thread_ = std::thread([this] { Run(); });
  return absl::OkStatus();
}

void SimCameras::Deactivate() {
  if (!running_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
}

void SimCameras::TakePoses() {
  if (const std::optional<control::PoseHistory::Sample> p = base_->true_poses().Latest()) {
    pose_ = {p->stamp_s, p->pose.x, p->pose.y, p->pose.yaw};
    have_pose_ = true;
  }
}

absl::StatusOr<RgbFrame> SimCameras::RenderRgb() {
  RgbFrame frame;
  frame.stamp_s = pose_.stamp_s;
  pan_tilt_->Angles(&frame.pan_rad, &frame.tilt_rad);
  const sim::Pose2 X_map_base{{pose_.x, pose_.y}, pose_.yaw};
  AVS_RETURN_IF_ERROR(
      rgb_->Capture(*renderer_, *world_, X_map_base, frame.pan_rad, ToSimTilt(frame.tilt_rad), &frame.bgr));
  const sim::render::CameraIntrinsics& K = rgb_->intrinsics();
  frame.intrinsics = {K.width_px, K.height_px, K.fx, K.fy, K.cx, K.cy};
  return frame;
}

absl::StatusOr<DepthFrame> SimCameras::RenderDepth(sim::render::DepthCamera& camera) {
  const sim::Pose2 X_map_base{{pose_.x, pose_.y}, pose_.yaw};
  AVS_ASSIGN_OR_RETURN(sim::render::Rigid3 X_map_optical, camera.PoseOnBase(X_map_base));
  sim::render::DepthPoints points;
  AVS_RETURN_IF_ERROR(camera.CapturePoints(*renderer_, *world_, X_map_optical, &points));
  DepthFrame frame;
  frame.stamp_s = pose_.stamp_s;
  frame.xyz_optical_m = std::move(points.xyz_optical_m);
  frame.point_stride_px = camera.options().point_stride_px;
  frame.range_max_m = static_cast<float>(camera.options().range_max_m);
  return frame;
}

absl::StatusOr<ViewCapture> SimCameras::Capture() {
  std::lock_guard<std::mutex> lock(mu_);
  if (renderer_ == nullptr) return absl::FailedPreconditionError("cameras: not configured");
  TakePoses();
  if (!have_pose_) return absl::UnavailableError("cameras: no robot pose yet");
  ViewCapture capture;
  AVS_ASSIGN_OR_RETURN(capture.rgb, RenderRgb());
  AVS_ASSIGN_OR_RETURN(capture.depth, RenderDepth(*depth_capture_));
  return capture;
}

void SimCameras::Run() {
  const double depth_period_s = depth_stream_->period_s();
  const double rgb_period_s = 1.0 / config_.cameras.rgb.rate_hz;
  double next_depth = clock_->Now(), next_rgb = next_depth;
  bool reported = false;
  while (running_.load()) {
    absl::StatusOr<DepthFrame> depth = absl::UnavailableError("not due");
    absl::StatusOr<RgbFrame> rgb = absl::UnavailableError("not due");
    bool depth_due = false, rgb_due = false;
    {
      std::lock_guard<std::mutex> lock(mu_);
      TakePoses();
      const double now = clock_->Now();
      if (have_pose_ && now >= next_depth) {
        depth_due = true;
        depth = RenderDepth(*depth_stream_);
        next_depth = std::max(next_depth + depth_period_s, now);
      }
      if (have_pose_ && now >= next_rgb) {
        rgb_due = true;
        rgb = RenderRgb();
        next_rgb = std::max(next_rgb + rgb_period_s, now);
      }
    }
    for (const absl::Status& s :
         {depth_due ? depth.status() : absl::OkStatus(), rgb_due ? rgb.status() : absl::OkStatus()}) {
      if (s.ok()) continue;
      render_errors_++;
      if (!reported) std::fprintf(stderr, "avs-onboard: simulated camera: %s\n", std::string(s.message()).c_str());
      reported = true;
    }
    if (depth_due && depth.ok() && on_depth_) on_depth_(*depth);
    if (rgb_due && rgb.ok() && on_rgb_) on_rgb_(*rgb);
    // Wake for the next frame, or within 20 ms of wall time to notice Deactivate.
    const double soon = clock_->LoopAt(control::LoopClock::MonotonicNow() + 0.02);
    clock_->SleepUntil(std::min({next_depth, next_rgb, soon}));
  }
}

}  // namespace avs::onboard::app
