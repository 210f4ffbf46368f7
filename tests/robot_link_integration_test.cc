// The real avs-server and avs-onboard processes (simulated hardware) on loopback:
// the robot says hello, telemetry arrives, commands round-trip with their acks,
// bad robot configs exit 2, and the robot reconnects within 3 s of a server restart.
// (PROCESSVIEW end to end: process_view_integration_test.cc.)
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "avs/v1/search.grpc.pb.h"
#include "grpcpp/create_channel.h"
#include "onboard/recorder/mcap/mcap_reader.h"
#include "tests/support/process.h"

namespace avs::testing {
namespace {

using ::testing::HasSubstr;

std::unique_ptr<grpc::ClientContext> Context() {
  auto context = std::make_unique<grpc::ClientContext>();
  context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  return context;
}

class RobotLinkIntegrationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir();
    port_ = FreePort();
    StartServer();
    onboard_ = std::make_unique<Process>(
        std::vector<std::string>{BinPath("avs-onboard"), "--config", "firmware_config/robot.yaml", "--server",
                                 address(), "--record-dir", dir_ + "/recording"},
        dir_, "onboard");
  }
  void TearDown() override {
    onboard_->Signal(SIGINT);
    EXPECT_EQ(onboard_->Wait(std::chrono::seconds(10)), std::optional<int>(0)) << onboard_->Stderr();
    server_->Signal(SIGTERM);
    server_->Wait(std::chrono::seconds(10));
    std::filesystem::remove_all(dir_);
  }
  void StartServer() {
    const std::string port_file = dir_ + "/server.port";
    std::filesystem::remove(port_file);
    server_ = std::make_unique<Process>(
        std::vector<std::string>{BinPath("avs-server"), "--listen", address(), "--port-file", port_file}, dir_,
        "server");
    // Connect the test's own client only once the server serves: a channel that
    // failed its first attempt sits in backoff and would add seconds to what the
    // reconnect test measures.
    ASSERT_TRUE(WaitFor([&] { return std::filesystem::exists(port_file); }, std::chrono::seconds(10)))
        << server_->Stderr();
    grpc::ChannelArguments args;
    args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 50);
    args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, 50);
    args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 200);
    channel_ = grpc::CreateCustomChannel(address(), grpc::InsecureChannelCredentials(), args);
    search_ = avs::v1::SearchService::NewStub(channel_);
  }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  std::optional<avs::v1::Robot> Robot() {
    avs::v1::ListRobotsResponse response;
    if (!search_->ListRobots(Context().get(), {}, &response).ok()) return std::nullopt;
    for (const auto& r : response.robots()) {
      if (r.robot_id() == "avs-robot-1") return r;
    }
    return std::nullopt;
  }
  bool WaitConnected(std::chrono::milliseconds timeout) {
    return WaitFor(
        [&] {
          auto r = Robot();
          return r && r->connected();
        },
        timeout);
  }
  avs::v1::SendCommandResponse Send(const avs::v1::Command& command, grpc::Status* status) {
    avs::v1::SendCommandRequest request;
    request.set_robot_id("avs-robot-1");
    *request.mutable_command() = command;
    avs::v1::SendCommandResponse response;
    *status = search_->SendCommand(Context().get(), request, &response);
    return response;
  }

  std::string dir_;
  int port_ = 0;
  std::unique_ptr<Process> server_, onboard_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<avs::v1::SearchService::Stub> search_;
};

TEST_F(RobotLinkIntegrationTest, HelloTelemetryAndCommandsRoundTrip) {
  ASSERT_TRUE(WaitConnected(std::chrono::seconds(15))) << onboard_->Stderr();
  auto robot = Robot();
  EXPECT_EQ(robot->hello().hardware(), "sim");
  EXPECT_EQ(robot->hello().firmware_config_sha256().size(), 64u);
  // Odometry at 20 Hz and laser scans at 10 Hz arrive.
  ASSERT_TRUE(WaitFor([&] { return Robot()->telemetry_received() >= 40; }, std::chrono::seconds(10)));

  // A path 1 m ahead: acknowledged, and the robot drives (odometry moves).
  const avs::v1::Pose2D start = Robot()->pose_odom();
  avs::v1::Command follow;
  auto* waypoint = follow.mutable_follow_path()->add_waypoints();
  waypoint->set_x(start.x() + std::cos(start.yaw()) * 1.0);
  waypoint->set_y(start.y() + std::sin(start.yaw()) * 1.0);
  grpc::Status status;
  avs::v1::SendCommandResponse response = Send(follow, &status);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(response.ack().status(), avs::v1::ACK_STATUS_ACCEPTED);
  EXPECT_GT(response.ack().command_id(), 0u);
  EXPECT_TRUE(WaitFor(
      [&] {
        const avs::v1::Pose2D p = Robot()->pose_odom();
        return std::hypot(p.x() - start.x(), p.y() - start.y()) > 0.3;
      },
      std::chrono::seconds(10)));

  avs::v1::Command stop;
  stop.mutable_stop();
  response = Send(stop, &status);
  ASSERT_TRUE(status.ok());
  EXPECT_EQ(response.ack().status(), avs::v1::ACK_STATUS_ACCEPTED);

  // The simulated robot has a pan-tilt unit (cameras.enabled defaults to true
  // for sim): within its limits a command is taken, beyond them it is invalid.
  EXPECT_THAT(robot->hello().capabilities(), ::testing::Contains(avs::v1::CAPABILITY_PAN_TILT));
  avs::v1::Command pan;
  pan.mutable_set_pan_tilt()->set_pan_rad(0.5);
  response = Send(pan, &status);
  ASSERT_TRUE(status.ok());
  EXPECT_EQ(response.ack().status(), avs::v1::ACK_STATUS_ACCEPTED);
  pan.mutable_set_pan_tilt()->set_pan_rad(3.0);  // beyond the PTU's ±159°
  response = Send(pan, &status);
  ASSERT_TRUE(status.ok());
  EXPECT_EQ(response.ack().status(), avs::v1::ACK_STATUS_REJECTED_INVALID);

  // An empty path is invalid, and both processes carry on.
  avs::v1::Command empty;
  empty.mutable_follow_path();
  response = Send(empty, &status);
  ASSERT_TRUE(status.ok());
  EXPECT_EQ(response.ack().status(), avs::v1::ACK_STATUS_REJECTED_INVALID);
  EXPECT_TRUE(server_->Running());
  EXPECT_TRUE(onboard_->Running());
}

TEST_F(RobotLinkIntegrationTest, ReconnectsWithinThreeSecondsOfAServerRestart) {
  ASSERT_TRUE(WaitConnected(std::chrono::seconds(15))) << onboard_->Stderr();
  server_->Signal(SIGTERM);
  ASSERT_TRUE(server_->Wait(std::chrono::seconds(10)).has_value());
  const auto restarted = std::chrono::steady_clock::now();
  StartServer();
  ASSERT_TRUE(WaitConnected(std::chrono::seconds(10))) << onboard_->Stderr();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - restarted).count();
  EXPECT_LT(seconds, 3.0);
  RecordProperty("reconnect_s", std::to_string(seconds));
  // Telemetry flows on the new session.
  EXPECT_TRUE(WaitFor([&] { return Robot()->telemetry_received() >= 10; }, std::chrono::seconds(5)));
}

TEST_F(RobotLinkIntegrationTest, RecordsTelemetryCommandsAndAcksToMcap) {
  ASSERT_TRUE(WaitConnected(std::chrono::seconds(15))) << onboard_->Stderr();
  ASSERT_TRUE(WaitFor([&] { return Robot()->telemetry_received() >= 30; }, std::chrono::seconds(10)));
  avs::v1::Command stop;
  stop.mutable_stop();
  grpc::Status status;
  ASSERT_TRUE(Send(stop, &status).has_ack()) << status.error_message();
  onboard_->Signal(SIGINT);
  ASSERT_EQ(onboard_->Wait(std::chrono::seconds(10)), std::optional<int>(0)) << onboard_->Stderr();
  EXPECT_THAT(onboard_->Stdout(), HasSubstr("recorded"));

  std::map<std::string, int> per_topic;
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir_ + "/recording")) {
    auto reader = onboard::recorder::mcap::McapReader::Open(entry.path().string());
    ASSERT_TRUE(reader.ok()) << reader.status();
    EXPECT_TRUE((*reader)->Verify().ok()) << entry.path();
    ASSERT_TRUE((*reader)
                    ->ForEachMessage([&](const onboard::recorder::mcap::MessageView& m) {
                      ++per_topic[m.channel->topic];
                      return absl::OkStatus();
                    })
                    .ok());
    ++files;
  }
  EXPECT_EQ(files, 1);
  EXPECT_GE(per_topic["/telemetry"], 30);
  EXPECT_GE(per_topic["/commands"], 1);
  EXPECT_GE(per_topic["/acks"], 1);
}

TEST_F(RobotLinkIntegrationTest, TheServerMapsWhatTheRobotSeesAndCorrectsItsOdometry) {
  ASSERT_TRUE(WaitConnected(std::chrono::seconds(15))) << onboard_->Stderr();
  avs::v1::Command follow;
  auto* waypoint = follow.mutable_follow_path()->add_waypoints();
  waypoint->set_x(3.0);
  follow.mutable_follow_path()->set_max_speed_mps(0.5);
  grpc::Status status;
  ASSERT_EQ(Send(follow, &status).ack().status(), avs::v1::ACK_STATUS_ACCEPTED) << status.error_message();
  ASSERT_TRUE(WaitFor([&] { return Robot()->pose_odom().x() > 2.5; }, std::chrono::seconds(20)));

  avs::v1::GetPlaceMapRequest request;
  request.set_robot_id("avs-robot-1");
  avs::v1::GetPlaceMapResponse response;
  ASSERT_TRUE(WaitFor(
      [&] {
        response.Clear();
        return search_->GetPlaceMap(Context().get(), request, &response).ok() &&
               response.place_map().places_size() >= 3;
      },
      std::chrono::seconds(10)));
  const avs::v1::PlaceMap& map = response.place_map();
  EXPECT_GE(map.rooms_size(), 1);
  for (const auto& room : map.rooms()) {
    double sum = 0;
    for (const auto& c : room.category()) sum += c.probability();
    EXPECT_NEAR(sum, 1.0, 1e-6) << "room " << room.id() << " has a category distribution";
  }
  EXPECT_GT(map.placeholders_size(), 0) << "unexplored space beyond the corridor";

  // The robot received map->odom corrections (it records what it receives).
  onboard_->Signal(SIGINT);
  ASSERT_EQ(onboard_->Wait(std::chrono::seconds(10)), std::optional<int>(0)) << onboard_->Stderr();
  int corrections = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir_ + "/recording")) {
    auto reader = onboard::recorder::mcap::McapReader::Open(entry.path().string());
    ASSERT_TRUE(reader.ok()) << reader.status();
    ASSERT_TRUE((*reader)
                    ->ForEachMessage([&](const onboard::recorder::mcap::MessageView& m) {
                      corrections += m.channel->topic == "/map_to_odom";
                      return absl::OkStatus();
                    })
                    .ok());
  }
  EXPECT_GT(corrections, 0);
}

TEST(OnboardConfigIntegrationTest, BrokenConfigsExitTwoNamingFileLineAndKey) {
  const std::string dir = MakeTempDir();
  const std::string shipped = ReadFile("firmware_config/robot.yaml");
  struct Case {
    std::string from, to, expected;
  } cases[] = {
      {"  max_linear_mps: 0.5", "  max_linear_mps: -1", "base.max_linear_mps: expected a number in"},
      {"  heartbeat_period_s: 0.1", "  heartbeat_periood_s: 0.1", "link.heartbeat_periood_s: unknown key"},
      {"  safety_margin_m: 0.1 ", "  safety_margin_m: [1] ", "base.safety_margin_m: expected a finite number"},
      {"world_file: ../tools/sim/worlds/three_rooms.yaml", "world_file: no_such_world.yaml", "no_such_world.yaml"},
      {"laser:\n", "cameras: {pan_tilt: {tilt_max_rad: 2.5}}\nlaser:\n",
       "cameras.pan_tilt.tilt_max_rad: expected a number in"},
      {"laser:\n", "perception: {settle_s: -1}\nlaser:\n", "perception.settle_s: expected a number in"},
      {"laser:\n", "perception: {landmark_labels: [unicorn]}\nlaser:\n",
       "perception.landmark_labels: 'unicorn' has no model"},
      {"laser:\n", "perception: {models_index: no_models.yaml}\nlaser:\n", "perception.models_index"},
  };
  for (const Case& c : cases) {
    std::string text = shipped;
    ASSERT_NE(text.find(c.from), std::string::npos) << c.from;
    text.replace(text.find(c.from), c.from.size(), c.to);
    // Keep relative paths valid: write next to the shipped config.
    const std::string path = "firmware_config/.test_broken_robot.yaml";
    std::ofstream(path) << text;
    std::string out;
    EXPECT_EQ(RunToExit({BinPath("avs-onboard"), "--config", path}, &out), 2) << c.to;
    EXPECT_THAT(out, HasSubstr(c.expected)) << c.to;
    if (c.expected != "no_such_world.yaml") {
      EXPECT_THAT(out, HasSubstr(".test_broken_robot.yaml:")) << out;
    }
    std::filesystem::remove(path);
  }
  std::string out;
  EXPECT_EQ(RunToExit({BinPath("avs-onboard"), "--config", dir + "/missing.yaml"}, &out), 2);
  EXPECT_EQ(RunToExit({BinPath("avs-onboard"), "--frobnicate"}, &out), 2);
  EXPECT_EQ(RunToExit({BinPath("avs-onboard"), "--time-scale", "0"}, &out), 2);
  EXPECT_THAT(out, HasSubstr("--time-scale must be in"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace avs::testing
