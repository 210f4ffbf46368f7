// The sim backend's pan-tilt unit and cameras against the robot's own camera
// model (camera_rig.h): the same poses for the same angles — which holds only
// if the tilt sign is converted at the sim boundary (command.proto: positive
// up; the render camera: positive down) — images rendered at the angles the
// unit reports, and the streams at their rates of loop time.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

#include "onboard/app/camera_rig.h"
#include "onboard/app/robot_config.h"
#include "onboard/app/sim_hardware.h"
#include "onboard/control/loop_clock.h"
#include "tools/sim/render/camera.h"
#include "tools/sim/world/world_file.h"

namespace avs::onboard::app {
namespace {

namespace render = avs::sim::render;

RobotConfig ShippedConfig() {
  absl::StatusOr<RobotConfig> config = LoadRobotConfig("firmware_config/robot.yaml");
  EXPECT_TRUE(config.ok()) << config.status();
  return *config;
}

// Max |difference| of two transforms' elements.
double Difference(const perception::Rigid3& a, const render::Rigid3& b) {
  double d = 0;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(a.R(r, c) - b.R(r, c)));
  }
  d = std::max({d, std::abs(a.t[0] - b.t.x), std::abs(a.t[1] - b.t.y), std::abs(a.t[2] - b.t.z)});
  return d;
}

TEST(SimCamerasTest, TheRobotsCameraModelIsTheSimulatorsWithTiltPositiveUp) {
  const RobotConfig config = ShippedConfig();
  const render::RgbCameraOptions sim_rgb = RgbCameraOptionsFromConfig(config);
  const control::Pose2 pose{3.0, -2.0, 0.7};
  const sim::Pose2 sim_pose{{pose.x, pose.y}, pose.yaw};
  for (double pan : {0.0, 0.8, -1.5}) {
    for (double tilt_up : {0.0, 0.4, -0.35, -1.2}) {
      const perception::Rigid3 ours = Lift(pose) * X_base_rgb_optical(config.cameras.pan_tilt, pan, tilt_up);
      absl::StatusOr<render::Rigid3> sim =
          render::PanTiltCameraPose(sim_pose, pan, ToSimTilt(tilt_up), sim_rgb.pan_tilt);
      ASSERT_TRUE(sim.ok()) << sim.status();
      EXPECT_LT(Difference(ours, *sim), 1e-12) << "pan " << pan << " tilt " << tilt_up;
      // Positive tilt looks up: the optical axis (z of camera_optical) climbs.
      const double axis_z = ours.R(2, 2);
      if (tilt_up > 0) {
        EXPECT_GT(axis_z, 0.1) << tilt_up;
      } else if (tilt_up < 0) {
        EXPECT_LT(axis_z, -0.1) << tilt_up;
      }
    }
  }
  // The limits carry over with the sign: the sim accepts our extremes.
  const PanTiltConfig& unit = config.cameras.pan_tilt;
  EXPECT_TRUE(render::PanTiltCameraPose(sim_pose, 0, ToSimTilt(unit.tilt_max_rad), sim_rgb.pan_tilt).ok());
  EXPECT_TRUE(render::PanTiltCameraPose(sim_pose, 0, ToSimTilt(unit.tilt_min_rad), sim_rgb.pan_tilt).ok());
  // The depth camera: the shipped mount looks 20° down.
  const perception::Rigid3 depth = Lift(pose) * X_base_depth_optical(config.cameras.depth);
  absl::StatusOr<render::Rigid3> sim_depth =
      render::FixedCameraPose(sim_pose, DepthCameraOptionsFromConfig(config).mount);
  ASSERT_TRUE(sim_depth.ok());
  EXPECT_LT(Difference(depth, *sim_depth), 1e-12);
  EXPECT_NEAR(std::asin(depth.R(2, 2)), -20.0 * M_PI / 180.0, 1e-9);
}

TEST(SimCamerasTest, ThePanTiltUnitSlewsAtItsSpeedAndClampsToItsLimits) {
  PanTiltConfig config;
  config.speed_radps = 0.5;
  SimPanTilt unit(config);
  ASSERT_TRUE(unit.Configure().ok());
  control::PanTiltState state;
  ASSERT_EQ(unit.Write(0.0, 1.0, -0.25), control::IoResult::kOk);
  unit.Read(0.0, &state);
  unit.Read(1.0, &state);
  EXPECT_NEAR(state.pan_rad, 0.5, 1e-12);
  EXPECT_NEAR(state.tilt_rad, -0.25, 1e-12);
  EXPECT_FALSE(state.in_position);
  unit.Read(2.5, &state);
  EXPECT_TRUE(state.in_position);
  double pan = 0, tilt = 0;
  unit.Angles(&pan, &tilt);
  EXPECT_EQ(pan, 1.0);
  EXPECT_EQ(tilt, -0.25);
  unit.Write(2.5, 10.0, 10.0);  // beyond the limits
  unit.Read(20.0, &state);
  EXPECT_DOUBLE_EQ(state.pan_rad, config.pan_max_rad);
  EXPECT_DOUBLE_EQ(state.tilt_rad, config.tilt_max_rad);
  EXPECT_EQ(unit.Write(20.0, std::nan(""), 0.0), control::IoResult::kError);
}

class SimCamerasRig : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = ShippedConfig();
    absl::StatusOr<sim::World> world = sim::LoadWorld(config_.sim.world_file);
    ASSERT_TRUE(world.ok()) << world.status();
    world_ = std::make_unique<sim::World>(std::move(*world));
    base_ = std::make_unique<SimBase>(config_, world_.get());
    ASSERT_TRUE(base_->Configure().ok());
    ASSERT_TRUE(base_->Activate().ok());
    pan_tilt_ = std::make_unique<SimPanTilt>(config_.cameras.pan_tilt);
  }
  // One cycle of the base and the unit at loop time `t` (what the control loop does).
  void Cycle(double t) {
    control::WheelFeedback feedback;
    base_->Read(t, 0.01, &feedback);
    base_->Write(t, 0.01, 0, 0, false);
    control::PanTiltState state;
    pan_tilt_->Read(t, &state);
  }

  RobotConfig config_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<SimBase> base_;
  std::unique_ptr<SimPanTilt> pan_tilt_;
};

TEST_F(SimCamerasRig, CapturesRenderAtTheAnglesTheUnitReportsWithTiltPositiveUp) {
  SimCameras cameras(config_, world_.get(), base_.get(), pan_tilt_.get(), nullptr);
  ASSERT_TRUE(cameras.Configure().ok());
  const double pan = 0.3, tilt_up = -0.4;  // looking down the corridor at the floor
  pan_tilt_->Write(0.0, pan, tilt_up);
  for (int i = 0; i <= 200; ++i) Cycle(i * 0.01);
  absl::StatusOr<ViewCapture> capture = cameras.Capture();
  ASSERT_TRUE(capture.ok()) << capture.status();
  EXPECT_DOUBLE_EQ(capture->rgb.pan_rad, pan);
  EXPECT_DOUBLE_EQ(capture->rgb.tilt_rad, tilt_up);
  EXPECT_NEAR(capture->rgb.stamp_s, 2.0, 1e-9);
  ASSERT_EQ(capture->rgb.bgr.type(), CV_8UC3);
  EXPECT_EQ(capture->rgb.bgr.cols, config_.cameras.rgb.width_px);
  EXPECT_EQ(capture->rgb.intrinsics, RgbIntrinsics(config_.cameras.rgb));
  // The same picture as the simulator's camera at the converted tilt, and not
  // the one at the unconverted tilt (which looks 0.4 rad up).
  render::Renderer renderer = *render::Renderer::Create(*world_);
  const render::RgbCamera camera = *render::RgbCamera::Create(RgbCameraOptionsFromConfig(config_));
  const sim::Pose2 start = world_->robot_start();  // the wheels were never turned
  cv::Mat expected, wrong;
  ASSERT_TRUE(camera.Capture(renderer, *world_, start, pan, ToSimTilt(tilt_up), &expected).ok());
  ASSERT_TRUE(camera.Capture(renderer, *world_, start, pan, tilt_up, &wrong).ok());
  EXPECT_EQ(cv::norm(capture->rgb.bgr, expected, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(capture->rgb.bgr, wrong, cv::NORM_L1) / capture->rgb.bgr.total(), 5.0);
  // The capture's depth is the denser cloud; every point within range.
  EXPECT_EQ(capture->depth.point_stride_px, config_.perception.capture_depth_stride_px);
  ASSERT_GT(capture->depth.xyz_optical_m.size(), 3000u);
  for (size_t i = 2; i < capture->depth.xyz_optical_m.size(); i += 3) {
    ASSERT_GE(capture->depth.xyz_optical_m[i], config_.cameras.depth.range_min_m - 1e-3);
    ASSERT_LE(capture->depth.xyz_optical_m[i], config_.cameras.depth.range_max_m + 1e-3);
  }
}

TEST_F(SimCamerasRig, StreamsAtTheirRatesOfLoopTime) {
  // At time scale 5, 1 s of wall time is 5 s of loop time: about 50 depth
  // frames (10 Hz) and 5 images (1 Hz). Bounds are loose (a shared machine);
  // at scale 1 there would be at most 11 and 2.
  const control::LoopClock clock(5.0);
  SimCameras cameras(config_, world_.get(), base_.get(), pan_tilt_.get(), &clock);
  ASSERT_TRUE(cameras.Configure().ok());
  std::atomic<int> depth_frames{0}, rgb_frames{0};
  std::mutex mu;
  DepthFrame last_depth;
  cameras.SetStreams(
      [&](const RgbFrame& f) {
        EXPECT_EQ(f.bgr.type(), CV_8UC3);
        rgb_frames++;
      },
      [&](const DepthFrame& f) {
        std::lock_guard<std::mutex> lock(mu);
        last_depth = f;
        depth_frames++;
      });
  std::atomic<bool> stop{false};
  std::thread loop([&] {
    while (!stop) {
      Cycle(clock.Now());
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  ASSERT_TRUE(cameras.Activate().ok());
  std::this_thread::sleep_for(std::chrono::seconds(1));
  cameras.Deactivate();
  stop = true;
  loop.join();
  EXPECT_GE(depth_frames.load(), 15);
  EXPECT_LE(depth_frames.load(), 52);
  EXPECT_GE(rgb_frames.load(), 3);
  EXPECT_LE(rgb_frames.load(), 6);
  EXPECT_EQ(cameras.render_errors(), 0u);
  std::lock_guard<std::mutex> lock(mu);
  EXPECT_EQ(last_depth.point_stride_px, config_.cameras.depth.point_stride_px);
  EXPECT_GT(last_depth.xyz_optical_m.size(), 300u) << "the corridor floor and walls are in view";
  EXPECT_LE(last_depth.xyz_optical_m.size(), 3u * 80 * 60);
}

}  // namespace
}  // namespace avs::onboard::app
