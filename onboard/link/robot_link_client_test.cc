// The robot's link client against a RobotLink peer served on loopback by the
// test (onboard never links the real server; tests/robot_link_integration_test
// runs the two real programs): a command the control loop stops reaches the
// server as a CommandResult whose message says which watchdog fired and its
// figures, also when the stop happened while the link was down.
#include "onboard/link/robot_link_client.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "grpcpp/security/server_credentials.h"
#include "grpcpp/server.h"
#include "grpcpp/server_builder.h"

namespace avs::onboard::link {
namespace {

using ::testing::HasSubstr;

bool WaitFor(const std::function<bool()>& condition, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return condition();
}

// The server's side of the protocol, as little as the client needs: a Welcome,
// a heartbeat for every robot message, queued commands; it keeps the results.
class Peer final : public avs::v1::RobotLink::Service {
 public:
  grpc::Status Connect(grpc::ServerContext*,
                       grpc::ServerReaderWriter<avs::v1::ConnectResponse, avs::v1::ConnectRequest>* stream) override {
    avs::v1::ConnectRequest in;
    if (!stream->Read(&in) || !in.has_hello()) return {grpc::StatusCode::INVALID_ARGUMENT, "no Hello"};
    avs::v1::ConnectResponse welcome;
    welcome.mutable_welcome()->set_session_id("peer-session");
    welcome.mutable_welcome()->set_heartbeat_period_s(0.05);
    if (!stream->Write(welcome)) return grpc::Status::OK;
    while (stream->Read(&in)) {
      std::vector<avs::v1::ConnectResponse> out;
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (in.has_command_result()) results_.push_back(in.command_result());
        out.swap(outbox_);
      }
      avs::v1::ConnectResponse heartbeat;
      heartbeat.mutable_heartbeat();
      out.push_back(heartbeat);
      for (const auto& m : out) {
        if (!stream->Write(m)) return grpc::Status::OK;
      }
    }
    return grpc::Status::OK;
  }

  void Send(const avs::v1::Command& command) {
    std::lock_guard<std::mutex> lock(mu_);
    avs::v1::ConnectResponse m;
    *m.mutable_command() = command;
    outbox_.push_back(std::move(m));
  }
  std::optional<avs::v1::CommandResult> Result(uint64_t command_id) {
    std::lock_guard<std::mutex> lock(mu_);
    for (const auto& r : results_) {
      if (r.command_id() == command_id) return r;
    }
    return std::nullopt;
  }

 private:
  std::mutex mu_;
  std::vector<avs::v1::ConnectResponse> outbox_;
  std::vector<avs::v1::CommandResult> results_;
};

struct Served {
  Peer peer;
  std::unique_ptr<grpc::Server> server;
  int port = 0;

  // On `port` (0: any free one).
  explicit Served(int wanted_port = 0) {
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:" + std::to_string(wanted_port), grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(&peer);
    server = builder.BuildAndStart();
  }
  ~Served() { server->Shutdown(std::chrono::system_clock::now() + std::chrono::milliseconds(200)); }
};

struct Robot {
  control::LinkHealth health;
  common::SpscQueue<control::ControlCommand> to_loop{8};
  common::SpscQueue<control::CommandDone> from_loop{8};
  common::SpscQueue<control::StatusSample> status{8};
  std::unique_ptr<RobotLinkClient> client;

  explicit Robot(int port) {
    LinkConfig config;
    config.server_address = "127.0.0.1:" + std::to_string(port);
    config.heartbeat_period_s = 0.05;
    config.reconnect_initial_s = 0.05;
    config.reconnect_max_s = 0.2;
    avs::v1::Hello hello;
    hello.set_robot_id("link-test-robot");
    client =
        std::make_unique<RobotLinkClient>(config, hello, LinkCapabilities{}, &health, &to_loop, &from_loop, &status);
    client->Start();
  }
  ~Robot() { client->Stop(); }
};

control::StopReason LaserStale() {
  control::StopReason r;
  r.cause = control::StopCause::kLaserStale;
  r.value = 0.62;
  r.limit = 0.5;
  r.scan_age_s = 0.62;
  return r;
}

TEST(CommandDoneToProtoTest, CarriesTheLoopsReasonOnlyForStoppedCommands) {
  control::CommandDone done;
  done.id = 12;
  done.outcome = control::CommandOutcome::kAbortedSafety;
  done.pose_odom = {1.5, -0.5, 0.25};
  done.reason = LaserStale();
  avs::v1::CommandResult result;
  CommandDoneToProto(done, &result);
  EXPECT_EQ(result.command_id(), 12u);
  EXPECT_EQ(result.outcome(), avs::v1::COMMAND_OUTCOME_ABORTED_SAFETY);
  EXPECT_DOUBLE_EQ(result.final_pose_odom().x(), 1.5);
  EXPECT_DOUBLE_EQ(result.final_pose_odom().yaw(), 0.25);
  EXPECT_EQ(result.message(), "laser stale: last scan 0.62 s ago (limit 0.5 s)");

  done.outcome = control::CommandOutcome::kSucceeded;
  done.reason = {};
  CommandDoneToProto(done, &result);
  EXPECT_EQ(result.outcome(), avs::v1::COMMAND_OUTCOME_SUCCEEDED);
  EXPECT_EQ(result.message(), "");
}

TEST(RobotLinkClientTest, AStoppedCommandsResultTellsTheServerWhichWatchdogFired) {
  Served served;
  ASSERT_GT(served.port, 0);
  Robot robot(served.port);
  ASSERT_TRUE(WaitFor([&] { return robot.client->connected(); }, 10.0));

  avs::v1::Command command;
  command.set_id(7);
  const double now = control::LoopClock::RealtimeNow();
  command.mutable_header()->mutable_stamp()->set_seconds(static_cast<int64_t>(std::floor(now)));
  command.mutable_header()->mutable_stamp()->set_nanos(static_cast<int32_t>((now - std::floor(now)) * 1e9));
  auto* waypoint = command.mutable_follow_path()->add_waypoints();
  waypoint->set_x(3.0);
  served.peer.Send(command);
  control::ControlCommand taken;
  ASSERT_TRUE(WaitFor([&] { return robot.to_loop.TryPop(&taken); }, 5.0)) << "the command reached the loop";
  EXPECT_EQ(taken.id, 7u);

  // The loop stops it: a drive's heartbeat is lost (and the drives report a fault).
  control::CommandDone done;
  done.id = 7;
  done.outcome = control::CommandOutcome::kAbortedSafety;
  done.reason.cause = control::StopCause::kDriveHeartbeatLost;
  done.reason.also = control::kStopFlagDriveFault;
  ASSERT_TRUE(robot.from_loop.TryPush(done));
  std::optional<avs::v1::CommandResult> result;
  ASSERT_TRUE(WaitFor([&] { return (result = served.peer.Result(7)).has_value(); }, 5.0));
  EXPECT_EQ(result->outcome(), avs::v1::COMMAND_OUTCOME_ABORTED_SAFETY);
  EXPECT_EQ(result->message(),
            "drive heartbeat lost (an axis silent beyond drives.heartbeat_timeout_s); also: drive fault");
}

TEST(RobotLinkClientTest, AStopWhileTheServerIsAwayReachesItOnceItIsBackWithItsReason) {
  int port = 0;
  {
    Served first;
    port = first.port;
    ASSERT_GT(port, 0);
    Robot probe(port);
    ASSERT_TRUE(WaitFor([&] { return probe.client->connected(); }, 10.0));
  }  // the server goes away
  Robot robot(port);
  control::CommandDone done;
  done.id = 3;
  done.outcome = control::CommandOutcome::kAbortedSafety;
  done.reason = LaserStale();
  ASSERT_TRUE(robot.from_loop.TryPush(done));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // trying to reach nobody
  EXPECT_FALSE(robot.client->connected());
  Served again(port);
  ASSERT_EQ(again.port, port);
  std::optional<avs::v1::CommandResult> result;
  ASSERT_TRUE(WaitFor([&] { return (result = again.peer.Result(3)).has_value(); }, 10.0));
  EXPECT_EQ(result->outcome(), avs::v1::COMMAND_OUTCOME_ABORTED_SAFETY);
  EXPECT_THAT(result->message(), HasSubstr("laser stale: last scan 0.62 s ago (limit 0.5 s)"));
}

}  // namespace
}  // namespace avs::onboard::link
