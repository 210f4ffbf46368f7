// Cross-process: the simulated drives run in their own process (avs-sim-drives
// --lockstep) and talk to the onboard drive master over the UDP transport
// (cannelloni on 127.0.0.1, ports chosen at runtime). Both sides run on
// simulated time in lockstep: each cycle the test tells the child how many
// frames the master has sent in total and waits for the frames the child sent
// back, so the outcome does not depend on scheduling or wall-clock margins.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "onboard/drivers/canopen/drive_system.h"
#include "onboard/hal/can/udp_can_bus.h"

extern char** environ;

namespace avs::sim {
namespace {

namespace canopen = ::avs::onboard::drivers::canopen;
using canopen::AxisState;
using canopen::Cia402State;
using std::chrono::milliseconds;
using std::chrono::nanoseconds;

constexpr milliseconds kCycle(10);

constexpr char kConfig[] = R"(# written by sim_drives_process_test
drives:
  heartbeat_period_s: 0.1
  heartbeat_timeout_s: 0.3
  drive_heartbeat_period_s: 0.1
  drive_heartbeat_timeout_s: 0.25
  master_node_id: 127
  axes:
    - {name: left, node_id: 1, encoder_counts_per_rev: 4096, gear_ratio: 24, max_velocity_radps: 12}
    - {name: right, node_id: 2, encoder_counts_per_rev: 4096, gear_ratio: 24, invert: true, max_velocity_radps: 12}
sim_drives: {max_acceleration_radps2: 20, quick_stop_deceleration_radps2: 40}
)";

std::string HelperPath() {
  if (const char* dir = std::getenv("AVS_BIN_DIR")) return std::string(dir) + "/avs-sim-drives";
  return (std::filesystem::read_symlink("/proc/self/exe").parent_path() / "avs-sim-drives").string();
}

// The child process and its stdin/stdout pipes.
class SimDrivesProcess {
 public:
  ~SimDrivesProcess() { Stop(); }

  void Start(const std::string& config, uint16_t remote_port) {
    int in[2], out[2];
    ASSERT_EQ(::pipe2(in, O_CLOEXEC), 0);
    ASSERT_EQ(::pipe2(out, O_CLOEXEC), 0);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, in[0], STDIN_FILENO);
    posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
    const std::string path = HelperPath();
    const std::string port = std::to_string(remote_port);
    const char* argv[] = {path.c_str(), "--config",   config.c_str(), "--remote-port",
                          port.c_str(), "--lockstep", nullptr};
    const int err = posix_spawn(&pid_, path.c_str(), &actions, nullptr, const_cast<char* const*>(argv), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(in[0]);
    ::close(out[1]);
    to_child_ = in[1];
    from_child_ = out[0];
    ASSERT_EQ(err, 0) << "cannot start " << path << ": " << std::strerror(err);
  }

  // Sends one command line and returns the reply line ("" on failure).
  std::string Command(const std::string& line) {
    const std::string msg = line + "\n";
    if (::write(to_child_, msg.data(), msg.size()) != static_cast<ssize_t>(msg.size())) return "";
    return ReadLine();
  }

  // One line of output; waits at most 10 s (a generous failure guard, not a timing margin).
  std::string ReadLine() {
    for (;;) {
      if (const size_t nl = buffer_.find('\n'); nl != std::string::npos) {
        std::string line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        return line;
      }
      pollfd p{from_child_, POLLIN, 0};
      if (::poll(&p, 1, 10000) <= 0) return "";
      char buf[256];
      const ssize_t n = ::read(from_child_, buf, sizeof(buf));
      if (n <= 0) return "";
      buffer_.append(buf, static_cast<size_t>(n));
    }
  }

  void Kill() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
  }

  // Closes stdin (the child exits on end of input) and reaps it.
  int Stop() {
    if (to_child_ >= 0) ::close(to_child_), to_child_ = -1;
    int status = -1;
    if (pid_ > 0) {
      for (int i = 0; i < 500 && ::waitpid(pid_, &status, WNOHANG) == 0; ++i) ::usleep(10000);
      if (::waitpid(pid_, &status, WNOHANG) == 0) Kill();
      pid_ = -1;
    }
    if (from_child_ >= 0) ::close(from_child_), from_child_ = -1;
    return status;
  }

 private:
  pid_t pid_ = -1;
  int to_child_ = -1;
  int from_child_ = -1;
  std::string buffer_;
};

class SimDrivesProcessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ::signal(SIGPIPE, SIG_IGN);
    config_path_ = ::testing::TempDir() + "sim_drives_process_test_" + std::to_string(::getpid()) + ".yaml";
    std::ofstream(config_path_) << kConfig;
    auto doc = common::ParseConfigString(kConfig, "test.yaml");
    ASSERT_TRUE(doc.ok());
    common::ConfigReader root(*doc);
    root.Section("drives", true, [&](common::ConfigReader& r) { ASSERT_TRUE(ParseDrivesConfig(r, &config_).ok()); });
    root.Has("sim_drives");
    ASSERT_TRUE(root.Finish().ok());

    // The master's port must be known before the child starts; the child's
    // own port is chosen by the kernel and reported on its "ready" line.
    uint16_t master_port = 0;
    {
      onboard::hal::UdpCanOptions probe_options;
      probe_options.remote_port = 9;
      onboard::hal::UdpCanBus probe(probe_options);
      ASSERT_TRUE(probe.Configure().ok());
      master_port = probe.local_port();
    }
    child_.Start(config_path_, master_port);
    const std::string ready = child_.ReadLine();
    ASSERT_THAT(ready, ::testing::StartsWith("ready ")) << "helper did not start: '" << ready << "'";
    onboard::hal::UdpCanOptions o;
    o.name = "master";
    o.local_port = master_port;
    o.remote_port = static_cast<uint16_t>(std::stoi(ready.substr(6)));
    bus_ = std::make_unique<onboard::hal::UdpCanBus>(o);
    ASSERT_TRUE(bus_->Configure().ok());
    ASSERT_TRUE(bus_->Activate().ok());
    master_ = std::make_unique<canopen::DriveSystem>(config_, bus_.get());
    ASSERT_TRUE(master_->Configure().ok());
    ASSERT_TRUE(master_->Activate(now_).ok());
  }

  void TearDown() override {
    if (!killed_) {
      EXPECT_EQ(child_.Stop(), 0) << "helper exit status";
    }
    std::filesystem::remove(config_path_);
  }

  // One lockstep cycle at now + 10 ms: the master reads everything the child
  // has sent, writes (unless silent), and the child steps.
  void Cycle(bool master_writes = true, bool child_steps = true) {
    now_ += kCycle;
    master_->Read(now_);
    while (child_steps && bus_->counters().rx_frames < child_sent_) {
      ASSERT_TRUE(bus_->WaitReadable(milliseconds(10000))) << "frames from the child did not arrive";
      master_->Read(now_);
    }
    if (master_writes) master_->Write(now_, kCycle);
    if (!child_steps) return;
    const std::string reply = child_.Command("step " + std::to_string(nanoseconds(kCycle).count()) + " " +
                                             std::to_string(bus_->counters().tx_frames));
    ASSERT_THAT(reply, ::testing::StartsWith("ok ")) << reply;
    child_sent_ = std::stoull(reply.substr(3));
  }
  void BringUp() {
    ASSERT_TRUE(master_->Enable());
    for (int i = 0; i < 100 && !master_->status().all_enabled; ++i) ASSERT_NO_FATAL_FAILURE(Cycle());
    ASSERT_TRUE(master_->status().all_enabled) << ToString(master_->axis_status(0).state);
  }

  std::string config_path_;
  canopen::DrivesConfig config_;
  SimDrivesProcess child_;
  bool killed_ = false;
  std::unique_ptr<onboard::hal::UdpCanBus> bus_;
  std::unique_ptr<canopen::DriveSystem> master_;
  nanoseconds now_{0};
  uint64_t child_sent_ = 0;
};

TEST_F(SimDrivesProcessTest, BringUpAndVelocityOverUdp) {
  BringUp();
  const double w[] = {1.0, 1.0};
  ASSERT_TRUE(master_->SetWheelVelocities(w));
  for (int i = 0; i < 30; ++i) ASSERT_NO_FATAL_FAILURE(Cycle());
  const double one_count = 2 * 3.141592653589793 / (4096 * 24.0);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(master_->axis_status(i).velocity_radps, 1.0, one_count) << "axis " << i;
    EXPECT_GT(master_->axis_status(i).position_rad, 0.1);
    EXPECT_EQ(master_->axis_status(i).drive_state, Cia402State::kOperationEnabled);
  }
  EXPECT_EQ(bus_->stats().sequence_gaps, 0u);
  EXPECT_EQ(bus_->counters().errors, 0u);
}

TEST_F(SimDrivesProcessTest, SilentMasterMakesTheDrivesQuickStopWithinTheirTimeout) {
  BringUp();
  const double w[] = {1.0, 1.0};
  master_->SetWheelVelocities(w);
  for (int i = 0; i < 20; ++i) ASSERT_NO_FATAL_FAILURE(Cycle());
  for (int i = 0; i < 20 && master_->status().last_heartbeat_sent != now_; ++i) ASSERT_NO_FATAL_FAILURE(Cycle());
  const nanoseconds last_heartbeat = master_->status().last_heartbeat_sent;
  ASSERT_EQ(last_heartbeat, now_);

  // The master keeps listening but sends nothing, as if its control loop hung.
  nanoseconds seen_at{-1};
  for (int i = 0; i < 100 && seen_at.count() < 0; ++i) {
    ASSERT_NO_FATAL_FAILURE(Cycle(/*master_writes=*/false));
    if (master_->axis_status(0).last_emcy.error_code == canopen::kEmcyHeartbeat) seen_at = now_;
  }
  ASSERT_GE(seen_at.count(), 0) << "no heartbeat EMCY from the drives";
  const nanoseconds timeout = canopen::SecondsToDuration(config_.drive_heartbeat_timeout_s);
  // Detected by the drive one step after the timeout, read by the master one cycle later.
  EXPECT_GT(seen_at - last_heartbeat, timeout);
  EXPECT_LE(seen_at - last_heartbeat, timeout + 2 * kCycle);
  EXPECT_EQ(master_->axis_status(1).last_emcy.error_code, canopen::kEmcyHeartbeat);
  for (int i = 0; i < 10; ++i) ASSERT_NO_FATAL_FAILURE(Cycle(false));
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(master_->axis_status(i).velocity_counts_per_s, 0) << "drive " << i << " at rest";
    EXPECT_EQ(master_->axis_status(i).drive_state, Cia402State::kSwitchOnDisabled);
  }
}

TEST_F(SimDrivesProcessTest, DeadDriveProcessIsReportedAsHeartbeatLoss) {
  BringUp();
  child_.Kill();
  killed_ = true;
  const nanoseconds killed_at = now_;
  bool lost = false;
  for (int i = 0; i < 100 && !lost; ++i) {
    ASSERT_NO_FATAL_FAILURE(Cycle(/*master_writes=*/true, /*child_steps=*/false));
    lost = (master_->axis_status(0).faults & canopen::kAxisFaultHeartbeatLost) != 0 &&
           (master_->axis_status(1).faults & canopen::kAxisFaultHeartbeatLost) != 0;
  }
  ASSERT_TRUE(lost);
  // Last drive heartbeat at most one drive period before the kill.
  EXPECT_LE(now_ - killed_at,
            canopen::SecondsToDuration(config_.heartbeat_timeout_s + config_.drive_heartbeat_period_s) + kCycle);
  EXPECT_TRUE(master_->status().stop_latched);
  EXPECT_EQ(master_->axis_status(0).state, AxisState::kFault);
  EXPECT_EQ(master_->axis_status(0).controlword, 0x0002) << "quick stop commanded";
}

}  // namespace
}  // namespace avs::sim
