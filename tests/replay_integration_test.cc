// Hardware-in-the-loop replay (issue: `--hardware replay:FILE.mcap`): a run of
// the simulated robot is recorded by avs-onboard, then the same binary replays
// that recording against a fresh avs-server — the server sees the robot drive
// the recorded path (odometry retraced through the control loop) and scans
// arrive, motion commands are refused as unsupported, and the robot exits when
// the recording is over.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>

#include "avs/v1/search.grpc.pb.h"
#include "grpcpp/create_channel.h"
#include "onboard/app/replay_hardware.h"
#include "tests/support/process.h"

namespace avs::testing {
namespace {

class Server {
 public:
  explicit Server(const std::string& dir) {
    const std::string port_file = dir + "/port";
    std::filesystem::remove(port_file);
    address_ = "127.0.0.1:" + std::to_string(FreePort());
    process_ = std::make_unique<Process>(
        std::vector<std::string>{BinPath("avs-server"), "--listen", address_, "--port-file", port_file}, dir,
        "server");
    EXPECT_TRUE(WaitFor([&] { return std::filesystem::exists(port_file); }, std::chrono::seconds(10)));
    stub_ = avs::v1::SearchService::NewStub(grpc::CreateChannel(address_, grpc::InsecureChannelCredentials()));
  }
  ~Server() {
    process_->Signal(SIGTERM);
    process_->Wait(std::chrono::seconds(10));
  }
  const std::string& address() const { return address_; }
  std::optional<avs::v1::Robot> Robot() {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
    avs::v1::ListRobotsResponse response;
    if (!stub_->ListRobots(&context, {}, &response).ok() || response.robots_size() == 0) return std::nullopt;
    return response.robots(0);
  }
  avs::v1::AckStatus Send(const avs::v1::Command& command) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
    avs::v1::SendCommandRequest request;
    request.set_robot_id("avs-robot-1");
    *request.mutable_command() = command;
    avs::v1::SendCommandResponse response;
    EXPECT_TRUE(stub_->SendCommand(&context, request, &response).ok());
    return response.ack().status();
  }

 private:
  std::string address_;
  std::unique_ptr<Process> process_;
  std::unique_ptr<avs::v1::SearchService::Stub> stub_;
};

avs::v1::Command GoTo(double x, double y) {
  avs::v1::Command c;
  auto* w = c.mutable_follow_path()->add_waypoints();
  w->set_x(x);
  w->set_y(y);
  c.mutable_follow_path()->set_max_speed_mps(0.5);
  return c;
}

TEST(ReplayIntegrationTest, ARecordedRunReplaysThroughTheSamePipeline) {
  const std::string dir = MakeTempDir();
  std::string recording;
  {
    Server server(dir);
    Process onboard({BinPath("avs-onboard"), "--config", "firmware_config/robot.yaml", "--server", server.address(),
                     "--record-dir", dir + "/rec"},
                    dir, "record");
    ASSERT_TRUE(WaitFor([&] { return server.Robot() && server.Robot()->connected(); }, std::chrono::seconds(15)))
        << onboard.Stderr();
    ASSERT_EQ(server.Send(GoTo(1.5, 0.0)), avs::v1::ACK_STATUS_ACCEPTED);
    ASSERT_TRUE(WaitFor([&] { return server.Robot()->pose_odom().x() > 1.3; }, std::chrono::seconds(15)))
        << server.Robot()->DebugString() << onboard.Stderr();
    std::this_thread::sleep_for(std::chrono::seconds(1));
    onboard.Signal(SIGINT);
    ASSERT_EQ(onboard.Wait(std::chrono::seconds(10)), std::optional<int>(0)) << onboard.Stderr();
    for (const auto& e : std::filesystem::directory_iterator(dir + "/rec")) recording = e.path().string();
  }
  ASSERT_FALSE(recording.empty());
  absl::StatusOr<onboard::app::Recording> recorded = onboard::app::LoadRecording(recording);
  ASSERT_TRUE(recorded.ok()) << recorded.status();
  ASSERT_GT(recorded->scans.size(), 20u);
  const double final_x = recorded->odometry.back().x;
  ASSERT_GT(final_x, 1.3);

  Server server(dir);
  Process replay({BinPath("avs-onboard"), "--config", "firmware_config/robot.yaml", "--server", server.address(),
                  "--hardware", "replay:" + recording, "--no-record", "--exit-when-replayed"},
                 dir, "replay");
  ASSERT_TRUE(WaitFor([&] { return server.Robot() && server.Robot()->connected(); }, std::chrono::seconds(15)))
      << replay.Stderr();
  EXPECT_EQ(server.Robot()->hello().hardware(), "replay");
  EXPECT_EQ(server.Send(GoTo(5.0, 0.0)), avs::v1::ACK_STATUS_REJECTED_UNSUPPORTED);
  double max_x = 0;
  uint64_t telemetry = 0;
  ASSERT_TRUE(WaitFor(
      [&] {
        if (auto r = server.Robot()) {
          max_x = std::max(max_x, r->pose_odom().x());
          telemetry = r->telemetry_received();
        }
        return !replay.Running();
      },
      std::chrono::seconds(60)))
      << replay.Stderr();
  EXPECT_EQ(replay.Wait(std::chrono::seconds(1)), std::optional<int>(0)) << replay.Stderr();
  EXPECT_THAT(replay.Stdout(), ::testing::HasSubstr("replay finished"));
  EXPECT_NEAR(max_x, final_x, 0.1) << "the replayed odometry retraces the recorded drive";
  // Odometry at 20 Hz and every recorded scan went out again.
  EXPECT_GT(telemetry, recorded->scans.size() + 2 * static_cast<uint64_t>(recorded->duration_s) * 10);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace avs::testing
