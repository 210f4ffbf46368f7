// Saved maps on the real avs-server over real gRPC on loopback (paper §VIII-B "known
// map"; search.proto SaveMap, ListMaps, StartSearch with MAP_MODE_KNOWN): the simulated
// robot (avs-onboard in three_rooms) maps where it stands, the map is saved into the
// server's --maps-dir and read back; every bad request gets its status; a corrupt archive
// gives a clean error naming the file and the server carries on; avsctl's map save and
// known-map search start, with their exit codes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "avs/v1/robot_link.grpc.pb.h"
#include "avs/v1/search.grpc.pb.h"
#include "grpcpp/create_channel.h"
#include "tests/support/hand_robot.h"
#include "tests/support/process.h"

namespace avs::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::unique_ptr<grpc::ClientContext> Context(int seconds = 10) {
  auto context = std::make_unique<grpc::ClientContext>();
  context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(seconds));
  return context;
}

// avs-server on a free port, with `extra` flags; its logs and maps in `dir`.
class ServerProcess {
 public:
  ServerProcess(const std::string& dir, const std::string& name, std::vector<std::string> extra) {
    const std::string port_file = dir + "/" + name + ".port";
    std::vector<std::string> argv = {BinPath("avs-server"), "--listen", "127.0.0.1:0", "--port-file", port_file};
    argv.insert(argv.end(), extra.begin(), extra.end());
    process_ = std::make_unique<Process>(argv, dir, name);
    EXPECT_TRUE(WaitFor([&] { return !ReadFile(port_file).empty(); }, std::chrono::seconds(10))) << process_->Stderr();
    address_ = "127.0.0.1:" + std::to_string(std::atoi(ReadFile(port_file).c_str()));
    channel_ = grpc::CreateChannel(address_, grpc::InsecureChannelCredentials());
    search_ = avs::v1::SearchService::NewStub(channel_);
  }
  ~ServerProcess() {
    process_->Signal(SIGTERM);
    EXPECT_EQ(process_->Wait(std::chrono::seconds(15)), std::optional<int>(0)) << process_->Stderr();
  }
  const std::string& address() const { return address_; }
  avs::v1::SearchService::Stub& search() { return *search_; }
  std::shared_ptr<grpc::Channel> channel() { return channel_; }
  Process& process() { return *process_; }

 private:
  std::unique_ptr<Process> process_;
  std::string address_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<avs::v1::SearchService::Stub> search_;
};

avs::v1::StartSearchRequest KnownSearch(const std::string& robot, const std::string& map) {
  avs::v1::StartSearchRequest r;
  r.set_robot_id(robot);
  r.set_target_label("cereal_box");
  r.set_method(avs::v1::SEARCH_METHOD_INFORMED);
  r.set_map_mode(avs::v1::MAP_MODE_KNOWN);
  r.set_known_map(map);
  r.mutable_start_pose_map()->set_x(0.0);
  r.mutable_start_pose_map()->set_y(0.0);
  r.mutable_start_pose_map()->set_yaw(0.0);
  r.set_timeout_s(600);
  return r;
}

class KnownMapServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir();
    maps_ = dir_ + "/maps";
    server_ = std::make_unique<ServerProcess>(dir_, "server", std::vector<std::string>{"--maps-dir", maps_});
  }
  void TearDown() override {
    if (onboard_) {
      onboard_->Signal(SIGINT);
      onboard_->Wait(std::chrono::seconds(10));
    }
    server_.reset();
    if (!HasFailure()) fs::remove_all(dir_);
  }

  // avs-onboard in three_rooms at its start, until the server has mapped some scans.
  void StartMappedRobot() {
    onboard_ = std::make_unique<Process>(
        std::vector<std::string>{BinPath("avs-onboard"), "--config", "firmware_config/robot.yaml", "--server",
                                 server_->address(), "--no-record", "--world", "tools/sim/worlds/three_rooms.yaml",
                                 "--time-scale", "3"},
        dir_, "onboard");
    avs::v1::GetPlaceMapRequest request;
    request.set_robot_id(kRobot);
    ASSERT_TRUE(WaitFor(
        [&] {
          avs::v1::GetPlaceMapResponse r;
          return server_->search().GetPlaceMap(Context().get(), request, &r).ok() && r.place_map().places_size() > 0;
        },
        std::chrono::seconds(30)))
        << onboard_->Stderr() << server_->process().Stderr();
  }

  grpc::Status SaveMap(const std::string& robot, const std::string& name, bool overwrite,
                       avs::v1::SaveMapResponse* out = nullptr) {
    avs::v1::SaveMapRequest request;
    request.set_robot_id(robot);
    request.set_name(name);
    request.set_overwrite(overwrite);
    avs::v1::SaveMapResponse response;
    grpc::Status s = server_->search().SaveMap(Context().get(), request, &response);
    if (out != nullptr) *out = response;
    return s;
  }
  grpc::Status Start(const avs::v1::StartSearchRequest& request, avs::v1::Search* out = nullptr) {
    avs::v1::StartSearchResponse response;
    grpc::Status s = server_->search().StartSearch(Context(30).get(), request, &response);
    if (out != nullptr) *out = response.search();
    return s;
  }
  void Cancel(const std::string& id) {
    avs::v1::CancelSearchRequest request;
    request.set_search_id(id);
    avs::v1::CancelSearchResponse response;
    EXPECT_TRUE(server_->search().CancelSearch(Context().get(), request, &response).ok());
  }

  static constexpr char kRobot[] = "avs-robot-1";  // firmware_config/robot.yaml
  std::string dir_, maps_;
  std::unique_ptr<ServerProcess> server_;
  std::unique_ptr<Process> onboard_;
};

TEST_F(KnownMapServerTest, SaveMapWritesTheArchiveAndEveryBadRequestGetsItsStatus) {
  // Before any robot: unknown robot, and names that are not plain names.
  EXPECT_EQ(SaveMap("nobody", "m", false).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(SaveMap("", "m", false).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  for (const std::string& name : std::vector<std::string>{"", "..", "../m", "a/b", "/tmp/m", ".hidden", "two words", std::string(129, 'm')}) {
    const grpc::Status s = SaveMap(kRobot, name, true);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << "'" << name << "'";
    EXPECT_THAT(s.error_message(), HasSubstr("[A-Za-z0-9_.-]")) << name;
  }
  // A robot that is connected but sent nothing, then only odometry: nothing mapped yet.
  auto link = avs::v1::RobotLink::NewStub(server_->channel());
  {
    HandRobot hand(link.get(), "hand");
    ASSERT_TRUE(hand.welcomed());
    grpc::Status s = SaveMap("hand", "m", false);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << s.error_message();
    EXPECT_THAT(s.error_message(), HasSubstr("mapped yet"));
    avs::v1::ConnectRequest odometry;
    odometry.mutable_telemetry()->set_sequence(1);
    odometry.mutable_telemetry()->mutable_odometry()->mutable_header()->mutable_stamp()->set_seconds(100);
    ASSERT_TRUE(hand.stream->Write(odometry));
    ASSERT_TRUE(WaitFor(
        [&] {
          avs::v1::ListRobotsResponse r;
          return server_->search().ListRobots(Context().get(), {}, &r).ok() && r.robots_size() == 1 &&
                 r.robots(0).telemetry_received() == 1;
        },
        std::chrono::seconds(5)));
    // The model exists once the odometry went through the robot's telemetry worker.
    EXPECT_TRUE(WaitFor(
        [&] {
          s = SaveMap("hand", "m", false);
          return s.error_message().find("no laser scan mapped yet") != std::string::npos;
        },
        std::chrono::seconds(5)))
        << s.error_message();
    EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  }
  EXPECT_FALSE(fs::exists(maps_ + "/m")) << "a failed save leaves nothing";

  StartMappedRobot();
  avs::v1::SaveMapResponse saved;
  grpc::Status s = SaveMap(kRobot, "start_area", false, &saved);
  ASSERT_TRUE(s.ok()) << s.error_message() << server_->process().Stderr();
  EXPECT_EQ(saved.name(), "start_area");
  EXPECT_EQ(fs::canonical(saved.path()), fs::canonical(maps_ + "/start_area"));
  EXPECT_FALSE(saved.replaced());
  std::vector<std::string> files;
  uint64_t sum = 0;
  for (const auto& f : saved.files()) {
    files.push_back(f.name());
    EXPECT_EQ(f.size_bytes(), fs::file_size(maps_ + "/start_area/" + f.name())) << f.name();
    sum += f.size_bytes();
  }
  EXPECT_THAT(files, ::testing::IsSupersetOf({"known_map.yaml", "grid.yaml", "grid.pgm", "grid.logodds", "places.yaml"}));
  EXPECT_EQ(saved.total_bytes(), sum);
  EXPECT_GE(saved.places(), 1u);
  EXPECT_GE(saved.rooms(), 1u);
  EXPECT_GT(saved.grid_width(), 20u);
  EXPECT_GT(saved.grid_height(), 20u);
  EXPECT_DOUBLE_EQ(saved.grid_resolution_m(), 0.05);
  EXPECT_EQ(saved.header().frame_id(), "map");
  EXPECT_GT(saved.header().stamp().seconds(), 0);
  EXPECT_LT(std::hypot(saved.robot_pose_map().x(), saved.robot_pose_map().y()), 0.3) << "the robot stands at its start";
  // The standard half of the archive opens as what it says it is: a map_server YAML.
  EXPECT_THAT(ReadFile(maps_ + "/start_area/grid.yaml"), HasSubstr("image: grid.pgm"));

  // The name is taken unless overwrite is set.
  s = SaveMap(kRobot, "start_area", false);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::ALREADY_EXISTS);
  EXPECT_THAT(s.error_message(), HasSubstr("overwrite"));
  ASSERT_TRUE(SaveMap(kRobot, "start_area", true, &saved).ok());
  EXPECT_TRUE(saved.replaced());
  for (const fs::directory_entry& e : fs::directory_iterator(maps_)) {
    EXPECT_EQ(e.path().filename(), "start_area") << "no temporary or old archive is left";
  }

  avs::v1::ListMapsResponse listed;
  ASSERT_TRUE(server_->search().ListMaps(Context().get(), {}, &listed).ok());
  ASSERT_EQ(listed.maps_size(), 1);
  EXPECT_EQ(listed.maps(0).name(), "start_area");
  EXPECT_EQ(listed.maps(0).total_bytes(), saved.total_bytes());
  EXPECT_TRUE(listed.maps(0).error().empty()) << listed.maps(0).error();
  EXPECT_EQ(listed.maps(0).header().stamp().seconds(), saved.header().stamp().seconds());
}

TEST_F(KnownMapServerTest, KnownMapSearchRequestsAreCheckedAndACorruptArchiveIsACleanError) {
  StartMappedRobot();
  ASSERT_TRUE(SaveMap(kRobot, "good", false).ok());
  // Bad requests, each with the status search.proto names.
  auto with = [&](const std::function<void(avs::v1::StartSearchRequest*)>& edit) {
    avs::v1::StartSearchRequest r = KnownSearch(kRobot, "good");
    edit(&r);
    return Start(r);
  };
  auto expect = [&](grpc::StatusCode code, const std::string& text, const grpc::Status& s) {
    EXPECT_EQ(s.error_code(), code) << s.error_message();
    EXPECT_THAT(s.error_message(), HasSubstr(text));
  };
  expect(grpc::StatusCode::INVALID_ARGUMENT, "needs known_map",
         with([](avs::v1::StartSearchRequest* r) { r->clear_known_map(); }));
  expect(grpc::StatusCode::INVALID_ARGUMENT, "known_map must be a map name",
         with([](avs::v1::StartSearchRequest* r) { r->set_known_map("../good"); }));
  expect(grpc::StatusCode::INVALID_ARGUMENT, "needs start_pose_map",
         with([](avs::v1::StartSearchRequest* r) { r->clear_start_pose_map(); }));
  expect(grpc::StatusCode::INVALID_ARGUMENT, "start_pose_map must be finite",
         with([](avs::v1::StartSearchRequest* r) { r->mutable_start_pose_map()->set_yaw(std::nan("")); }));
  expect(grpc::StatusCode::INVALID_ARGUMENT, "start_pose_map must be finite",
         with([](avs::v1::StartSearchRequest* r) { r->mutable_start_pose_map()->set_x(INFINITY); }));
  expect(grpc::StatusCode::INVALID_ARGUMENT, "start_tolerance_m",
         with([](avs::v1::StartSearchRequest* r) { r->set_start_tolerance_m(10); }));
  expect(grpc::StatusCode::INVALID_ARGUMENT, "for map_mode MAP_MODE_KNOWN only",
         with([](avs::v1::StartSearchRequest* r) { r->set_map_mode(avs::v1::MAP_MODE_UNKNOWN); }));
  expect(grpc::StatusCode::NOT_FOUND, "no saved map named 'elsewhere'",
         with([](avs::v1::StartSearchRequest* r) { r->set_known_map("elsewhere"); }));
  expect(grpc::StatusCode::NOT_FOUND, "not connected",
         with([](avs::v1::StartSearchRequest* r) { r->set_robot_id("nobody"); }));

  // Corrupt archives: a truncated exact grid, a manifest of an unknown version, a missing
  // 3-D map file. Each is a clean FAILED_PRECONDITION naming the file; nothing crashes.
  const std::vector<std::pair<std::string, std::function<void(const std::string&)>>> damage = {
      {"grid.logodds: byte",
       [](const std::string& d) {
         const std::string bytes = ReadFile(d + "/grid.logodds");
         std::ofstream(d + "/grid.logodds", std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
       }},
      {"known_map.yaml:3:10: version",
       [](const std::string& d) {
         std::string m = ReadFile(d + "/known_map.yaml");
         m.replace(m.find("version: 1"), 10, "version: 9");
         std::ofstream(d + "/known_map.yaml", std::ios::trunc) << m;
       }},
      {"places.yaml", [](const std::string& d) { fs::remove(d + "/places.yaml"); }},
  };
  for (size_t k = 0; k < damage.size(); ++k) {
    const std::string name = "broken" + std::to_string(k);
    fs::copy(maps_ + "/good", maps_ + "/" + name);
    damage[k].second(maps_ + "/" + name);
    avs::v1::Search failed;
    const grpc::Status s = Start(KnownSearch(kRobot, name), &failed);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << name << ": " << s.error_message();
    EXPECT_THAT(s.error_message(), HasSubstr("saved map '" + name + "' cannot be loaded")) << s.error_message();
    EXPECT_THAT(s.error_message(), HasSubstr(damage[k].first)) << s.error_message();
  }
  ASSERT_TRUE(server_->process().Running()) << server_->process().Stderr();

  // The good map still starts a search: the robot's model is the saved map's at once.
  avs::v1::GetPlaceMapRequest pm;
  pm.set_robot_id(kRobot);
  avs::v1::Search search;
  grpc::Status s = Start(KnownSearch(kRobot, "good"), &search);
  ASSERT_TRUE(s.ok()) << s.error_message() << server_->process().Stderr();
  EXPECT_EQ(search.state(), avs::v1::SEARCH_STATE_RUNNING);
  EXPECT_EQ(search.map_mode(), avs::v1::MAP_MODE_KNOWN);
  EXPECT_EQ(search.known_map(), "good");
  EXPECT_TRUE(search.has_start_pose_map());
  avs::v1::GetPlaceMapResponse map;
  ASSERT_TRUE(server_->search().GetPlaceMap(Context().get(), pm, &map).ok());
  EXPECT_GE(map.place_map().rooms_size(), 1);
  Cancel(search.search_id());
  EXPECT_THAT(server_->process().Stderr(), HasSubstr("world model replaced by saved map 'good'"));
}

TEST(KnownMapNoMapsDirTest, WithoutMapsDirEverythingNamesTheFlag) {
  const std::string dir = MakeTempDir();
  {
    ServerProcess server(dir, "plain", {});
    auto link = avs::v1::RobotLink::NewStub(server.channel());
    HandRobot hand(link.get(), "hand");
    ASSERT_TRUE(hand.welcomed());
    avs::v1::SaveMapRequest save;
    save.set_robot_id("hand");
    save.set_name("m");
    avs::v1::SaveMapResponse saved;
    grpc::Status s = server.search().SaveMap(Context().get(), save, &saved);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
    EXPECT_THAT(s.error_message(), HasSubstr("--maps-dir"));
    avs::v1::ListMapsResponse listed;
    s = server.search().ListMaps(Context().get(), {}, &listed);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
    EXPECT_THAT(s.error_message(), HasSubstr("--maps-dir"));
    avs::v1::StartSearchResponse started;
    s = server.search().StartSearch(Context().get(), KnownSearch("hand", "m"), &started);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
    EXPECT_THAT(s.error_message(), HasSubstr("--maps-dir"));
  }
  // A maps dir that cannot be one is a configuration error.
  std::ofstream(dir + "/file") << "x";
  std::string out;
  EXPECT_EQ(RunToExit({BinPath("avs-server"), "--listen", "127.0.0.1:0", "--maps-dir", dir + "/file"}, &out), 2);
  EXPECT_THAT(out, HasSubstr("maps_dir"));
  fs::remove_all(dir);
}

TEST_F(KnownMapServerTest, AvsctlSavesMapsAndStartsKnownMapSearches) {
  StartMappedRobot();
  const std::string ctl = BinPath("avsctl");
  const std::vector<std::string> base = {ctl, "--server", server_->address()};
  auto run = [&](std::vector<std::string> args, std::string* out) {
    std::vector<std::string> argv = base;
    argv.insert(argv.end(), args.begin(), args.end());
    return RunToExit(argv, out, std::chrono::seconds(30));
  };
  std::string out;
  ASSERT_EQ(run({"map", "save", kRobot, "desk"}, &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("saved map 'desk'"));
  EXPECT_THAT(out, HasSubstr("grid.logodds"));
  EXPECT_THAT(out, HasSubstr("--start-pose"));
  EXPECT_EQ(run({"map", "save", kRobot, "desk"}, &out), 4) << out;  // rejected by the server: the name is taken
  EXPECT_THAT(out, HasSubstr("overwrite"));
  ASSERT_EQ(run({"map", "save", kRobot, "desk", "--overwrite"}, &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("replaced map 'desk'"));
  ASSERT_EQ(run({"map", "list"}, &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("desk  "));
  // Usage errors: exit 2 with what is wrong.
  const std::vector<std::pair<std::vector<std::string>, std::string>> usage = {
      {{"map", "save", kRobot, "../desk"}, "NAME must be a map name"},
      {{"map", "save", kRobot}, "wrong arguments"},
      {{"search", "start", "--robot", kRobot, "--target", "cereal_box", "--map-mode", "known"}, "needs --map NAME"},
      {{"search", "start", "--robot", kRobot, "--target", "cereal_box", "--map", "desk"}, "needs --start-pose"},
      {{"search", "start", "--robot", kRobot, "--target", "cereal_box", "--map", "desk", "--start-pose", "1,2"},
       "--start-pose must be X,Y,YAW"},
      {{"search", "start", "--robot", kRobot, "--target", "cereal_box", "--map", "desk", "--start-pose", "1,2,nan"},
       "--start-pose must be X,Y,YAW"},
      {{"search", "start", "--robot", kRobot, "--target", "cereal_box", "--map", "desk", "--start-pose", "0,0,0",
        "--start-tolerance", "9,1"},
       "--start-tolerance"},
      {{"search", "start", "--robot", kRobot, "--target", "cereal_box", "--map-mode", "unknown", "--map", "desk"},
       "are for --map-mode known"},
      {{"search", "start", "--robot", kRobot, "--target", "cereal_box", "--map", "known"},
       "--map names a saved map; the map mode is --map-mode known"},
      {{"search", "start", "--robot", kRobot, "--target", "cereal_box", "--map-mode", "foggy"}, "--map-mode must be"},
  };
  for (const auto& [args, message] : usage) {
    EXPECT_EQ(run(args, &out), 2) << args.back() << ": " << out;
    EXPECT_THAT(out, HasSubstr(message));
  }
  EXPECT_EQ(run({"search", "start", "--robot", kRobot, "--target", "cereal_box", "--map", "nowhere", "--start-pose",
                 "0,0,0"},
                &out),
            4);
  EXPECT_THAT(out, HasSubstr("no saved map named 'nowhere'"));
  ASSERT_EQ(run({"search", "start", "--robot", kRobot, "--target", "cereal_box", "--map-mode", "known", "--map", "desk",
                 "--start-pose", "0.0,0.0,0.0", "--start-tolerance", "0.5,0.2", "--json"},
                &out),
            0)
      << out;
  EXPECT_THAT(out, HasSubstr("\"map_mode\":\"MAP_MODE_KNOWN\""));
  EXPECT_THAT(out, HasSubstr("\"known_map\":\"desk\""));
  const size_t at = out.find("\"search_id\":\"");
  ASSERT_NE(at, std::string::npos);
  const std::string id = out.substr(at + 13, out.find('"', at + 13) - at - 13);
  EXPECT_EQ(run({"search", "cancel", id}, &out), 0) << out;
}

}  // namespace
}  // namespace avs::testing
