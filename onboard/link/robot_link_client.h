// The robot's end of avs.v1.RobotLink (protocol in protos/avs/v1/robot_link.proto).
//
// Runs on its own threads and never blocks the control loop: commands reach the
// loop through an SPSC queue, results and status samples come back through two
// more, and link liveness is one atomic the loop's watchdog reads. When the server
// goes away the client reconnects with capped exponential backoff (with jitter),
// says Hello again and carries on; the loop meanwhile holds the robot still.
//
// Commands are validated here, off the RT thread: non-finite values, id 0, a
// reused id, a stale stamp or an unsupported action are acknowledged as rejected
// and counted; valid ones are converted from the map to the odom frame with the
// latest map->odom (or the one the command carries) and handed to the loop.
// ProcessView needs the detector capability (else REJECTED_UNSUPPORTED, as for
// labels the detector has no model of); a missing pose or pan/tilt angles beyond
// the unit's limits are REJECTED_INVALID; no labels means every label the
// detector knows. Its CommandResult carries the view's detections (ViewResults).
//
// A command the loop ends other than SUCCEEDED or PREEMPTED carries its reason
// (which watchdog or check, with figures) in CommandResult.message; the client
// logs it once to stderr when the loop reports it, connected or not.
//
// Time: message stamps are on the robot clock of the LoopClock (SetClock), so
// in simulation they are simulated time; the link's own timing (heartbeats,
// server silence, reconnect backoff, command age) is wall-clock seconds.
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "avs/v1/robot_link.grpc.pb.h"
#include "onboard/common/spsc_queue.h"
#include "onboard/control/control_loop.h"
#include "onboard/control/control_types.h"
#include "onboard/control/loop_clock.h"
#include "onboard/link/view_results.h"
#include "onboard/recorder/recorder.h"

namespace avs::onboard::link {

struct LinkConfig {
  std::string server_address = "127.0.0.1:50051";
  double heartbeat_period_s = 0.1;
  // Server silence after which the stream is dropped and re-established.
  double server_timeout_s = 1.0;
  double reconnect_initial_s = 0.1;
  double reconnect_max_s = 2.0;
  // Commands stamped further than this from the robot clock are stale (wall
  // seconds: under a time scale X the robot clock may be X times as far off).
  double command_max_age_s = 1.0;
  int64_t max_message_bytes = 16 * 1024 * 1024;
  // Telemetry messages buffered while disconnected or slow (oldest dropped beyond).
  size_t telemetry_buffer = 4096;
  // Odometry and safety telemetry rate, Hz (≤ the loop's status rate).
  double telemetry_rate_hz = 20;
};

struct LinkStats {
  std::atomic<uint64_t> connects{0};
  std::atomic<uint64_t> telemetry_sent{0};
  std::atomic<uint64_t> telemetry_dropped{0};
  std::atomic<uint64_t> commands_accepted{0};
  std::atomic<uint64_t> commands_rejected{0};
  std::atomic<uint64_t> commands_stale{0};
  std::atomic<uint64_t> server_messages_rejected{0};
};

// A map-frame pose in odom, given the pose of odom in map (how commands planned
// in the map frame become the loop's odom-frame goals).
control::Pose2 MapToOdom(const control::Pose2& odom_in_map, double x, double y, double yaw);
// The loop's command outcome as the protocol's.
avs::v1::CommandOutcome ToProto(control::CommandOutcome outcome);
// A finished command as the protocol's CommandResult: id, outcome, final pose
// and, when the loop said why it ended (BLOCKED, ABORTED_SAFETY, TIMED_OUT,
// FAILED), control::DescribeStop's words in `message`. Header stamp and
// detections are the caller's. Not RT-safe.
void CommandDoneToProto(const control::CommandDone& done, avs::v1::CommandResult* result);

// Actions this robot can execute; others are acknowledged UNSUPPORTED.
struct LinkCapabilities {
  bool base = true;  // Stop and FollowPath (false: a replayed robot cannot move)
  bool pan_tilt = false;  // SetPanTilt, within the limits below
  // ProcessView (needs base and pan_tilt too): the labels the detector has
  // models for, at most control::LabelSet::kMax; ControlCommand::labels index it.
  bool detector = false;
  std::vector<std::string> detector_labels;
  // Pan-tilt limits, radians (pan positive left, tilt positive up).
  double pan_min_rad = 0, pan_max_rad = 0;
  double tilt_min_rad = 0, tilt_max_rad = 0;
};

class RobotLinkClient {
 public:
  // `hello` is sent on every (re)connection, with a fresh stamp.
  RobotLinkClient(LinkConfig config, avs::v1::Hello hello, LinkCapabilities capabilities,
                  control::LinkHealth* health, common::SpscQueue<control::ControlCommand>* to_loop,
                  common::SpscQueue<control::CommandDone>* from_loop,
                  common::SpscQueue<control::StatusSample>* status);
  ~RobotLinkClient();

  void Start();
  void Stop();

  // Queues a telemetry message from any thread (not the RT loop). Its sequence
  // number is assigned here.
  void Publish(avs::v1::Telemetry telemetry);

  // Everything published, received and acknowledged also goes to `recorder`
  // (may be null). Call before Start(); the recorder must outlive the client.
  void SetRecorder(recorder::Recorder* recorder) { recorder_ = recorder; }
  // Where the perception leaves each processed view's detections (may be null:
  // results carry none). Call before Start(); must outlive the client.
  void SetViewResults(ViewResults* results) { view_results_ = results; }
  // The loop's clock (default: time scale 1). Call before Start(); must outlive
  // the client.
  void SetClock(const control::LoopClock* clock) { clock_ = clock != nullptr ? clock : &default_clock_; }

  bool connected() const { return connected_.load(); }
  const LinkStats& stats() const { return stats_; }
  std::string session_id() const;

 private:
  void Run();
  // One connection; returns when it ends.
  void Session(avs::v1::RobotLink::Stub* stub);
  void HandleServerMessage(const avs::v1::ConnectResponse& message, std::deque<avs::v1::ConnectRequest>* out);
  avs::v1::AckStatus Validate(const avs::v1::Command& command, control::ControlCommand* converted);
  avs::v1::AckStatus ConvertProcessView(const avs::v1::ProcessView& view, control::ControlCommand* converted) const;
  bool PanTiltWithinLimits(double pan_rad, double tilt_rad) const;
  // Status samples into telemetry; finished commands into unsent_results_,
  // logging each one the loop stopped (connected or not).
  void DrainLoop();
  // Writes up to kTelemetryPerWrite buffered telemetry messages; false if the stream
  // broke (the unwritten ones are back in the buffer, in order).
  bool WriteTelemetryBatch(grpc::ClientReaderWriter<avs::v1::ConnectRequest, avs::v1::ConnectResponse>* stream,
                           uint64_t* sent);
  static constexpr size_t kTelemetryPerWrite = 64;
  google::protobuf::Timestamp RobotStamp(double loop_s) const;
  void Record(std::string_view topic, const google::protobuf::Message& message);

  const LinkConfig config_;
  const avs::v1::Hello hello_;
  const LinkCapabilities capabilities_;
  control::LinkHealth* const health_;
  common::SpscQueue<control::ControlCommand>* const to_loop_;
  common::SpscQueue<control::CommandDone>* const from_loop_;
  common::SpscQueue<control::StatusSample>* const status_;

  control::LoopClock default_clock_;
  const control::LoopClock* clock_ = &default_clock_;
  recorder::Recorder* recorder_ = nullptr;
  ViewResults* view_results_ = nullptr;
  // When the server was last heard from, wall (monotonic) seconds.
  std::atomic<double> last_server_wall_s_{-1e9};
  LinkStats stats_;
  std::atomic<bool> running_{false};
  std::atomic<bool> connected_{false};
  std::thread thread_;

  mutable std::mutex mu_;  // guards the fields below
  std::deque<avs::v1::Telemetry> telemetry_;
  uint64_t next_sequence_ = 1;
  std::string session_id_;

  // Link thread only.
  std::set<uint64_t> seen_command_ids_;
  // Command results not yet written, oldest first; kept across reconnects so the
  // server learns how every accepted command ended.
  std::deque<avs::v1::ConnectRequest> unsent_results_;
  control::Pose2 map_to_odom_{};  // pose of odom in map
  double last_telemetry_s_ = -1e9;
  double last_safety_s_ = -1e9;
};

}  // namespace avs::onboard::link
