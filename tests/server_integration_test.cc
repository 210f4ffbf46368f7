// The real avs-server process on a free loopback port, probed over real gRPC:
// health, reflection, the bearer token, message size limits, duplicate robot ids,
// refusing non-loopback without TLS, bad configs, and avsctl's exit codes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>

#include "avs/v1/robot_link.grpc.pb.h"
#include "avs/v1/search.grpc.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"
#include "grpcpp/create_channel.h"
#include "tests/support/process.h"

namespace avs::testing {
namespace {

using ::testing::HasSubstr;

class Server {
 public:
  explicit Server(std::vector<std::string> extra = {}) : dir_(MakeTempDir()) {
    std::vector<std::string> argv = {BinPath("avs-server"), "--listen", "127.0.0.1:0", "--port-file", dir_ + "/port"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    process_ = std::make_unique<Process>(argv, dir_, "server");
    EXPECT_TRUE(WaitFor([&] { return std::filesystem::exists(dir_ + "/port"); }, std::chrono::seconds(10)))
        << process_->Stderr();
    port_ = std::atoi(ReadFile(dir_ + "/port").c_str());
    channel_ = grpc::CreateChannel(address(), grpc::InsecureChannelCredentials());
  }
  ~Server() {
    process_->Signal(SIGTERM);
    process_->Wait(std::chrono::seconds(10));
    std::filesystem::remove_all(dir_);
  }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  std::shared_ptr<grpc::Channel> channel() const { return channel_; }
  Process& process() { return *process_; }

 private:
  std::string dir_;
  std::unique_ptr<Process> process_;
  int port_ = 0;
  std::shared_ptr<grpc::Channel> channel_;
};

std::unique_ptr<grpc::ClientContext> Context(const std::string& token = "") {
  auto context = std::make_unique<grpc::ClientContext>();
  context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  if (!token.empty()) context->AddMetadata("authorization", "Bearer " + token);
  return context;
}

// A robot connection made by hand: Hello, then reads the server's answer.
struct HandRobot {
  grpc::ClientContext context;
  std::unique_ptr<grpc::ClientReaderWriter<avs::v1::ConnectRequest, avs::v1::ConnectResponse>> stream;
  avs::v1::ConnectResponse first;
  bool got_first = false;

  HandRobot(avs::v1::RobotLink::Stub* stub, const std::string& robot_id) {
    stream = stub->Connect(&context);
    avs::v1::ConnectRequest hello;
    hello.mutable_hello()->set_robot_id(robot_id);
    hello.mutable_hello()->set_heartbeat_period_s(0.1);
    stream->Write(hello);
    got_first = stream->Read(&first);
  }
};

TEST(ServerIntegrationTest, HealthIsServingForEveryService) {
  Server server;
  auto health = grpc::health::v1::Health::NewStub(server.channel());
  for (const std::string service : {"", "avs.v1.RobotLink", "avs.v1.SearchService"}) {
    grpc::health::v1::HealthCheckRequest request;
    request.set_service(service);
    grpc::health::v1::HealthCheckResponse response;
    grpc::Status status = health->Check(Context().get(), request, &response);
    ASSERT_TRUE(status.ok()) << service << ": " << status.error_message();
    EXPECT_EQ(response.status(), grpc::health::v1::HealthCheckResponse::SERVING) << service;
  }
}

TEST(ServerIntegrationTest, ReflectionListsOurServicesAndDescribesThem) {
  Server server;
  auto reflection = grpc::reflection::v1alpha::ServerReflection::NewStub(server.channel());
  auto context = Context();
  auto stream = reflection->ServerReflectionInfo(context.get());
  grpc::reflection::v1alpha::ServerReflectionRequest request;
  request.set_list_services("");
  ASSERT_TRUE(stream->Write(request));
  grpc::reflection::v1alpha::ServerReflectionResponse response;
  ASSERT_TRUE(stream->Read(&response));
  std::vector<std::string> names;
  for (const auto& s : response.list_services_response().service()) names.push_back(s.name());
  EXPECT_THAT(names, ::testing::IsSupersetOf({"avs.v1.RobotLink", "avs.v1.SearchService", "grpc.health.v1.Health"}));
  // The file descriptors are served too, so grpcurl/buf curl can build requests.
  request.set_file_containing_symbol("avs.v1.SearchService");
  ASSERT_TRUE(stream->Write(request));
  ASSERT_TRUE(stream->Read(&response));
  EXPECT_GT(response.file_descriptor_response().file_descriptor_proto_size(), 0);
  stream->WritesDone();
}

TEST(ServerIntegrationTest, TokenIsRequiredWhenConfigured) {
  Server server({"--token", "s3cret"});
  auto search = avs::v1::SearchService::NewStub(server.channel());
  avs::v1::ListRobotsResponse response;
  EXPECT_EQ(search->ListRobots(Context().get(), {}, &response).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(search->ListRobots(Context("wrong").get(), {}, &response).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(search->ListRobots(Context("s3cret").get(), {}, &response).ok());
  // The server survives all of it.
  EXPECT_TRUE(server.process().Running());
}

TEST(ServerIntegrationTest, OversizedMessageIsResourceExhausted) {
  Server server({"--max-message-bytes", "4096"});
  auto search = avs::v1::SearchService::NewStub(server.channel());
  avs::v1::StartSearchRequest request;
  request.set_robot_id(std::string(8192, 'r'));
  avs::v1::StartSearchResponse response;
  EXPECT_EQ(search->StartSearch(Context().get(), request, &response).error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  avs::v1::ListRobotsResponse robots;
  EXPECT_TRUE(search->ListRobots(Context().get(), {}, &robots).ok());
}

TEST(ServerIntegrationTest, DuplicateRobotIdIsAlreadyExists) {
  Server server;
  auto link = avs::v1::RobotLink::NewStub(server.channel());
  HandRobot first(link.get(), "twin");
  ASSERT_TRUE(first.got_first);
  EXPECT_TRUE(first.first.has_welcome());
  HandRobot second(link.get(), "twin");
  EXPECT_FALSE(second.got_first);
  EXPECT_EQ(second.stream->Finish().error_code(), grpc::StatusCode::ALREADY_EXISTS);
  first.context.TryCancel();
}

TEST(ServerIntegrationTest, MalformedHelloIsInvalidArgument) {
  Server server;
  auto link = avs::v1::RobotLink::NewStub(server.channel());
  HandRobot robot(link.get(), "not a valid id!");
  EXPECT_FALSE(robot.got_first);
  EXPECT_EQ(robot.stream->Finish().error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  // A first message that is not a Hello.
  grpc::ClientContext context;
  auto stream = link->Connect(&context);
  avs::v1::ConnectRequest heartbeat;
  heartbeat.mutable_heartbeat()->set_sent(1);
  stream->Write(heartbeat);
  avs::v1::ConnectResponse response;
  EXPECT_FALSE(stream->Read(&response));
  EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::INVALID_ARGUMENT);
}

TEST(ServerIntegrationTest, NonFiniteTelemetryIsRejectedAndCounted) {
  Server server;
  auto link = avs::v1::RobotLink::NewStub(server.channel());
  HandRobot robot(link.get(), "noisy");
  ASSERT_TRUE(robot.got_first);
  avs::v1::ConnectRequest bad;
  bad.mutable_telemetry()->set_sequence(1);
  bad.mutable_telemetry()->mutable_odometry()->mutable_pose()->set_x(std::nan(""));
  ASSERT_TRUE(robot.stream->Write(bad));
  avs::v1::ConnectRequest good;
  good.mutable_telemetry()->set_sequence(2);
  good.mutable_telemetry()->mutable_odometry()->mutable_pose()->set_x(1.5);
  ASSERT_TRUE(robot.stream->Write(good));
  auto search = avs::v1::SearchService::NewStub(server.channel());
  avs::v1::Robot seen;
  EXPECT_TRUE(WaitFor(
      [&] {
        avs::v1::ListRobotsResponse response;
        if (!search->ListRobots(Context().get(), {}, &response).ok() || response.robots_size() != 1) return false;
        seen = response.robots(0);
        return seen.telemetry_received() == 1 && seen.rejected_messages() == 1;
      },
      std::chrono::seconds(5)))
      << seen.DebugString();
  EXPECT_DOUBLE_EQ(seen.pose_odom().x(), 1.5);
  robot.context.TryCancel();
}

TEST(ServerIntegrationTest, SearchLifecycleThroughAvsctl) {
  Server server;
  auto link = avs::v1::RobotLink::NewStub(server.channel());
  const std::string avsctl = BinPath("avsctl");
  std::string out;
  EXPECT_EQ(RunToExit({avsctl, "--server", server.address(), "search", "start", "--robot", "r1", "--target", "mug"},
                      &out),
            4)
      << out;  // robot not connected: rejected
  HandRobot robot(link.get(), "r1");
  ASSERT_TRUE(robot.got_first);
  EXPECT_EQ(RunToExit({avsctl, "--server", server.address(), "search", "start", "--robot", "r1", "--target",
                       "Bad Label"},
                      &out),
            4);
  ASSERT_EQ(RunToExit({avsctl, "--server", server.address(), "search", "start", "--robot", "r1", "--target", "mug"},
                      &out),
            0)
      << out;
  const std::string id = out.substr(0, out.find('\n'));
  EXPECT_THAT(id, HasSubstr("search-"));
  EXPECT_EQ(RunToExit({avsctl, "--server", server.address(), "search", "cancel", id}, &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("state=CANCELLED"));
  ASSERT_EQ(RunToExit({avsctl, "--server", server.address(), "search", "watch", id}, &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("#1 state RUNNING"));
  EXPECT_THAT(out, HasSubstr("#2 state CANCELLED"));
  EXPECT_EQ(RunToExit({avsctl, "--server", server.address(), "search", "get", "search-999"}, &out), 4);
  EXPECT_EQ(RunToExit({avsctl, "--server", server.address(), "robots", "list"}, &out), 0);
  EXPECT_THAT(out, HasSubstr("r1  connected"));
  robot.context.TryCancel();
}

TEST(ServerIntegrationTest, AvsctlUsageAndUnreachableExitCodes) {
  const std::string avsctl = BinPath("avsctl");
  std::string out;
  EXPECT_EQ(RunToExit({avsctl, "--bogus"}, &out), 2);
  EXPECT_EQ(RunToExit({avsctl}, &out), 2);
  EXPECT_EQ(RunToExit({avsctl, "--help"}, &out), 0);
  EXPECT_THAT(out, HasSubstr("search start"));
  const std::string dead = "127.0.0.1:" + std::to_string(FreePort());
  EXPECT_EQ(RunToExit({avsctl, "--server", dead, "--call-timeout", "0.5", "health"}, &out), 3) << out;
  Server server;
  EXPECT_EQ(RunToExit({avsctl, "--server", server.address(), "search", "frobnicate"}, &out), 2);
  EXPECT_EQ(RunToExit({avsctl, "--server", server.address(), "search", "start", "--robot", "r"}, &out), 2);
  EXPECT_EQ(RunToExit({avsctl, "--server", server.address(), "robots", "goto", "r", "nan", "1"}, &out), 2);
  EXPECT_THAT(out, HasSubstr("finite X and Y"));
  EXPECT_EQ(RunToExit({avsctl, "--server", server.address(), "robots", "goto", "r", "1", "1", "--speed", "0"}, &out),
            2);
  // A well-formed goto to a robot that is not connected is rejected by the server.
  EXPECT_EQ(RunToExit({avsctl, "--server", server.address(), "robots", "goto", "r", "1", "1"}, &out), 4);
}

TEST(ServerIntegrationTest, RefusesNonLoopbackWithoutTlsAndBadConfigs) {
  const std::string server = BinPath("avs-server");
  std::string out;
  EXPECT_EQ(RunToExit({server, "--listen", "0.0.0.0:0"}, &out), 2);
  EXPECT_THAT(out, HasSubstr("without TLS"));
  const std::string dir = MakeTempDir();
  std::ofstream(dir + "/bad.yaml") << "listen_address: 127.0.0.1:0\nheartbeat_period_s: often\n";
  EXPECT_EQ(RunToExit({server, "--config", dir + "/bad.yaml"}, &out), 2);
  EXPECT_THAT(out, HasSubstr("bad.yaml:2:21: heartbeat_period_s: expected a finite number, got 'often'"));
  std::ofstream(dir + "/unknown.yaml") << "listen_adress: 127.0.0.1:0\n";
  EXPECT_EQ(RunToExit({server, "--config", dir + "/unknown.yaml"}, &out), 2);
  EXPECT_THAT(out, HasSubstr("unknown.yaml:1:1: listen_adress: unknown key"));
  EXPECT_EQ(RunToExit({server, "--config", dir + "/missing.yaml"}, &out), 2);
  EXPECT_EQ(RunToExit({server, "--no-such-flag"}, &out), 2);
  std::filesystem::remove_all(dir);
}

TEST(ServerIntegrationTest, SigtermShutsDownCleanlyWithAStreamOpen) {
  Server server;
  auto link = avs::v1::RobotLink::NewStub(server.channel());
  HandRobot robot(link.get(), "r1");
  ASSERT_TRUE(robot.got_first);
  server.process().Signal(SIGTERM);
  EXPECT_EQ(server.process().Wait(std::chrono::seconds(10)), std::optional<int>(0));
  EXPECT_THAT(server.process().Stdout(), HasSubstr("stopped"));
}

}  // namespace
}  // namespace avs::testing
