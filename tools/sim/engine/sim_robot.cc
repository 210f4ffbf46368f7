#include "tools/sim/engine/sim_robot.h"

#include <algorithm>
#include <chrono>

#include "absl/strings/str_cat.h"
#include "onboard/common/status_macros.h"

namespace avs::sim {
namespace {

std::chrono::nanoseconds ToNs(double s) { return std::chrono::nanoseconds(static_cast<int64_t>(s * 1e9)); }

// LaserSim needs a positive rate even when this robot's laser is off.
LaserOptions ValidLaser(LaserOptions o) {
  if (!(o.rate_hz > 0)) o.rate_hz = 10.0;
  return o;
}

}  // namespace

SimRobot::SimRobot(const World* world, const SimRobotOptions& options)
    : world_(world),
      body_(options.body, options.start, options.seed),
      laser_(ValidLaser(options.laser), options.seed ^ 0x5bd1e995),
      laser_on_(options.laser.rate_hz > 0) {}

absl::StatusOr<std::unique_ptr<SimRobot>> SimRobot::Create(const World* world, SimRobotOptions options,
                                                           onboard::hal::CanBusInterface* drives_bus) {
  if (world->RoomAt(options.start.p) < 0) {
    return absl::InvalidArgumentError(absl::StrCat("start pose (", options.start.p.x, ", ", options.start.p.y,
                                                   ") is outside every room of world '", world->name(), "'"));
  }
  if (world->obstacles()
          .CircleCollision(options.start.p, options.body.body_radius_m, HeightBand{0.0, options.body.body_height_m})
          .has_value()) {
    return absl::InvalidArgumentError(absl::StrCat("start pose (", options.start.p.x, ", ", options.start.p.y,
                                                   ") collides with an obstacle of world '", world->name(), "'"));
  }
  size_t left = options.drives.axes.size(), right = left;
  for (size_t i = 0; i < options.drives.axes.size(); ++i) {
    if (options.drives.axes[i].name == "left") left = i;
    if (options.drives.axes[i].name == "right") right = i;
  }
  if (left == options.drives.axes.size() || right == options.drives.axes.size()) {
    return absl::InvalidArgumentError("drives.axes: the robot needs one axis named 'left' and one named 'right'");
  }
  std::unique_ptr<SimRobot> robot(new SimRobot(world, options));
  robot->left_ = left;
  robot->right_ = right;
  if (drives_bus != nullptr) {
    AVS_ASSIGN_OR_RETURN(robot->drives_, SimDriveGroup::Create(options.drives, options.drive_dynamics, drives_bus));
  }
  if (options.cameras) {
    if (!(options.rgb_rate_hz > 0)) return absl::InvalidArgumentError("rgb_rate_hz must be > 0");
    AVS_ASSIGN_OR_RETURN(render::Renderer renderer, render::Renderer::Create(*world));
    robot->renderer_ = std::make_unique<render::Renderer>(std::move(renderer));
    AVS_ASSIGN_OR_RETURN(render::DepthCamera depth, render::DepthCamera::Create(options.depth, options.seed ^ 0xd3));
    robot->depth_camera_ = std::make_unique<render::DepthCamera>(std::move(depth));
    AVS_ASSIGN_OR_RETURN(render::RgbCamera rgb, render::RgbCamera::Create(options.rgb));
    robot->rgb_camera_ = std::make_unique<render::RgbCamera>(std::move(rgb));
    robot->rgb_period_s_ = 1.0 / options.rgb_rate_hz;
  }
  return robot;
}

void SimRobot::StepTo(double t_s) noexcept {
  double left = 0, right = 0;
  if (drives_ != nullptr && t_s > t_s_) {
    drives_->Step(ToNs(t_s), ToNs(t_s - t_s_));
    left = drives_->drive(left_).wheel_velocity_radps();
    right = drives_->drive(right_).wheel_velocity_radps();
  }
  Advance(t_s, left, right);
}

void SimRobot::StepTo(double t_s, double left_radps, double right_radps) noexcept {
  Advance(t_s, left_radps, right_radps);
}

void SimRobot::Advance(double t_s, double left_radps, double right_radps) noexcept {
  if (!(t_s > t_s_)) return;
  body_.SetWheelVelocityCommand(left_radps, right_radps);
  body_.Step(*world_, t_s - t_s_);
  t_s_ = t_s;
  if (depth_camera_ != nullptr && t_s_ >= next_depth_s_) {
    next_depth_s_ = std::max(next_depth_s_ + depth_camera_->period_s(), t_s_);
    absl::StatusOr<render::Rigid3> pose = depth_camera_->PoseOnBase(body_.X_map_base());
    if (pose.ok() && depth_camera_->CapturePoints(*renderer_, *world_, *pose, &depth_points_).ok()) {
      depth_ready_ = true;
    } else {
      ++camera_errors_;
    }
  }
  if (rgb_camera_ != nullptr && t_s_ >= next_rgb_s_) {
    next_rgb_s_ = std::max(next_rgb_s_ + rgb_period_s_, t_s_);
    if (rgb_camera_->Capture(*renderer_, *world_, body_.X_map_base(), pan_rad_, tilt_rad_, &rgb_).ok()) {
      rgb_ready_ = true;
    } else {
      ++camera_errors_;
    }
  }
  if (laser_on_ && t_s_ >= next_scan_s_) {
    laser_.ScanInto(*world_, body_.X_map_base(), t_s_, &scan_);
    scan_ready_ = true;
    next_scan_s_ += laser_.period_s();
    if (next_scan_s_ <= t_s_) next_scan_s_ = t_s_ + laser_.period_s();
  }
}

absl::Status SimRobot::SetPanTilt(double pan_rad, double tilt_rad) {
  if (rgb_camera_ == nullptr) return absl::FailedPreconditionError("this simulated robot has no cameras");
  // Validates the angles against the unit's limits.
  AVS_RETURN_IF_ERROR(rgb_camera_->At(body_.X_map_base(), pan_rad, tilt_rad).status());
  pan_rad_ = pan_rad;
  tilt_rad_ = tilt_rad;
  return absl::OkStatus();
}

absl::StatusOr<render::PinholeCamera> SimRobot::CaptureRgb(cv::Mat* bgr) {
  if (rgb_camera_ == nullptr) return absl::FailedPreconditionError("this simulated robot has no cameras");
  AVS_ASSIGN_OR_RETURN(render::PinholeCamera camera, rgb_camera_->At(body_.X_map_base(), pan_rad_, tilt_rad_));
  AVS_RETURN_IF_ERROR(rgb_camera_->Capture(*renderer_, *world_, body_.X_map_base(), pan_rad_, tilt_rad_, bgr));
  return camera;
}

}  // namespace avs::sim
