// One simulated robot in a world, stepped on simulated time (DESIGN.md §6): its
// body (sim::DiffDriveRobot: collisions, wheel slip as odometry noise), its two
// CiA 402 wheel drives answering on a CAN bus (tools/sim/drives), and its laser
// (sim::LaserSim at its rate). What the robot's software sees is only the CAN
// bus and the sensor outputs — the same as on the real robot.
//
// Use: the caller owns the drives' bus endpoint (configured and activated) and
// calls StepTo(t) with increasing simulated times; each call lets the drives
// act on the frames received since the last call, moves the body with the
// wheel speeds the drives produce, and takes a laser scan whenever one is due.
// Or, with the drives elsewhere (another process), StepTo(t, left, right)
// moves the body with wheel speeds reported by them.
//
// Invariants: no clock, no threads; StepTo does not allocate once the first
// scan and frames have sized their buffers. Deterministic for a seed.
#pragma once

#include <memory>

#include "absl/status/statusor.h"
#include "onboard/drivers/canopen/drives_config.h"
#include "onboard/hal/can/can_bus_interface.h"
#include "opencv2/core.hpp"
#include "tools/sim/drives/sim_drive_group.h"
#include "tools/sim/render/depth_camera.h"
#include "tools/sim/render/renderer.h"
#include "tools/sim/render/rgb_camera.h"
#include "tools/sim/world/diff_drive.h"
#include "tools/sim/world/laser.h"
#include "tools/sim/world/world.h"

namespace avs::sim {

struct SimRobotOptions {
  Pose2 start;  // X_map_base at t = 0
  DiffDriveOptions body;
  canopen::DrivesConfig drives;  // axes named "left" and "right"
  SimDriveDynamics drive_dynamics;
  LaserOptions laser;  // rate_hz <= 0: no laser here (it is simulated elsewhere)
  // Cameras (DESIGN.md §6): the depth camera on its fixed mount at its rate,
  // and the RGB camera on the pan-tilt unit at rgb_rate_hz (the robot's low-rate
  // image stream; PROCESSVIEW captures on demand with CaptureRgb). Off unless
  // `cameras` (they need the renderer: about 76 ms to build for cas_floor).
  bool cameras = false;
  double rgb_rate_hz = 1.0;
  render::DepthCameraOptions depth;
  render::RgbCameraOptions rgb;
  uint64_t seed = 1;
};

class SimRobot {
 public:
  // `world` must outlive the robot. `drives_bus` (may be null: drives run
  // elsewhere) must outlive it too. Fails on a start pose outside every room
  // or in collision, or a drives config without "left" and "right".
  static absl::StatusOr<std::unique_ptr<SimRobot>> Create(const World* world, SimRobotOptions options,
                                                          onboard::hal::CanBusInterface* drives_bus);

  // Advances simulated time to t_s (>= the previous call's).
  void StepTo(double t_s) noexcept;
  void StepTo(double t_s, double left_radps, double right_radps) noexcept;

  // The newest scan and whether one was taken since the last TakeScan().
  bool scan_ready() const { return scan_ready_; }
  const LaserScan& TakeScan() {
    scan_ready_ = false;
    return scan_;
  }

  // Camera outputs (with `cameras`): the newest frame and whether one was
  // taken since the last Take.
  bool depth_ready() const { return depth_ready_; }
  const render::DepthPoints& TakeDepth() {
    depth_ready_ = false;
    return depth_points_;
  }
  bool rgb_ready() const { return rgb_ready_; }
  const cv::Mat& TakeRgb() {
    rgb_ready_ = false;
    return rgb_;
  }
  // The pan-tilt unit: the RGB camera looks this way from now on.
  absl::Status SetPanTilt(double pan_rad, double tilt_rad);
  // One RGB image now (for PROCESSVIEW), and the camera it was taken with.
  absl::StatusOr<render::PinholeCamera> CaptureRgb(cv::Mat* bgr);

  double time_s() const { return t_s_; }
  const Pose2& X_map_base() const { return body_.X_map_base(); }
  const DiffDriveRobot& body() const { return body_; }
  int collisions() const { return body_.collision_count(); }
  SimDriveGroup* drives() { return drives_.get(); }
  const World& world() const { return *world_; }

 private:
  SimRobot(const World* world, const SimRobotOptions& options);
  void Advance(double t_s, double left_radps, double right_radps) noexcept;

  const World* world_;
  DiffDriveRobot body_;
  LaserSim laser_;
  bool laser_on_;
  std::unique_ptr<SimDriveGroup> drives_;
  size_t left_ = 0, right_ = 1;
  double t_s_ = 0;
  double next_scan_s_ = 0;
  LaserScan scan_;
  bool scan_ready_ = false;
  // Cameras.
  std::unique_ptr<render::Renderer> renderer_;
  std::unique_ptr<render::DepthCamera> depth_camera_;
  std::unique_ptr<render::RgbCamera> rgb_camera_;
  double rgb_period_s_ = 0;
  double next_depth_s_ = 0, next_rgb_s_ = 0;
  double pan_rad_ = 0, tilt_rad_ = 0;
  render::DepthPoints depth_points_;
  bool depth_ready_ = false;
  cv::Mat rgb_;
  bool rgb_ready_ = false;
  uint64_t camera_errors_ = 0;
};

}  // namespace avs::sim
