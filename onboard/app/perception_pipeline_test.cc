// The perception pipeline on the sim backend with the real control loop, no
// link: three_rooms with a cereal box on the kitchen table, the robot starting
// in the kitchen. A ProcessView (in odom, as the link hands it over) that looks
// at the box from 1.5 m ends SUCCEEDED with a cereal_box detection in the map
// frame where the box is; one that looks away ends SUCCEEDED with none; the
// streams deliver depth points with their sensor pose, appearance descriptors,
// JPEG images and landmark frames.
#include "onboard/app/perception_pipeline.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <mutex>
#include <numbers>
#include <thread>

#include "onboard/app/camera_rig.h"
#include "onboard/app/sim_hardware.h"
#include "onboard/control/control_loop.h"
#include "tools/sim/world/world_file.h"

namespace avs::onboard::app {
namespace {

constexpr double kPi = std::numbers::pi;

// Pose of a map-frame pose in odom, given the pose of odom in map.
control::Pose2 InOdom(const control::Pose2& odom_in_map, const control::Pose2& p) {
  const double dx = p.x - odom_in_map.x, dy = p.y - odom_in_map.y;
  const double c = std::cos(odom_in_map.yaw), s = std::sin(odom_in_map.yaw);
  return {c * dx + s * dy, -s * dx + c * dy, std::remainder(p.yaw - odom_in_map.yaw, 2 * kPi)};
}

// The simulated cameras, with a switch that makes a view's capture fail the way
// an unplugged camera does (the streams go on).
class SwitchableCamera : public CameraInterface {
 public:
  explicit SwitchableCamera(CameraInterface* camera) : camera_(camera) {}
  absl::Status Configure() override { return camera_->Configure(); }
  void SetStreams(std::function<void(const RgbFrame&)> on_rgb,
                  std::function<void(const DepthFrame&)> on_depth) override {
    camera_->SetStreams(std::move(on_rgb), std::move(on_depth));
  }
  absl::Status Activate() override { return camera_->Activate(); }
  absl::StatusOr<ViewCapture> Capture() override {
    if (fail_captures.load()) return absl::UnavailableError("camera: no frame (device gone)");
    return camera_->Capture();
  }
  void Deactivate() override { camera_->Deactivate(); }
  std::atomic<bool> fail_captures{false};

 private:
  CameraInterface* const camera_;
};

struct Rig {
  RobotConfig config;
  std::unique_ptr<sim::World> world;
  cv::Vec3d p_map_box;  // the cereal box's centre
  control::Pose2 start;
  std::shared_ptr<const perception::ObjectDetector> detector;
  control::LinkHealth health;
  common::SpscQueue<control::ControlCommand> commands{8};
  common::SpscQueue<control::CommandDone> done{8};
  common::SpscQueue<control::StatusSample> status{64};
  common::SpscQueue<control::CaptureRequest> requests{4};
  common::SpscQueue<control::CaptureDone> captured{4};
  control::PoseHistory poses;
  link::ViewResults results;
  control::LoopClock clock;
  std::unique_ptr<SimBase> base;
  std::unique_ptr<SimLaser> laser;
  std::unique_ptr<SimPanTilt> pan_tilt;
  std::unique_ptr<SimCameras> cameras;
  std::unique_ptr<SwitchableCamera> camera;  // what the pipeline uses: `cameras`, or a failing capture
  std::unique_ptr<PerceptionPipeline> pipeline;
  std::unique_ptr<control::ControlLoop> loop;
  std::mutex mu;
  std::vector<avs::v1::Telemetry> telemetry;
  std::atomic<bool> draining{true};
  std::thread drain;  // the link's job: empty the status queue

  absl::Status Start() {
    absl::StatusOr<RobotConfig> loaded = LoadRobotConfig("firmware_config/robot.yaml");
    if (!loaded.ok()) return loaded.status();
    config = *loaded;
    config.control.realtime_priority = 0;
    start = {7.5, 3.2, -kPi / 2};
    config.sim.has_start = true;
    config.sim.start = {start.x, start.y, start.yaw};
    absl::StatusOr<sim::World> rooms = sim::LoadWorld(config.sim.world_file);
    if (!rooms.ok()) return rooms.status();
    sim::ObjectSpec box;
    box.id = "target";
    box.label = *sim::ParseObjectLabel("cereal_box");
    box.on = "k_table";
    box.offset = {0.35, 0.0};
    box.yaw_rad = kPi / 2;  // its front (local −y) faces east
    absl::StatusOr<sim::World> with_box = sim::WithObjects(*rooms, {box});
    if (!with_box.ok()) return with_box.status();
    world = std::make_unique<sim::World>(std::move(*with_box));
    const sim::Object& o = world->objects()[static_cast<size_t>(world->FindObject("target"))];
    p_map_box = {o.X_map_object.p.x, o.X_map_object.p.y, o.z_m + 0.5 * o.size_m[2]};

    // The detector for the box and three kitchen landmarks (fewer labels: a
    // faster start than the robot's full library).
    absl::StatusOr<perception::ModelLibrary> all = perception::LoadModelLibrary(config.perception.models_index);
    if (!all.ok()) return all.status();
    perception::ModelLibrary models;
    for (const char* label : {"cereal_box", "coffee_machine", "microwave", "fridge"}) {
      models.objects.push_back(*all->Find(label));
    }
    absl::StatusOr<std::unique_ptr<perception::ObjectDetector>> created =
        perception::ObjectDetector::Create(models, config.perception.detector);
    if (!created.ok()) return created.status();
    detector = std::move(*created);
    absl::StatusOr<std::vector<std::string>> landmarks = LandmarkLabels(config, models);
    if (!landmarks.ok()) return landmarks.status();

    base = std::make_unique<SimBase>(config, world.get());
    laser = std::make_unique<SimLaser>(config, world.get(), base.get(), nullptr, &clock);
    pan_tilt = std::make_unique<SimPanTilt>(config.cameras.pan_tilt);
    cameras = std::make_unique<SimCameras>(config, world.get(), base.get(), pan_tilt.get(), &clock);
    for (absl::Status s : {base->Configure(), laser->Configure(), pan_tilt->Configure(), cameras->Configure()}) {
      if (!s.ok()) return s;
    }
    camera = std::make_unique<SwitchableCamera>(cameras.get());
    PerceptionPipeline::Ports ports{
        camera.get(), &poses, &clock, &requests, &captured, &results, [this](avs::v1::Telemetry t) {
          std::lock_guard<std::mutex> lock(mu);
          telemetry.push_back(std::move(t));
        }};
    absl::StatusOr<std::unique_ptr<PerceptionPipeline>> p =
        PerceptionPipeline::Create(config, detector, *landmarks, std::move(ports));
    if (!p.ok()) return p.status();
    pipeline = std::move(*p);
    pipeline->Start();
    for (absl::Status s : {base->Activate(), laser->Activate(), pan_tilt->Activate(), cameras->Activate()}) {
      if (!s.ok()) return s;
    }
    health.last_server_message_s = 1e18;  // the server never goes silent here
    loop = std::make_unique<control::ControlLoop>(config.control, base.get(), laser.get(), &health, &commands, &done,
                                                  &status);
    loop->SetClock(&clock);
    loop->AttachPerception({pan_tilt.get(), &requests, &captured, &poses});
    loop->Start();
    drain = std::thread([this] {
      control::StatusSample s;
      while (draining) {
        while (status.TryPop(&s)) {
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
    return absl::OkStatus();
  }

  ~Rig() {
    if (loop) loop->Stop();
    if (cameras) cameras->Deactivate();
    if (pipeline) pipeline->Stop();
    if (laser) laser->Deactivate();
    if (base) base->Deactivate();
    draining = false;
    if (drain.joinable()) drain.join();
  }

  // Sends a ProcessView (view pose in the map frame) for the box and waits for its end.
  std::optional<control::CommandDone> View(uint64_t id, const control::Pose2& view_map, double pan, double tilt) {
    control::ControlCommand c;
    c.id = id;
    c.kind = control::CommandKind::kProcessView;
    c.waypoint_count = 1;
    c.waypoints_odom[0] = InOdom(start, view_map);
    c.align_yaw = true;
    c.pan_rad = pan;
    c.tilt_rad = tilt;
    c.view_id = 1000 + id;
    c.odom_in_map = start;  // odometry starts at the start pose
    c.labels.count = 1;
    c.labels.ids[0] = 0;  // cereal_box
    if (!commands.TryPush(c)) return std::nullopt;
    control::CommandDone d;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(90);
    while (std::chrono::steady_clock::now() < deadline) {
      if (done.TryPop(&d)) return d;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return std::nullopt;
  }

  template <typename F>
  int Count(F&& predicate) {
    std::lock_guard<std::mutex> lock(mu);
    int n = 0;
    for (const avs::v1::Telemetry& t : telemetry) n += predicate(t) ? 1 : 0;
    return n;
  }
};

class PerceptionPipelineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    rig_ = new Rig;
    const absl::Status s = rig_->Start();
    ASSERT_TRUE(s.ok()) << s;
  }
  static void TearDownTestSuite() {
    delete rig_;
    rig_ = nullptr;
  }
  static Rig* rig_;
};

Rig* PerceptionPipelineTest::rig_ = nullptr;

TEST_F(PerceptionPipelineTest, AViewOfTheBoxFindsItWhereItIsAndOneAwayFindsNothing) {
  Rig& rig = *rig_;
  // 1.5 m east of the box, facing it, the camera tilted down at its centre.
  const control::Pose2 view{rig.p_map_box[0] + 1.5, rig.p_map_box[1], kPi};
  const double tilt_up = -std::atan2(rig.config.cameras.pan_tilt.center_m[2] - rig.p_map_box[2], 1.5);
  std::optional<control::CommandDone> done = rig.View(1, view, 0.0, tilt_up);
  ASSERT_TRUE(done) << "the view did not end";
  EXPECT_EQ(done->outcome, control::CommandOutcome::kSucceeded);
  std::optional<link::ViewOutcome> outcome = rig.results.Take(1);
  ASSERT_TRUE(outcome);
  EXPECT_EQ(outcome->error, "");
  const std::vector<avs::v1::Detection>* detections = &outcome->detections;
  ASSERT_FALSE(detections->empty()) << "the box was not found";
  const avs::v1::Detection& d = detections->front();
  EXPECT_EQ(d.label(), "cereal_box");
  EXPECT_EQ(d.view_id(), 1001u);
  EXPECT_EQ(d.header().frame_id(), "map");
  const double error = std::hypot(d.position().x() - rig.p_map_box[0], d.position().y() - rig.p_map_box[1],
                                  d.position().z() - rig.p_map_box[2]);
  EXPECT_LT(error, 0.3) << "at " << d.position().x() << ", " << d.position().y() << ", " << d.position().z();
  RecordProperty("position_error_m", std::to_string(error));
  // The robot is where the view is (odometry noise aside).
  EXPECT_NEAR(done->pose_odom.x, InOdom(rig.start, view).x, 0.2);
  EXPECT_NEAR(done->pose_odom.y, InOdom(rig.start, view).y, 0.2);

  // The same place facing the other way (east, at the kitchen wall).
  done = rig.View(2, {view.x, view.y, 0.0}, 0.0, tilt_up);
  ASSERT_TRUE(done);
  EXPECT_EQ(done->outcome, control::CommandOutcome::kSucceeded);
  outcome = rig.results.Take(2);
  ASSERT_TRUE(outcome);
  detections = &outcome->detections;
  EXPECT_TRUE(detections->empty()) << detections->front().label();
  EXPECT_EQ(rig.pipeline->stats().views.load(), 2u);
  EXPECT_EQ(rig.pipeline->stats().views_failed.load(), 0u);
}

TEST_F(PerceptionPipelineTest, AViewWhoseCaptureFailsEndsFailedWithTheReason) {
  Rig& rig = *rig_;
  const control::Pose2 view{rig.p_map_box[0] + 1.5, rig.p_map_box[1], kPi};
  const uint64_t failed_before = rig.pipeline->stats().views_failed.load();
  rig.camera->fail_captures = true;
  std::optional<control::CommandDone> done = rig.View(7, view, 0.0, 0.0);
  rig.camera->fail_captures = false;
  ASSERT_TRUE(done) << "the view did not end";
  EXPECT_EQ(done->outcome, control::CommandOutcome::kFailed);
  std::optional<link::ViewOutcome> outcome = rig.results.Take(7);
  ASSERT_TRUE(outcome);
  EXPECT_NE(outcome->error.find("camera: no frame"), std::string::npos) << outcome->error;
  EXPECT_TRUE(outcome->detections.empty());
  EXPECT_EQ(rig.pipeline->stats().views_failed.load(), failed_before + 1);
}

TEST_F(PerceptionPipelineTest, StreamsDepthAppearanceImagesAndLandmarks) {
  Rig& rig = *rig_;
  // Every stream has its turn within a few seconds (depth 5 Hz, images 1 Hz
  // with a JPEG at 0.2 Hz, the first at once, landmarks at 1 Hz).
  auto enough = [&] {
    return rig.Count([](const avs::v1::Telemetry& t) { return t.has_appearance(); }) > 2 &&
           rig.Count([](const avs::v1::Telemetry& t) { return t.has_depth_points(); }) > 5 &&
           rig.Count([](const avs::v1::Telemetry& t) { return t.has_image(); }) >= 1 &&
           rig.pipeline->stats().landmark_frames.load() >= 1;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!enough() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(enough()) << "appearance " << rig.Count([](const auto& t) { return t.has_appearance(); }) << ", depth "
                        << rig.Count([](const auto& t) { return t.has_depth_points(); }) << ", images "
                        << rig.Count([](const auto& t) { return t.has_image(); }) << ", landmark frames "
                        << rig.pipeline->stats().landmark_frames.load();
  std::lock_guard<std::mutex> lock(rig.mu);
  for (const avs::v1::Telemetry& t : rig.telemetry) {
    if (t.has_depth_points()) {
      const avs::v1::DepthPoints& d = t.depth_points();
      ASSERT_EQ(d.points().size(), 12u * d.point_count());
      EXPECT_EQ(d.header().frame_id(), "camera_optical");
      // The sensor sits 1 m up on the base, wherever the robot is.
      EXPECT_NEAR(d.sensor_pose_odom().position().z(), rig.config.cameras.depth.mount_m[2], 1e-9);
      const auto& q = d.sensor_pose_odom().orientation();
      EXPECT_NEAR(q.w() * q.w() + q.x() * q.x() + q.y() * q.y() + q.z() * q.z(), 1.0, 1e-9);
      EXPECT_FLOAT_EQ(d.range_max(), static_cast<float>(rig.config.cameras.depth.range_max_m));
    }
    if (t.has_appearance()) {
      EXPECT_EQ(t.appearance().values_size(), perception::kAppearanceDescriptorLength);
      EXPECT_EQ(t.appearance().kind(), perception::kAppearanceDescriptorKind);
    }
    if (t.has_image()) {
      ASSERT_GT(t.image().jpeg().size(), 2u);
      EXPECT_EQ(static_cast<uint8_t>(t.image().jpeg()[0]), 0xFF);  // JPEG SOI
      EXPECT_EQ(static_cast<uint8_t>(t.image().jpeg()[1]), 0xD8);
    }
    if (t.has_detection()) {
      EXPECT_EQ(t.detection().view_id(), 0u) << "landmarks are opportunistic";
      EXPECT_EQ(t.detection().header().frame_id(), "odom");
      EXPECT_NE(t.detection().label(), "cereal_box") << "only landmarks while driving";
    }
  }
}

}  // namespace
}  // namespace avs::onboard::app
