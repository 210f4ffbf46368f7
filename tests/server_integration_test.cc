// The real avs-server process on a free loopback port, probed over real gRPC:
// health, reflection, the bearer token, message size limits, duplicate robot ids,
// refusing non-loopback without TLS, bad configs, and avsctl's exit codes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "avs/v1/robot_link.grpc.pb.h"
#include "avs/v1/search.grpc.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"
#include "grpcpp/create_channel.h"
#include "tests/support/hand_robot.h"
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

// Telemetry of a robot standing in the middle of a 4 m x 4 m box room, sent by hand:
// odometry, laser scans of the walls and depth points of the wall ahead (camera 1 m up,
// looking along +x: packed little-endian float32 in camera_optical, as avs-onboard sends).
void SendBoxRoomTelemetry(HandRobot* robot, int scans) {
  uint64_t sequence = 0;
  auto send = [&](avs::v1::Telemetry t) {
    avs::v1::ConnectRequest request;
    t.set_sequence(++sequence);
    *request.mutable_telemetry() = std::move(t);
    ASSERT_TRUE(robot->stream->Write(request));
  };
  auto stamp = [](double s, google::protobuf::Timestamp* t) {
    t->set_seconds(static_cast<int64_t>(s));
    t->set_nanos(static_cast<int32_t>((s - std::floor(s)) * 1e9));
  };
  for (int k = 0; k < scans; ++k) {
    const double t0 = 100.0 + 0.1 * k;
    avs::v1::Telemetry odometry;
    stamp(t0, odometry.mutable_odometry()->mutable_header()->mutable_stamp());
    send(odometry);
    avs::v1::Telemetry scan;
    avs::v1::LaserScan* l = scan.mutable_laser_scan();
    stamp(t0 + 0.01, l->mutable_header()->mutable_stamp());
    const int rays = 667;
    const double a0 = -2.0944, inc = 4.1888 / (rays - 1);
    l->set_angle_min(static_cast<float>(a0));
    l->set_angle_increment(static_cast<float>(inc));
    l->set_angle_max(static_cast<float>(a0 + inc * (rays - 1)));
    l->set_range_min(0.05f);
    l->set_range_max(5.6f);
    for (int i = 0; i < rays; ++i) {
      const double a = a0 + inc * i;
      l->add_ranges(static_cast<float>(std::min(2.0 / std::max(std::abs(std::cos(a)), 1e-9),
                                                2.0 / std::max(std::abs(std::sin(a)), 1e-9))));
    }
    send(scan);
    avs::v1::Telemetry depth;
    avs::v1::DepthPoints* d = depth.mutable_depth_points();
    stamp(t0 + 0.02, d->mutable_header()->mutable_stamp());
    d->mutable_header()->set_frame_id("camera_optical");
    d->mutable_sensor_pose_odom()->mutable_position()->set_z(1.0);
    auto* q = d->mutable_sensor_pose_odom()->mutable_orientation();  // optical z = +x, x = -y, y = -z
    q->set_w(0.5);
    q->set_x(-0.5);
    q->set_y(0.5);
    q->set_z(-0.5);
    std::vector<float> xyz;
    for (float u = -0.5f; u <= 0.5f; u += 0.05f) {
      for (float v = -0.4f; v <= 0.4f; v += 0.05f) xyz.insert(xyz.end(), {u, v, 2.0f});
    }
    d->set_points(std::string(reinterpret_cast<const char*>(xyz.data()), xyz.size() * sizeof(float)));
    d->set_point_count(static_cast<uint32_t>(xyz.size() / 3));
    d->set_range_max(4.0f);
    send(depth);
  }
}

TEST(ServerIntegrationTest, OccupancyGridAndOctoMapExportsWithStatuses) {
  Server server;
  auto search = avs::v1::SearchService::NewStub(server.channel());
  auto link = avs::v1::RobotLink::NewStub(server.channel());
  HandRobot robot(link.get(), "mapper");
  ASSERT_TRUE(robot.got_first);
  auto grid = [&](const std::string& robot_id, avs::v1::GetOccupancyGridResponse* response,
                  const std::string& image = "") {
    avs::v1::GetOccupancyGridRequest request;
    request.set_robot_id(robot_id);
    request.set_image_name(image);
    return search->GetOccupancyGrid(Context().get(), request, response);
  };
  auto octomap = [&](const std::string& robot_id, uint64_t room, avs::v1::GetOctoMapResponse* response) {
    avs::v1::GetOctoMapRequest request;
    request.set_robot_id(robot_id);
    request.set_room_id(room);
    return search->GetOctoMap(Context().get(), request, response);
  };
  avs::v1::GetOccupancyGridResponse g;
  avs::v1::GetOctoMapResponse o;
  EXPECT_EQ(grid("ghost", &g).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(grid("", &g).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(grid("mapper", &g, "../etc/map.pgm").error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(grid("mapper", &g).error_code(), grpc::StatusCode::FAILED_PRECONDITION);  // nothing mapped yet
  EXPECT_EQ(octomap("ghost", 0, &o).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(octomap("mapper", 0, &o).error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(octomap("mapper", uint64_t{1} << 63, &o).error_code(), grpc::StatusCode::INVALID_ARGUMENT);

  SendBoxRoomTelemetry(&robot, 8);
  ASSERT_TRUE(WaitFor([&] { return octomap("mapper", 0, &o).ok(); }, std::chrono::seconds(10)));
  ASSERT_TRUE(grid("mapper", &g, "box.pgm").ok());
  // The laser's 240° see x from -1.15 m (where the ray at 120° meets the side walls) to the wall at 2 m.
  EXPECT_NEAR(g.grid().width() * g.grid().resolution_m(), 3.2, 0.2);
  EXPECT_NEAR(g.grid().height() * g.grid().resolution_m(), 4.0, 0.3);
  EXPECT_EQ(g.grid().cells().size(), size_t{g.grid().width()} * g.grid().height());
  EXPECT_NE(g.grid().cells().find(static_cast<char>(100)), std::string::npos);
  EXPECT_NE(g.grid().cells().find(static_cast<char>(0)), std::string::npos);
  EXPECT_EQ(g.pgm().rfind("P5\n", 0), 0u);
  EXPECT_THAT(g.yaml(), HasSubstr("image: box.pgm\n"));
  EXPECT_EQ(o.octomap_binary().rfind("# Octomap OcTree binary file", 0), 0u);
  EXPECT_DOUBLE_EQ(o.resolution_m(), 0.1);
  EXPECT_GT(o.occupied_cells(), 50u);  // the wall patch, 1 m x 0.8 m at 10 cm
  EXPECT_GT(o.free_cells(), o.occupied_cells());
  // The room the robot stands in holds the wall it looks at; an unknown room is NOT_FOUND.
  avs::v1::GetPlaceMapRequest place_request;
  place_request.set_robot_id("mapper");
  avs::v1::GetPlaceMapResponse places;
  ASSERT_TRUE(search->GetPlaceMap(Context().get(), place_request, &places).ok());
  ASSERT_EQ(places.place_map().rooms_size(), 1);
  const uint64_t room = places.place_map().rooms(0).id();
  avs::v1::GetOctoMapResponse room_map;
  ASSERT_TRUE(octomap("mapper", room, &room_map).ok());
  EXPECT_EQ(room_map.room_id(), room);
  EXPECT_EQ(room_map.occupied_cells(), o.occupied_cells());
  EXPECT_EQ(octomap("mapper", 999999, &o).error_code(), grpc::StatusCode::NOT_FOUND);

  // avsctl writes the files; bad paths and ids are errors with nonzero exits.
  const std::string avsctl = BinPath("avsctl"), dir = MakeTempDir();
  std::string out;
  ASSERT_EQ(RunToExit({avsctl, "--server", server.address(), "map", "grid", dir + "/box", "--robot", "mapper"}, &out),
            0)
      << out;
  EXPECT_EQ(ReadFile(dir + "/box.pgm"), g.pgm());
  EXPECT_THAT(ReadFile(dir + "/box.yaml"), HasSubstr("image: box.pgm\n"));
  EXPECT_THAT(ReadFile(dir + "/box.yaml"), HasSubstr("resolution: 0.05"));
  ASSERT_EQ(RunToExit({avsctl, "--server", server.address(), "map", "octomap", dir + "/all.bt", "--robot", "mapper"},
                      &out),
            0)
      << out;
  EXPECT_EQ(ReadFile(dir + "/all.bt").rfind("# Octomap OcTree binary file", 0), 0u);
  ASSERT_EQ(RunToExit({avsctl, "--server", server.address(), "map", "octomap", dir + "/room.bt", "--robot", "mapper",
                       "--room", std::to_string(room)},
                      &out),
            0)
      << out;
  EXPECT_EQ(ReadFile(dir + "/room.bt"), room_map.octomap_binary());
  // OctoMap's own tools (Debian's octomap-tools, installed by tools/avs setup) read
  // the exported .bt: convert_octree rewrites it as .ot, and bt2vrml draws its
  // occupied voxels — at least one, and no more than the finest-resolution count.
  const std::optional<std::string> convert = FindOnPath("convert_octree"), vrml = FindOnPath("bt2vrml");
  if (!convert || !vrml) {
    ADD_FAILURE() << "OctoMap's tools convert_octree and bt2vrml are not on PATH: run tools/avs setup "
                     "(Debian package octomap-tools)";
  } else {
    ASSERT_EQ(RunToExit({*convert, dir + "/all.bt", dir + "/all.ot"}, &out), 0) << out;
    EXPECT_EQ(ReadFile(dir + "/all.ot").rfind("# Octomap OcTree file", 0), 0u);
    ASSERT_EQ(RunToExit({*vrml, dir + "/all.bt"}, &out), 0) << out;
    const std::string wrl = ReadFile(dir + "/all.bt.wrl");
    size_t boxes = 0;
    for (size_t at = wrl.find("Box"); at != std::string::npos; at = wrl.find("Box", at + 3)) ++boxes;
    EXPECT_GE(boxes, 1u) << wrl.substr(0, 400);
    EXPECT_LE(boxes, room_map.occupied_cells());
  }
  EXPECT_EQ(RunToExit({avsctl, "--server", server.address(), "map", "octomap", dir + "/x.bt", "--robot", "mapper",
                       "--room", "999999"},
                      &out),
            4);
  EXPECT_EQ(RunToExit({avsctl, "--server", server.address(), "map", "octomap", dir + "/x.bt", "--robot", "ghost"}, &out),
            4);
  EXPECT_EQ(RunToExit({avsctl, "--server", server.address(), "map", "octomap", "/nonexistent-dir/x.bt", "--robot",
                       "mapper"},
                      &out),
            1);
  EXPECT_THAT(out, HasSubstr("cannot write '/nonexistent-dir/x.bt'"));
  EXPECT_EQ(RunToExit({avsctl, "--server", server.address(), "map", "grid", "/nonexistent-dir/m", "--robot", "mapper"},
                      &out),
            1);
  EXPECT_EQ(RunToExit({avsctl, "--server", server.address(), "map", "octomap", dir + "/x.bt"}, &out), 2);
  EXPECT_EQ(RunToExit({avsctl, "--server", server.address(), "map", "octomap", dir + "/x.bt", "--robot", "mapper",
                       "--room", "-3"},
                      &out),
            2);
  std::filesystem::remove_all(dir);
  EXPECT_TRUE(server.process().Running());
  robot.context.TryCancel();
}

}  // namespace
}  // namespace avs::testing
