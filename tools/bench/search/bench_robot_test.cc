// The bench robot behind SimSearchEnvironment: simulated time advances only
// inside WaitResult and Sleep, commands are validated like the robot's link,
// paths are driven by the robot's own control loop, and a view runs the real
// detector and reports what it saw in the map frame.
#include "tools/bench/search/bench_robot.h"

#include <cmath>
#include <memory>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tools/bench/search/sim_environment.h"
#include "tools/bench/search/trial.h"
#include "tools/sim/world/world_file.h"

namespace avs::bench {
namespace {

using ::testing::HasSubstr;

class BenchRobotTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    absl::StatusOr<TrialResources> res = LoadTrialResources("firmware_config/robot.yaml");
    ASSERT_TRUE(res.ok()) << res.status();
    resources_ = new TrialResources(*std::move(res));
  }
  static void TearDownTestSuite() { delete resources_; }

  // three_rooms with a cereal box on the kitchen table; the robot at `start`.
  void Start(const sim::Pose2& start, double time_limit_s = 600) {
    absl::StatusOr<sim::World> base = sim::LoadWorld("tools/sim/worlds/three_rooms.yaml");
    ASSERT_TRUE(base.ok()) << base.status();
    sim::ObjectSpec box;
    box.id = "target";
    box.label = sim::ObjectLabel::kCerealBox;
    box.on = "k_table";
    absl::StatusOr<sim::World> world = sim::WithObjects(*base, {box});
    ASSERT_TRUE(world.ok()) << world.status();
    world_ = std::make_unique<sim::World>(*std::move(world));
    start_ = start;
    onboard::app::RobotConfig config = resources_->robot;
    config.sim.has_start = true;
    config.sim.start = {start.p.x, start.p.y, start.yaw_rad};
    absl::StatusOr<std::unique_ptr<BenchRobot>> robot =
        BenchRobot::Create(config, world_.get(), resources_->detector, {}, &profile_);
    ASSERT_TRUE(robot.ok()) << robot.status();
    robot_ = std::move(*robot);
    absl::StatusOr<offboard::world_model::WorldModel> model =
        offboard::world_model::WorldModel::Create(resources_->world_model, resources_->knowledge);
    ASSERT_TRUE(model.ok()) << model.status();
    model_ = std::make_unique<offboard::world_model::WorldModel>(*std::move(model));
    env_ = std::make_unique<SimSearchEnvironment>(robot_.get(), model_.get(), resources_->world_model.costmap,
                                                  time_limit_s, &profile_);
  }

  // World frame → the robot's map frame (its odometry frame at the start).
  std::array<double, 2> ToMap(double x, double y) const {
    const double c = std::cos(start_.yaw_rad), s = std::sin(start_.yaw_rad);
    const double dx = x - start_.p.x, dy = y - start_.p.y;
    return {c * dx + s * dy, -s * dx + c * dy};
  }

  avs::v1::Command Path(std::vector<std::array<double, 2>> map_points) {
    avs::v1::Command c;
    for (const auto& p : map_points) {
      auto* w = c.mutable_follow_path()->add_waypoints();
      w->set_x(p[0]);
      w->set_y(p[1]);
    }
    absl::StatusOr<offboard::executive::WorldSnapshot> snap = env_->Snapshot(false);
    if (snap.ok()) *c.mutable_follow_path()->mutable_map_to_odom() = snap->map_to_odom;
    return c;
  }

  avs::v1::Command View(double x_map, double y_map, double yaw_map, double tilt_rad, const std::string& label) {
    avs::v1::Command c;
    avs::v1::ProcessView* v = c.mutable_process_view();
    v->set_view_id(7);
    v->mutable_pose()->set_x(x_map);
    v->mutable_pose()->set_y(y_map);
    v->mutable_pose()->set_yaw(yaw_map);
    v->set_tilt_rad(tilt_rad);
    v->add_labels(label);
    return c;
  }

  static TrialResources* resources_;
  TrialProfile profile_;
  std::unique_ptr<sim::World> world_;
  sim::Pose2 start_;
  std::unique_ptr<BenchRobot> robot_;
  std::unique_ptr<offboard::world_model::WorldModel> model_;
  std::unique_ptr<SimSearchEnvironment> env_;
};

TrialResources* BenchRobotTest::resources_ = nullptr;

TEST_F(BenchRobotTest, TimeAdvancesOnlyInsideWaitResultAndSleep) {
  Start(sim::Pose2{{1.0, 5.0}, 0.0}, /*time_limit_s=*/20);
  EXPECT_EQ(env_->NowS(), 0.0);
  EXPECT_EQ(env_->Snapshot(false).status().code(), absl::StatusCode::kFailedPrecondition);
  env_->Sleep(1.0);
  EXPECT_NEAR(env_->NowS(), 1.0, 1e-9);
  absl::StatusOr<offboard::executive::WorldSnapshot> snap = env_->Snapshot(true);
  ASSERT_TRUE(snap.ok()) << snap.status();
  EXPECT_NEAR(snap->robot_x_m, 0.0, 0.02);  // the map frame starts at the robot
  EXPECT_NEAR(snap->robot_y_m, 0.0, 0.02);
  ASSERT_NE(snap->costmap, nullptr);
  EXPECT_GT(snap->place_map.places_size(), 0);
  // Snapshots and sends do not move time.
  absl::StatusOr<uint64_t> id = env_->Send(Path({{1.5, 0.0}}));
  ASSERT_TRUE(id.ok()) << id.status();
  EXPECT_NEAR(env_->NowS(), 1.0, 1e-9);
  // A short wait times out on simulated time...
  EXPECT_EQ(env_->WaitResult(*id, 0.5).status().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_NEAR(env_->NowS(), 1.5, 1e-9);
  // ... a long one returns as soon as the robot is there.
  absl::StatusOr<avs::v1::CommandResult> r = env_->WaitResult(*id, 15.0);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->outcome(), avs::v1::COMMAND_OUTCOME_SUCCEEDED);
  EXPECT_EQ(r->command_id(), *id);
  EXPECT_LT(env_->NowS(), 12.0);
  const sim::Pose2 X = robot_->X_world_base();
  EXPECT_NEAR(X.p.x, 2.5, 0.2);
  EXPECT_NEAR(X.p.y, 5.0, 0.2);
  EXPECT_NEAR(robot_->distance_travelled_m(), 1.5, 0.25);
  EXPECT_EQ(robot_->collisions(), 0u);
  // The result is taken once; the time limit ends the environment.
  EXPECT_EQ(env_->WaitResult(*id, 0.0).status().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_FALSE(env_->Ended());
  env_->Sleep(30);
  EXPECT_TRUE(env_->Ended());
  EXPECT_EQ(env_->counts().telemetry_rejected, 0u);
  EXPECT_GT(model_->stats().scans_matched, 100u);
  EXPECT_GT(model_->stats().depth_frames, 50u);
}

// The RGB stream, as avs-onboard's perception pipeline sends it: an appearance descriptor per
// frame (cameras.rgb.rate_hz) and, at the landmark rate, detections of the landmark objects
// in the odom frame. Standing in the kitchen facing the counter, the robot reports a
// landmark where the world has one of that label.
TEST_F(BenchRobotTest, StreamsAppearanceAndLandmarksSeenWhileStanding) {
  Start(sim::Pose2{{7.0, 1.4}, std::atan2(-1.1, -1.0)});
  ASSERT_FALSE(resources_->bench_robot.landmark_labels.empty());
  // Trial resources carry the landmark labels; the fixture's robot was made without them.
  onboard::app::RobotConfig config = resources_->robot;
  config.sim.has_start = true;
  config.sim.start = {start_.p.x, start_.p.y, start_.yaw_rad};
  absl::StatusOr<std::unique_ptr<BenchRobot>> robot =
      BenchRobot::Create(config, world_.get(), resources_->detector, resources_->bench_robot, &profile_);
  ASSERT_TRUE(robot.ok()) << robot.status();
  int appearance = 0;
  std::vector<avs::v1::Detection> landmarks;
  const double seconds = 10.0;
  const int cycles = static_cast<int>(seconds * resources_->robot.control.rate_hz);
  for (int i = 0; i < cycles; ++i) {
    (*robot)->Step([&](const avs::v1::Telemetry& t) {
      if (t.has_appearance()) ++appearance;
      if (t.has_detection()) landmarks.push_back(t.detection());
    });
  }
  const double rgb_hz = resources_->robot.cameras.rgb.rate_hz;
  EXPECT_NEAR(appearance, seconds * rgb_hz, 1.5);
  ASSERT_FALSE(landmarks.empty()) << "no landmark seen facing the kitchen counter";
  int matched = 0;
  for (const avs::v1::Detection& d : landmarks) {
    EXPECT_EQ(d.header().frame_id(), "odom");
    EXPECT_NE(std::find(resources_->bench_robot.landmark_labels.begin(), resources_->bench_robot.landmark_labels.end(),
                        d.label()),
              resources_->bench_robot.landmark_labels.end());
    // odom = the start pose's frame: back to the world.
    const double c = std::cos(start_.yaw_rad), s = std::sin(start_.yaw_rad);
    const double wx = start_.p.x + c * d.position().x() - s * d.position().y();
    const double wy = start_.p.y + s * d.position().x() + c * d.position().y();
    for (const sim::Object& o : world_->objects()) {
      if (sim::Name(o.label) == d.label() && std::hypot(o.X_map_object.p.x - wx, o.X_map_object.p.y - wy) < 0.5) {
        ++matched;
        break;
      }
    }
  }
  EXPECT_EQ(matched, static_cast<int>(landmarks.size())) << "every landmark detection is near a true one";
}

TEST_F(BenchRobotTest, RejectsWhatTheLinkRejects) {
  Start(sim::Pose2{{1.0, 5.0}, 0.0});
  env_->Sleep(0.5);
  EXPECT_EQ(env_->Send(avs::v1::Command()).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(env_->Send(Path({})).status().code(), absl::StatusCode::kInvalidArgument);
  std::vector<std::array<double, 2>> many(257, {0.5, 0.0});
  EXPECT_THAT(env_->Send(Path(many)).status().message(), HasSubstr("257 waypoints"));
  EXPECT_EQ(env_->Send(Path({{NAN, 0.0}})).status().code(), absl::StatusCode::kInvalidArgument);
  avs::v1::Command pan = View(0.5, 0, 0, 0, "cereal_box");
  pan.mutable_process_view()->set_pan_rad(4.0);
  EXPECT_THAT(env_->Send(pan).status().message(), HasSubstr("limits"));
  EXPECT_EQ(env_->Send(View(0.5, 0, 0, 0, "unicorn")).status().code(), absl::StatusCode::kUnimplemented);
  avs::v1::Command no_pose = View(0.5, 0, 0, 0, "cereal_box");
  no_pose.mutable_process_view()->clear_pose();
  EXPECT_EQ(env_->Send(no_pose).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(env_->counts().commands_rejected, 7u);
  EXPECT_EQ(env_->WaitResult(999, 1.0).status().code(), absl::StatusCode::kNotFound);
}

TEST_F(BenchRobotTest, ProcessViewDetectsTheBoxInTheMapFrame) {
  // In the kitchen, east of the table; the box stands on the table's centre at (6.0, 2.5).
  Start(sim::Pose2{{7.4, 3.2}, -M_PI / 2});
  env_->Sleep(1.0);
  const auto at = ToMap(7.3, 2.5);
  const double yaw_west = M_PI - start_.yaw_rad;  // facing -x in the world
  absl::StatusOr<uint64_t> id = env_->Send(View(at[0], at[1], std::remainder(yaw_west, 2 * M_PI), -0.35, "cereal_box"));
  ASSERT_TRUE(id.ok()) << id.status();
  absl::StatusOr<avs::v1::CommandResult> r = env_->WaitResult(*id, 40);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->outcome(), avs::v1::COMMAND_OUTCOME_SUCCEEDED);
  ASSERT_GE(r->detections_size(), 1);
  const avs::v1::Detection& d = r->detections(0);
  EXPECT_EQ(d.label(), "cereal_box");
  EXPECT_EQ(d.header().frame_id(), "map");
  EXPECT_EQ(d.view_id(), 7u);
  const auto box = ToMap(6.0, 2.5);
  EXPECT_NEAR(d.position().x(), box[0], 0.3);
  EXPECT_NEAR(d.position().y(), box[1], 0.3);
  EXPECT_NEAR(d.position().z(), 0.75 + 0.145, 0.2);
  EXPECT_EQ(robot_->views_captured(), 1u);
  EXPECT_GT(profile_.detector_s, 0.0);
  EXPECT_GT(profile_.render_s, 0.0);

  // Looking the other way: nothing.
  absl::StatusOr<uint64_t> away = env_->Send(View(at[0], at[1], std::remainder(-start_.yaw_rad, 2 * M_PI), -0.35,
                                                  "cereal_box"));
  ASSERT_TRUE(away.ok());
  absl::StatusOr<avs::v1::CommandResult> r2 = env_->WaitResult(*away, 40);
  ASSERT_TRUE(r2.ok()) << r2.status();
  EXPECT_EQ(r2->outcome(), avs::v1::COMMAND_OUTCOME_SUCCEEDED);
  EXPECT_EQ(r2->detections_size(), 0);
}

}  // namespace
}  // namespace avs::bench
