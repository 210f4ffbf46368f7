// The `sim` hardware backend of avs-onboard: the robot simulated against a world
// file by tools/sim (DESIGN.md §1: the same binary as on the robot, only the
// hardware backend differs), stepped by the control loop itself so simulated
// time is the loop's time.
//
// Base: the control loop drives real CANopen code — DriveBase (CiA 402 master)
// on the configured CAN bus. With `can.transport: in_process` the simulated
// drives sit on the same in-process bus inside sim::SimRobot and are stepped
// each cycle; with `udp` they are another process (avs-sim-drives) and the body
// follows the wheel speeds they report. Either way the control loop's odometry
// comes from the drives' encoder TPDOs; the body's true motion has wheel slip
// (odometry noise per the config) and stops at obstacles (counted collisions).
// The drive master resets transient communication faults by itself
// (drives.auto_reset_comm_faults; see DriveBase) and logs each reset to stderr.
// Laser: a thread at 10 Hz casts the URG-like scan (sim::LaserSim: 240°, 0.36°,
// 5.6 m, range noise) from the true pose and hands it to the loop (SPSC) and to
// the link — as a real laser driver's thread would.
//
// Pan-tilt unit (SimPanTilt): slews to the commanded angles at
// cameras.pan_tilt.speed_radps of loop time, on the loop thread.
// Cameras (SimCameras, with cameras.enabled): the simulator's own camera
// models (tools/sim/render: the z-buffer renderer, the RGB camera on the
// pan-tilt unit, the Kinect-like depth camera on its fixed mount), rendered
// from the true pose on a camera thread at their rates of loop time — not in
// sim::SimRobot::StepTo, which runs on the control thread here and must not
// render (10 ms per RGB frame, with allocation). The render camera counts tilt
// positive DOWN, the robot (command.proto) positive UP: ToSimTilt converts, at
// this boundary only.
//
// Time: every thread here runs on the loop clock (control/loop_clock.h), so
// with --time-scale X the laser, the cameras and the drives run X times as fast
// as the wall clock, in step with the control loop.
//
// Thread-safety: Read/Write run on the loop thread (RT-safe: no allocation);
// the laser thread reads the true pose through an SPSC queue, the camera
// thread through a seqlocked pose history, the pan-tilt angles through atomics.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include "onboard/app/camera_interface.h"
#include "onboard/app/drive_base.h"
#include "onboard/app/robot_config.h"
#include "onboard/common/spsc_queue.h"
#include "onboard/control/hardware_interface.h"
#include "onboard/control/loop_clock.h"
#include "onboard/control/pose_history.h"
#include "onboard/hal/can/in_process_bus.h"
#include "tools/sim/engine/sim_robot.h"
#include "tools/sim/render/depth_camera.h"
#include "tools/sim/render/renderer.h"
#include "tools/sim/render/rgb_camera.h"
#include "tools/sim/world/laser.h"
#include "tools/sim/world/world.h"

namespace avs::onboard::app {

// The simulated robot a robot config describes: body geometry from `base`,
// drives from `drives` and `sim_drives`, laser from `laser`, noise and start pose
// from `hardware.sim` (the world's robot.start unless overridden), camera models
// from `cameras` — with `cameras` off: avs-onboard renders them on its own
// thread (SimCameras), a caller that wants SimRobot to render them turns it on.
sim::SimRobotOptions SimRobotOptionsFromConfig(const RobotConfig& config, const sim::World& world);
sim::LaserOptions LaserOptionsFromConfig(const RobotConfig& config);
sim::render::RgbCameraOptions RgbCameraOptionsFromConfig(const RobotConfig& config);
sim::render::DepthCameraOptions DepthCameraOptionsFromConfig(const RobotConfig& config);

// The render camera's tilt (positive down) for a robot tilt (positive up).
inline double ToSimTilt(double tilt_up_rad) { return -tilt_up_rad; }

struct TruePose {
  double stamp_s = 0;
  double x = 0, y = 0, yaw = 0;
};

class SimBase : public control::BaseInterface {
 public:
  SimBase(const RobotConfig& config, const sim::World* world);
  ~SimBase() override;
  absl::Status Configure() override;
  absl::Status Activate() override;
  control::IoResult Read(double now_s, double period_s, control::WheelFeedback* out) noexcept override;
  control::IoResult Write(double now_s, double period_s, double left_radps, double right_radps,
                          bool quick_stop) noexcept override;
  void RequestFaultReset() noexcept override;
  void Deactivate() override;

  // True poses each cycle: a queue for the laser thread, and the latest ones
  // for any reader (the cameras).
  common::SpscQueue<TruePose>& poses() { return poses_; }
  const control::PoseHistory& true_poses() const { return true_poses_; }
  uint64_t collisions() const { return collisions_.load(); }
  const DriveBase* drive_base() const { return drive_base_.get(); }

 private:
  const RobotConfig& config_;
  const sim::World* world_;
  std::unique_ptr<hal::InProcessBus> bus_;              // in_process only
  std::unique_ptr<hal::CanBusInterface> sim_endpoint_;  // in_process only: the drives' side
  std::unique_ptr<hal::CanBusInterface> master_bus_;    // DriveBase's bus
  std::unique_ptr<DriveBase> drive_base_;
  std::unique_ptr<sim::SimRobot> robot_;
  double t0_s_ = -1;  // loop time of the first Read: simulated time 0
  std::atomic<uint64_t> collisions_{0};
  common::SpscQueue<TruePose> poses_{64};
  control::PoseHistory true_poses_;  // map frame
};

class SimLaser : public control::LaserInterface {
 public:
  // `publish` receives every scan as telemetry (called on the laser thread).
  SimLaser(const RobotConfig& config, const sim::World* world, SimBase* base,
           std::function<void(const control::LaserFrame&)> publish, const control::LoopClock* clock = nullptr);
  ~SimLaser() override;
  absl::Status Configure() override;
  absl::Status Activate() override;
  control::IoResult Read(double now_s, control::LaserFrame* out) noexcept override;
  void Deactivate() override;

 private:
  void Run();

  const RobotConfig& config_;
  const sim::World* world_;
  SimBase* base_;
  std::function<void(const control::LaserFrame&)> publish_;
  control::LoopClock default_clock_;
  const control::LoopClock* clock_;
  common::SpscQueue<control::LaserFrame> scans_{4};
  std::atomic<bool> running_{false};
  std::thread thread_;
};

class SimPanTilt : public control::PanTiltInterface {
 public:
  explicit SimPanTilt(const PanTiltConfig& config) : config_(config) {}
  absl::Status Configure() override;
  absl::Status Activate() override { return absl::OkStatus(); }
  control::IoResult Read(double now_s, control::PanTiltState* out) noexcept override;
  // Targets beyond the limits are clamped to them.
  control::IoResult Write(double now_s, double pan_rad, double tilt_rad) noexcept override;
  void Deactivate() override {}
  // The unit's angles now (tilt positive up); any thread.
  void Angles(double* pan_rad, double* tilt_rad) const;

 private:
  const PanTiltConfig config_;
  double target_pan_ = 0, target_tilt_ = 0;
  double pan_ = 0, tilt_ = 0;
  double last_s_ = -1;
  std::atomic<double> pan_now_{0}, tilt_now_{0};
};

class SimCameras : public CameraInterface {
 public:
  // All must outlive the cameras; `clock` may be null (time scale 1).
  SimCameras(const RobotConfig& config, const sim::World* world, SimBase* base, const SimPanTilt* pan_tilt,
             const control::LoopClock* clock);
  ~SimCameras() override;
  absl::Status Configure() override;
  void SetStreams(std::function<void(const RgbFrame&)> on_rgb,
                  std::function<void(const DepthFrame&)> on_depth) override;
  absl::Status Activate() override;
  absl::StatusOr<ViewCapture> Capture() override;
  void Deactivate() override;

  uint64_t render_errors() const { return render_errors_.load(); }

 private:
  void Run();
  void TakePoses();                                                          // mu_ held
  absl::StatusOr<RgbFrame> RenderRgb();                                      // mu_ held
  absl::StatusOr<DepthFrame> RenderDepth(sim::render::DepthCamera& camera);  // mu_ held

  const RobotConfig& config_;
  const sim::World* world_;
  SimBase* base_;
  const SimPanTilt* pan_tilt_;
  control::LoopClock default_clock_;
  const control::LoopClock* clock_;
  std::function<void(const RgbFrame&)> on_rgb_;
  std::function<void(const DepthFrame&)> on_depth_;

  std::mutex mu_;  // the renderer and cameras (stream thread vs Capture), the pose
  std::unique_ptr<sim::render::Renderer> renderer_;
  std::unique_ptr<sim::render::RgbCamera> rgb_;
  std::unique_ptr<sim::render::DepthCamera> depth_stream_;   // the streamed (sparse) cloud
  std::unique_ptr<sim::render::DepthCamera> depth_capture_;  // PROCESSVIEW's denser one
  TruePose pose_;
  bool have_pose_ = false;

  std::atomic<uint64_t> render_errors_{0};
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace avs::onboard::app
