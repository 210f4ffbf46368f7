// RobotLink over real gRPC on loopback with the server's telemetry path as
// avs-server wires it (SessionRegistry → TelemetryDispatcher → sink), and a sink
// held closed the way a busy world model holds it: acks and heartbeats still get
// through, and every telemetry message reaches the sink afterwards, in order.
#include "offboard/service/robot_link_service.h"

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "grpcpp/security/server_credentials.h"
#include "grpcpp/server_builder.h"
#include "offboard/service/telemetry_dispatcher.h"

namespace avs::offboard::service {
namespace {

class HeldSink {
 public:
  void Consume(const avs::v1::Telemetry& t) {
    std::unique_lock<std::mutex> lock(mu_);
    entered_ = true;
    cv_.notify_all();
    cv_.wait(lock, [&] { return open_; });
    sequences_.push_back(t.sequence());
  }
  void Open() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      open_ = true;
    }
    cv_.notify_all();
  }
  bool WaitEntered(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mu_);
    return cv_.wait_for(lock, timeout, [&] { return entered_; });
  }
  std::vector<uint64_t> sequences() {
    std::lock_guard<std::mutex> lock(mu_);
    return sequences_;
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  bool open_ = false, entered_ = false;
  std::vector<uint64_t> sequences_;
};

TEST(RobotLinkServiceTest, AcksAndHeartbeatsGetThroughWhileTheTelemetrySinkIsHeld) {
  HeldSink sink;
  SessionRegistry sessions;
  TelemetryDispatcher dispatcher([&](const std::string&, const avs::v1::Telemetry& t) { sink.Consume(t); });
  sessions.SetTelemetrySink(
      [&](const std::string& robot_id, const avs::v1::Telemetry& t) { dispatcher.Dispatch(robot_id, t); });
  // A short heartbeat timeout: a reader stuck in the sink would miss the robot's
  // heartbeats and cancel the stream.
  RobotLinkService link(&sessions, {.heartbeat_period_s = 0.05, .heartbeat_timeout_s = 0.5});
  int port = 0;
  grpc::ServerBuilder builder;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&link);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  ASSERT_NE(server, nullptr);
  ASSERT_GT(port, 0);

  auto stub = avs::v1::RobotLink::NewStub(
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  auto stream = stub->Connect(&context);
  avs::v1::ConnectRequest hello;
  hello.mutable_hello()->set_robot_id("busy");
  hello.mutable_hello()->set_heartbeat_period_s(0.05);
  ASSERT_TRUE(stream->Write(hello));
  avs::v1::ConnectResponse welcome;
  ASSERT_TRUE(stream->Read(&welcome));
  ASSERT_TRUE(welcome.has_welcome());

  // The robot's side: answer every command with an ACCEPTED ack, send heartbeats.
  std::mutex write_mu;
  std::atomic<bool> stop{false};
  std::thread robot_reader([&] {
    avs::v1::ConnectResponse message;
    while (stream->Read(&message)) {
      if (!message.has_command()) continue;
      avs::v1::ConnectRequest ack;
      ack.mutable_command_ack()->set_command_id(message.command().id());
      ack.mutable_command_ack()->set_status(avs::v1::ACK_STATUS_ACCEPTED);
      std::lock_guard<std::mutex> lock(write_mu);
      stream->Write(ack);
    }
  });
  std::thread heartbeats([&] {
    while (!stop) {
      {
        avs::v1::ConnectRequest hb;
        hb.mutable_heartbeat()->mutable_stamp()->set_seconds(1);
        std::lock_guard<std::mutex> lock(write_mu);
        stream->Write(hb);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });

  constexpr uint64_t kTelemetry = 200;
  for (uint64_t i = 1; i <= kTelemetry; ++i) {
    avs::v1::ConnectRequest request;
    request.mutable_telemetry()->set_sequence(i);
    request.mutable_telemetry()->mutable_odometry()->mutable_pose()->set_x(0.01 * static_cast<double>(i));
    std::lock_guard<std::mutex> lock(write_mu);
    ASSERT_TRUE(stream->Write(request));
  }
  ASSERT_TRUE(sink.WaitEntered(std::chrono::seconds(10)));

  // Every message was read off the stream although the sink holds the first one.
  for (int spin = 0; spin < 1000 && sessions.GetRobot("busy")->telemetry_received() < kTelemetry; ++spin) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(sessions.GetRobot("busy")->telemetry_received(), kTelemetry);
  EXPECT_EQ(dispatcher.Backlog("busy"), kTelemetry);

  // A command is acknowledged within its deadline, and stays so over a second of
  // held sink (twice the heartbeat timeout): the stream is alive.
  for (int i = 0; i < 4; ++i) {
    avs::v1::Command stop_command;
    stop_command.mutable_stop();
    absl::StatusOr<avs::v1::CommandAck> ack =
        sessions.SendCommand("busy", stop_command, std::chrono::steady_clock::now() + std::chrono::seconds(5));
    ASSERT_TRUE(ack.ok()) << ack.status();
    EXPECT_EQ(ack->status(), avs::v1::ACK_STATUS_ACCEPTED);
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  EXPECT_TRUE(sessions.IsConnected("busy"));

  sink.Open();
  dispatcher.Flush();
  std::vector<uint64_t> expected;
  for (uint64_t i = 1; i <= kTelemetry; ++i) expected.push_back(i);
  EXPECT_EQ(sink.sequences(), expected);

  stop = true;
  heartbeats.join();
  {
    std::lock_guard<std::mutex> lock(write_mu);
    stream->WritesDone();
  }
  context.TryCancel();
  robot_reader.join();
  (void)stream->Finish();
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(1));
  dispatcher.Shutdown();
}

}  // namespace
}  // namespace avs::offboard::service
