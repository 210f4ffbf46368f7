// Telemetry over RobotLink (DESIGN.md §9: streaming ≥ 5× the throughput of one
// unary call per message). Both sides are the real thing on loopback: the
// server's RobotLinkService + SessionRegistry receive a Connect stream, and for
// the comparison a unary sink method (a generic gRPC handler that accepts the
// same serialized Telemetry and answers empty) receives one call per message.
// The message mix is the robot's: per laser scan (667 ranges, 10 Hz) two
// odometry messages (20 Hz).
//
// Figures: telemetry_stream_msgs_per_s, telemetry_unary_msgs_per_s,
// telemetry_stream_vs_unary_x, onboard_cpu_percent.
#include <benchmark/benchmark.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <future>
#include <thread>

#include "avs/v1/robot_link.grpc.pb.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/generic/async_generic_service.h"
#include "grpcpp/generic/generic_stub.h"
#include "grpcpp/security/credentials.h"
#include "grpcpp/security/server_credentials.h"
#include "grpcpp/server_builder.h"
#include "grpcpp/support/byte_buffer.h"
#include "offboard/service/robot_link_service.h"
#include "offboard/service/session_registry.h"
#include "tests/support/process.h"

namespace avs::bench {
namespace {

constexpr char kSinkMethod[] = "/avs.bench.TelemetrySink/Put";

// Unary sink: read one request, answer an empty response.
class SinkService final : public grpc::CallbackGenericService {
 public:
  grpc::ServerGenericBidiReactor* CreateReactor(grpc::GenericCallbackServerContext* context) override {
    class Reactor final : public grpc::ServerGenericBidiReactor {
     public:
      Reactor(SinkService* service, bool known) : service_(service) {
        grpc::Slice empty;
        response_ = grpc::ByteBuffer(&empty, 1);  // a valid, empty message
        if (!known) {
          Finish(grpc::Status(grpc::StatusCode::UNIMPLEMENTED, "unknown method"));
          return;
        }
        StartRead(&request_);
      }
      void OnReadDone(bool ok) override {
        if (!ok) {
          Finish(grpc::Status::OK);
          return;
        }
        service_->received_.fetch_add(1, std::memory_order_relaxed);
        StartWriteAndFinish(&response_, grpc::WriteOptions(), grpc::Status::OK);
      }
      void OnDone() override { delete this; }

     private:
      SinkService* service_;
      grpc::ByteBuffer request_, response_;
    };
    return new Reactor(this, context->method() == kSinkMethod);
  }
  std::atomic<uint64_t> received_{0};
};

std::vector<avs::v1::Telemetry> Mix(int n) {
  std::vector<avs::v1::Telemetry> out;
  for (int i = 0; i < n; ++i) {
    avs::v1::Telemetry t;
    if (i % 3 == 0) {
      auto* scan = t.mutable_laser_scan();
      scan->mutable_header()->set_frame_id("laser");
      scan->set_angle_min(-2.094f);
      scan->set_angle_increment(0.00628f);
      scan->set_angle_max(2.094f);
      scan->set_range_min(0.02f);
      scan->set_range_max(5.6f);
      for (int k = 0; k < 667; ++k) scan->add_ranges(1.0f + 0.001f * static_cast<float>(k));
    } else {
      auto* odom = t.mutable_odometry();
      odom->mutable_header()->set_frame_id("odom");
      odom->mutable_pose()->set_x(0.01 * i);
      odom->set_linear_velocity_mps(0.4);
    }
    t.set_sequence(static_cast<uint64_t>(i + 1));
    out.push_back(std::move(t));
  }
  return out;
}

void BM_TelemetryStreamVsUnary(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  offboard::service::SessionRegistry sessions;
  offboard::service::RobotLinkService link(&sessions, {});
  SinkService sink;
  int port = 0;
  grpc::ServerBuilder builder;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&link);
  builder.RegisterCallbackGenericService(&sink);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (server == nullptr || port == 0) {
    state.SkipWithError("cannot start the loopback server");
    return;
  }
  auto channel = grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials());
  const std::vector<avs::v1::Telemetry> messages = Mix(n);
  double stream_rate = 0, unary_rate = 0;
  int round = 0;
  for (auto _ : state) {
    // Streaming: one Connect stream, Hello → Welcome, then every message.
    const std::string robot = "bench-" + std::to_string(round++);
    auto stub = avs::v1::RobotLink::NewStub(channel);
    grpc::ClientContext context;
    auto stream = stub->Connect(&context);
    avs::v1::ConnectRequest hello;
    hello.mutable_hello()->set_robot_id(robot);
    hello.mutable_hello()->set_firmware_config_sha256(std::string(64, 'a'));
    hello.mutable_hello()->set_heartbeat_period_s(0.1);
    stream->Write(hello);
    avs::v1::ConnectResponse welcome;
    if (!stream->Read(&welcome) || !welcome.has_welcome()) {
      state.SkipWithError("no Welcome");
      return;
    }
    std::thread drain([&] {
      avs::v1::ConnectResponse m;
      while (stream->Read(&m)) {
      }
    });
    const auto t0 = std::chrono::steady_clock::now();
    avs::v1::ConnectRequest request;
    for (const auto& t : messages) {
      *request.mutable_telemetry() = t;
      stream->Write(request);
    }
    // Done when the server has taken every message in.
    while (true) {
      auto r = sessions.GetRobot(robot);
      if (r.ok() && r->telemetry_received() >= static_cast<uint64_t>(n)) break;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    const double stream_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    context.TryCancel();
    drain.join();
    stream->Finish();

    // Unary: one call per message, each waited for (as a naive robot would).
    grpc::GenericStub generic(channel);
    const auto t1 = std::chrono::steady_clock::now();
    for (const auto& t : messages) {
      const std::string bytes = t.SerializeAsString();
      grpc::Slice slice(bytes);
      grpc::ByteBuffer req(&slice, 1), resp;
      grpc::ClientContext call;
      std::promise<grpc::Status> done;
      generic.UnaryCall(&call, kSinkMethod, grpc::StubOptions(), &req, &resp,
                        [&](grpc::Status s) { done.set_value(std::move(s)); });
      if (!done.get_future().get().ok()) {
        state.SkipWithError("unary call failed");
        return;
      }
    }
    const double unary_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    stream_rate = n / stream_s;
    unary_rate = n / unary_s;
  }
  state.counters["telemetry_stream_msgs_per_s"] = stream_rate;
  state.counters["telemetry_unary_msgs_per_s"] = unary_rate;
  state.counters["telemetry_stream_vs_unary_x"] = stream_rate / unary_rate;
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(1));
}
BENCHMARK(BM_TelemetryStreamVsUnary)->Arg(6000)->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();

// CPU of the avs-onboard process (sim backend: it also simulates its laser and
// drives, so this bounds the real robot's figure from above) while connected to
// avs-server and streaming, over AVS_ONBOARD_CPU_SECONDS (default 20).
double ProcessCpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  std::getline(in, line);
  // Fields after the parenthesised command: state is field 3; utime 14, stime 15.
  std::istringstream rest(line.substr(line.rfind(')') + 2));
  std::string field;
  double utime = 0, stime = 0;
  for (int i = 3; i <= 15 && rest >> field; ++i) {
    if (i == 14) utime = std::stod(field);
    if (i == 15) stime = std::stod(field);
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

void BM_OnboardCpu(benchmark::State& state) {
  const char* env = std::getenv("AVS_ONBOARD_CPU_SECONDS");
  const double seconds = env != nullptr ? std::max(2.0, std::atof(env)) : 20.0;
  for (auto _ : state) {
    const std::string dir = testing::MakeTempDir();
    const std::string address = "127.0.0.1:" + std::to_string(testing::FreePort());
    testing::Process server({testing::BinPath("avs-server"), "--listen", address}, dir, "server");
    testing::Process onboard({testing::BinPath("avs-onboard"), "--config", "firmware_config/robot.yaml", "--server",
                              address, "--record-dir", dir + "/recording"},
                             dir, "onboard");
    std::this_thread::sleep_for(std::chrono::seconds(2));  // start-up and connection
    if (!onboard.Running() || !server.Running()) {
      state.SkipWithError("avs-onboard or avs-server did not start (run from the repo root)");
      return;
    }
    const double cpu0 = ProcessCpuSeconds(onboard.pid());
    const auto t0 = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    const double cpu = ProcessCpuSeconds(onboard.pid()) - cpu0;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.counters["onboard_cpu_percent"] = 100.0 * cpu / wall;
    onboard.Signal(SIGINT);
    onboard.Wait(std::chrono::seconds(5));
    server.Signal(SIGTERM);
    server.Wait(std::chrono::seconds(5));
    std::filesystem::remove_all(dir);
  }
}
BENCHMARK(BM_OnboardCpu)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
}  // namespace avs::bench

BENCHMARK_MAIN();
