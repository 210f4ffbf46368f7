// PROCESSVIEW end to end (issue 4 items 5-7): the real avs-onboard process on
// the sim backend against a real RobotLink server inside this test, on
// loopback. The world is tools/sim/worlds/three_rooms.yaml with a cereal box on
// the kitchen table (the benchmark places targets the same way), the robot
// starting in the kitchen. A ProcessView 1.5 m from the box, looking at it,
// ends SUCCEEDED with a cereal_box detection within 0.3 m of where the box is
// (map frame, through the view's map_to_odom); one looking away ends SUCCEEDED
// with none; a newer command preempts a view; bad views are rejected; the
// camera streams arrive as telemetry. A robot without cameras rejects
// ProcessView as unsupported, and --time-scale runs simulated time faster than
// the wall clock while the link watchdog keeps counting wall seconds.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <numbers>
#include <thread>

#include "avs/v1/robot_link.grpc.pb.h"
#include "grpcpp/server.h"
#include "grpcpp/server_builder.h"
#include "tests/support/process.h"
#include "tools/sim/world/world_file.h"

namespace avs::testing {
namespace {

using ::testing::Contains;
using ::testing::Not;
using Stream = grpc::ServerReaderWriter<avs::v1::ConnectResponse, avs::v1::ConnectRequest>;

constexpr double kPi = std::numbers::pi;

double Seconds(const google::protobuf::Timestamp& t) { return t.seconds() + t.nanos() * 1e-9; }

// A RobotLink server for one robot: welcomes it, heartbeats every 100 ms,
// sends the test's commands stamped on the robot's clock (its last stamp plus
// the wall time since, as avs-server does), and keeps what the robot sends.
class TestLink final : public avs::v1::RobotLink::Service {
 public:
  grpc::Status Connect(grpc::ServerContext* context, Stream* stream) override {
    avs::v1::ConnectRequest first;
    if (!stream->Read(&first) || !first.has_hello()) return {grpc::StatusCode::INVALID_ARGUMENT, "hello first"};
    {
      std::lock_guard<std::mutex> lock(mu_);
      hello_ = first.hello();
      NoteStamp(first.hello().stamp());
      connected_ = true;
    }
    avs::v1::ConnectResponse welcome;
    welcome.mutable_welcome()->set_session_id("process-view-test");
    welcome.mutable_welcome()->set_heartbeat_period_s(0.1);
    if (!stream->Write(welcome)) return grpc::Status::OK;
    std::atomic<bool> reading{true};
    std::thread writer([&] {
      auto next_heartbeat = std::chrono::steady_clock::now();
      while (reading && !context->IsCancelled()) {
        std::deque<avs::v1::ConnectResponse> out;
        {
          std::unique_lock<std::mutex> lock(mu_);
          cv_.wait_for(lock, std::chrono::milliseconds(10), [&] { return !outbox_.empty(); });
          out.swap(outbox_);
        }
        if (std::chrono::steady_clock::now() >= next_heartbeat) {
          next_heartbeat += std::chrono::milliseconds(100);
          avs::v1::ConnectResponse hb;
          hb.mutable_heartbeat()->mutable_stamp()->set_seconds(1);
          out.push_back(hb);
        }
        for (const auto& m : out) {
          if (!stream->Write(m)) return;
        }
      }
    });
    avs::v1::ConnectRequest m;
    while (stream->Read(&m)) {
      std::lock_guard<std::mutex> lock(mu_);
      switch (m.message_case()) {
        case avs::v1::ConnectRequest::kTelemetry:
          telemetry_.push_back(m.telemetry());
          break;
        case avs::v1::ConnectRequest::kCommandAck:
          acks_[m.command_ack().command_id()] = m.command_ack();
          break;
        case avs::v1::ConnectRequest::kCommandResult:
          results_[m.command_result().command_id()] = m.command_result();
          break;
        case avs::v1::ConnectRequest::kHeartbeat:
          NoteStamp(m.heartbeat().stamp());
          break;
        default:
          break;
      }
      cv_.notify_all();
    }
    reading = false;
    writer.join();
    std::lock_guard<std::mutex> lock(mu_);
    connected_ = false;
    return grpc::Status::OK;
  }

  // Queues `command` with a fresh id and a robot-clock stamp; returns the id.
  uint64_t Send(avs::v1::Command command) {
    std::lock_guard<std::mutex> lock(mu_);
    const uint64_t id = next_id_++;
    command.set_id(id);
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - robot_stamp_at_).count();
    const double stamp = robot_stamp_s_ + elapsed;
    command.mutable_header()->mutable_stamp()->set_seconds(static_cast<int64_t>(std::floor(stamp)));
    command.mutable_header()->mutable_stamp()->set_nanos(static_cast<int32_t>((stamp - std::floor(stamp)) * 1e9));
    avs::v1::ConnectResponse message;
    *message.mutable_command() = command;
    outbox_.push_back(message);
    cv_.notify_all();
    return id;
  }

  std::optional<avs::v1::CommandAck> Ack(uint64_t id, std::chrono::seconds timeout = std::chrono::seconds(10)) {
    std::unique_lock<std::mutex> lock(mu_);
    if (!cv_.wait_for(lock, timeout, [&] { return acks_.count(id) > 0; })) return std::nullopt;
    return acks_[id];
  }
  std::optional<avs::v1::CommandResult> Result(uint64_t id, std::chrono::seconds timeout) {
    std::unique_lock<std::mutex> lock(mu_);
    if (!cv_.wait_for(lock, timeout, [&] { return results_.count(id) > 0; })) return std::nullopt;
    return results_[id];
  }
  std::optional<avs::v1::Hello> WaitHello(std::chrono::seconds timeout) {
    std::unique_lock<std::mutex> lock(mu_);
    if (!cv_.wait_for(lock, timeout, [&] { return connected_; })) return std::nullopt;
    return hello_;
  }
  template <typename F>
  int Count(F&& predicate) {
    std::lock_guard<std::mutex> lock(mu_);
    int n = 0;
    for (const auto& t : telemetry_) n += predicate(t) ? 1 : 0;
    return n;
  }
  std::vector<avs::v1::Telemetry> Telemetry() {
    std::lock_guard<std::mutex> lock(mu_);
    return telemetry_;
  }

 private:
  void NoteStamp(const google::protobuf::Timestamp& stamp) {
    robot_stamp_s_ = Seconds(stamp);
    robot_stamp_at_ = std::chrono::steady_clock::now();
  }

  std::mutex mu_;
  std::condition_variable cv_;
  bool connected_ = false;
  avs::v1::Hello hello_;
  double robot_stamp_s_ = 0;
  std::chrono::steady_clock::time_point robot_stamp_at_ = std::chrono::steady_clock::now();
  uint64_t next_id_ = 1;
  std::deque<avs::v1::ConnectResponse> outbox_;
  std::vector<avs::v1::Telemetry> telemetry_;
  std::map<uint64_t, avs::v1::CommandAck> acks_;
  std::map<uint64_t, avs::v1::CommandResult> results_;
};

// The shipped robot config with `from` replaced by `to` (each must occur).
std::string ConfigVariant(const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string text = ReadFile("firmware_config/robot.yaml");
  for (const auto& [from, to] : edits) {
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  return text;
}

class ProcessViewIntegrationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir();
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port_);
    builder.RegisterService(&link_);
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    ASSERT_GT(port_, 0);
  }
  void TearDown() override {
    if (onboard_ != nullptr) {
      onboard_->Signal(SIGINT);
      EXPECT_EQ(onboard_->Wait(std::chrono::seconds(15)), std::optional<int>(0)) << onboard_->Stderr();
    }
    server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
    std::filesystem::remove_all(dir_);
  }

  // Writes three_rooms with a cereal box on the kitchen table into the test's
  // directory and loads it for the ground truth.
  std::string WorldWithBox() {
    std::string text = ReadFile("tools/sim/worlds/three_rooms.yaml");
    const std::string fridge = "  - {id: k_fridge,";
    const size_t at = text.find(fridge);
    EXPECT_NE(at, std::string::npos);
    // Its front (the object's −y) faces east, towards the room's free side.
    text.insert(at, "  - {id: k_cereal_box, label: cereal_box, on: k_table, offset: [0.35, 0.0], yaw: 1.5708}\n");
    const std::string path = dir_ + "/three_rooms_with_box.yaml";
    std::ofstream(path) << text;
    absl::StatusOr<sim::World> world = sim::LoadWorld(path);
    EXPECT_TRUE(world.ok()) << world.status();
    if (world.ok()) {
      const sim::Object& box = world->objects()[static_cast<size_t>(world->FindObject("k_cereal_box"))];
      box_ = {box.X_map_object.p.x, box.X_map_object.p.y, box.z_m + 0.5 * box.size_m[2]};
    }
    return path;
  }

  // Starts avs-onboard on a config variant written to the test's directory.
  void StartOnboard(std::vector<std::pair<std::string, std::string>> edits, std::vector<std::string> extra = {}) {
    const std::string repo = std::filesystem::current_path().string();
    edits.emplace_back("world_file: ../tools/sim/worlds/three_rooms.yaml", "world_file: " + world_);
    // Files the config names are relative to it: point at the repo's models.
    edits.emplace_back("laser:\n",
                       "perception:\n  models_index: " + repo + "/firmware_config/models/models.yaml\nlaser:\n");
    const std::string config = dir_ + "/robot.yaml";
    std::ofstream(config) << ConfigVariant(edits);
    std::vector<std::string> argv{
        BinPath("avs-onboard"), "--config", config, "--server", "127.0.0.1:" + std::to_string(port_), "--no-record"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    onboard_ = std::make_unique<Process>(argv, dir_, "onboard");
  }

  avs::v1::Command View(uint64_t view_id, double x, double y, double yaw, double pan, double tilt,
                        std::vector<std::string> labels) const {
    avs::v1::Command c;
    avs::v1::ProcessView* v = c.mutable_process_view();
    v->set_view_id(view_id);
    v->mutable_pose()->set_x(x);
    v->mutable_pose()->set_y(y);
    v->mutable_pose()->set_yaw(yaw);
    // Odometry starts at the robot's start pose: that is where odom sits in map.
    v->mutable_map_to_odom()->mutable_header()->set_frame_id("map");
    v->mutable_map_to_odom()->set_child_frame_id("odom");
    v->mutable_map_to_odom()->mutable_pose()->set_x(kStart[0]);
    v->mutable_map_to_odom()->mutable_pose()->set_y(kStart[1]);
    v->mutable_map_to_odom()->mutable_pose()->set_yaw(kStart[2]);
    v->set_pan_rad(pan);
    v->set_tilt_rad(tilt);
    for (const auto& l : labels) v->add_labels(l);
    return c;
  }

  static constexpr double kStart[3] = {7.5, 3.2, -1.5708};  // in the kitchen, facing south
  const std::string kStartLine = "    seed: 1\n";
  const std::string kStartEdit = "    seed: 1\n    start: [7.5, 3.2, -1.5708]\n";

  std::string dir_;
  int port_ = 0;
  TestLink link_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<Process> onboard_;
  std::string world_;
  std::array<double, 3> box_{};
};

TEST_F(ProcessViewIntegrationTest, AViewOfTheCerealBoxFindsItAndOneLookingAwayFindsNothing) {
  world_ = WorldWithBox();
  StartOnboard({{kStartLine, kStartEdit}});
  std::optional<avs::v1::Hello> hello = link_.WaitHello(std::chrono::seconds(20));
  ASSERT_TRUE(hello) << onboard_->Stderr();
  EXPECT_THAT(hello->capabilities(), Contains(avs::v1::CAPABILITY_DETECTOR));
  EXPECT_THAT(hello->capabilities(), Contains(avs::v1::CAPABILITY_CAMERA));
  EXPECT_THAT(hello->capabilities(), Contains(avs::v1::CAPABILITY_DEPTH));
  EXPECT_THAT(hello->capabilities(), Contains(avs::v1::CAPABILITY_PAN_TILT));
  // Let telemetry (and with it the robot clock the commands are stamped on) flow.
  ASSERT_TRUE(WaitFor([&] { return link_.Count([](const auto& t) { return t.has_odometry(); }) > 10; },
                      std::chrono::seconds(10)));

  // Bad views are refused at once.
  EXPECT_EQ(link_.Ack(link_.Send(View(1, 7.0, 2.5, kPi, 0, 0, {"unicorn"})))->status(),
            avs::v1::ACK_STATUS_REJECTED_UNSUPPORTED)
      << "no model for the label";
  EXPECT_EQ(link_.Ack(link_.Send(View(1, 7.0, 2.5, kPi, 3.0, 0, {"cereal_box"})))->status(),
            avs::v1::ACK_STATUS_REJECTED_INVALID)
      << "pan beyond the unit's limits";
  avs::v1::Command no_pose = View(1, 7.0, 2.5, kPi, 0, 0, {"cereal_box"});
  no_pose.mutable_process_view()->clear_pose();
  EXPECT_EQ(link_.Ack(link_.Send(no_pose))->status(), avs::v1::ACK_STATUS_REJECTED_INVALID);

  // 1.5 m east of the box, facing it (map frame), the camera tilted down at
  // the box's centre (tilt is positive up).
  const double distance = 1.5;
  const double x = box_[0] + distance, y = box_[1];
  const double tilt = -std::atan2(1.4 - box_[2], distance);

  // A newer command preempts a view.
  const uint64_t preempted = link_.Send(View(9, x, y, kPi, 0.0, tilt, {"cereal_box"}));
  ASSERT_EQ(link_.Ack(preempted)->status(), avs::v1::ACK_STATUS_ACCEPTED);
  avs::v1::Command stop;
  stop.mutable_stop();
  const uint64_t stop_id = link_.Send(stop);
  std::optional<avs::v1::CommandResult> result = link_.Result(preempted, std::chrono::seconds(10));
  ASSERT_TRUE(result);
  EXPECT_EQ(result->outcome(), avs::v1::COMMAND_OUTCOME_PREEMPTED);
  EXPECT_EQ(result->detections_size(), 0);
  ASSERT_TRUE(link_.Result(stop_id, std::chrono::seconds(10)));

  const uint64_t toward = link_.Send(View(42, x, y, kPi, 0.0, tilt, {"cereal_box"}));
  ASSERT_EQ(link_.Ack(toward)->status(), avs::v1::ACK_STATUS_ACCEPTED);
  result = link_.Result(toward, std::chrono::seconds(90));
  ASSERT_TRUE(result) << onboard_->Stderr();
  EXPECT_EQ(result->outcome(), avs::v1::COMMAND_OUTCOME_SUCCEEDED);
  ASSERT_GE(result->detections_size(), 1) << "the box was not found";
  const avs::v1::Detection& d = result->detections(0);
  EXPECT_EQ(d.label(), "cereal_box");
  EXPECT_EQ(d.view_id(), 42u);
  EXPECT_EQ(d.header().frame_id(), "map");
  EXPECT_GT(d.confidence(), 0.0f);
  const double error = std::hypot(d.position().x() - box_[0], d.position().y() - box_[1], d.position().z() - box_[2]);
  EXPECT_LT(error, 0.3) << "detected at (" << d.position().x() << ", " << d.position().y() << ", " << d.position().z()
                        << "), the box is at (" << box_[0] << ", " << box_[1] << ", " << box_[2] << ")";
  RecordProperty("position_error_m", std::to_string(error));

  // The same place, facing away (east, at the kitchen wall).
  const uint64_t away = link_.Send(View(43, x, y, 0.0, 0.0, tilt, {"cereal_box"}));
  ASSERT_EQ(link_.Ack(away)->status(), avs::v1::ACK_STATUS_ACCEPTED);
  result = link_.Result(away, std::chrono::seconds(90));
  ASSERT_TRUE(result) << onboard_->Stderr();
  EXPECT_EQ(result->outcome(), avs::v1::COMMAND_OUTCOME_SUCCEEDED);
  EXPECT_EQ(result->detections_size(), 0) << result->detections(0).label();

  // The camera streams came along: depth clouds with their sensor pose,
  // appearance descriptors, JPEG images (0.2 Hz).
  EXPECT_GT(link_.Count([](const auto& t) { return t.has_depth_points() && t.depth_points().point_count() > 0; }), 10);
  EXPECT_GT(link_.Count([](const auto& t) { return t.has_appearance(); }), 3);
  EXPECT_GE(link_.Count([](const auto& t) { return t.has_image(); }), 1);
  for (const auto& t : link_.Telemetry()) {
    if (t.has_detection()) {
      EXPECT_EQ(t.detection().view_id(), 0u) << "telemetry detections are opportunistic";
    }
  }
  EXPECT_TRUE(onboard_->Running());
}

TEST_F(ProcessViewIntegrationTest, ARobotWithoutCamerasRejectsViews) {
  world_ = WorldWithBox();
  StartOnboard({{kStartLine, kStartEdit}, {"laser:\n", "cameras: {enabled: false}\nlaser:\n"}});
  std::optional<avs::v1::Hello> hello = link_.WaitHello(std::chrono::seconds(20));
  ASSERT_TRUE(hello) << onboard_->Stderr();
  EXPECT_THAT(hello->capabilities(), Not(Contains(avs::v1::CAPABILITY_DETECTOR)));
  EXPECT_THAT(hello->capabilities(), Not(Contains(avs::v1::CAPABILITY_CAMERA)));
  ASSERT_TRUE(WaitFor([&] { return link_.Count([](const auto& t) { return t.has_odometry(); }) > 5; },
                      std::chrono::seconds(10)));
  const uint64_t id = link_.Send(View(1, 7.5, 2.5, kPi, 0, 0, {"cereal_box"}));
  EXPECT_EQ(link_.Ack(id)->status(), avs::v1::ACK_STATUS_REJECTED_UNSUPPORTED);
  avs::v1::Command pan;
  pan.mutable_set_pan_tilt()->set_pan_rad(0.5);
  EXPECT_EQ(link_.Ack(link_.Send(pan))->status(), avs::v1::ACK_STATUS_REJECTED_UNSUPPORTED);
  EXPECT_EQ(link_.Count([](const auto& t) { return t.has_depth_points() || t.has_image(); }), 0);
}

TEST_F(ProcessViewIntegrationTest, TimeScaleRunsSimulatedTimeFasterThanTheWallClock) {
  world_ = WorldWithBox();
  StartOnboard({{kStartLine, kStartEdit}, {"laser:\n", "cameras: {enabled: false}\nlaser:\n"}}, {"--time-scale", "3"});
  ASSERT_TRUE(link_.WaitHello(std::chrono::seconds(20))) << onboard_->Stderr();
  // Odometry stamps (robot clock = simulated time) against the wall clock.
  auto last_odometry_stamp = [&] {
    double stamp = 0;
    for (const auto& t : link_.Telemetry()) {
      if (t.has_odometry()) stamp = Seconds(t.odometry().header().stamp());
    }
    return stamp;
  };
  ASSERT_TRUE(WaitFor([&] { return last_odometry_stamp() > 0; }, std::chrono::seconds(10)));
  const double sim0 = last_odometry_stamp();
  const auto wall0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const double sim1 = last_odometry_stamp();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double ratio = (sim1 - sim0) / wall;
  RecordProperty("time_ratio", std::to_string(ratio));
  EXPECT_GT(ratio, 2.4);
  EXPECT_LT(ratio, 3.4);
  // The server's heartbeats (every 100 ms of wall time, 300 ms of simulated
  // time) keep the link watchdog quiet: a path is driven to its end.
  avs::v1::Command follow;
  auto* w = follow.mutable_follow_path()->add_waypoints();
  w->set_x(1.0);  // 1 m ahead of the start (map frame = odom here: the server sent no map_to_odom)
  w->set_y(0.0);
  const uint64_t id = link_.Send(follow);
  ASSERT_EQ(link_.Ack(id)->status(), avs::v1::ACK_STATUS_ACCEPTED) << onboard_->Stderr();
  const auto sent = std::chrono::steady_clock::now();
  std::optional<avs::v1::CommandResult> result = link_.Result(id, std::chrono::seconds(30));
  ASSERT_TRUE(result);
  EXPECT_EQ(result->outcome(), avs::v1::COMMAND_OUTCOME_SUCCEEDED);
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  RecordProperty("follow_wall_s", std::to_string(took_s));
}

}  // namespace
}  // namespace avs::testing
