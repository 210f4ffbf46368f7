// Robot sessions on the server: one per robot id, outliving its connections.
//
// A robot attaches with its Hello when its RobotLink stream opens and detaches when
// the stream ends; the session (id, counters, last pose) stays so a reconnecting
// robot resumes it. At most one live connection per robot id: a second Hello while
// the first stream is alive gets ALREADY_EXISTS.
//
// Thread-safe: stream handlers, SearchService handlers and the executive call in
// from different threads. Each live connection owns a bounded outbox that its
// stream's writer thread drains; nothing here blocks on the network.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "avs/v1/robot_link.pb.h"
#include "avs/v1/search.pb.h"

namespace avs::offboard::service {

using SteadyTime = std::chrono::steady_clock::time_point;

// Messages waiting to be written to one robot's stream.
class Outbox {
 public:
  explicit Outbox(size_t capacity) : capacity_(capacity) {}
  // Queues a message; false if the outbox is closed or full (the message is dropped).
  bool Push(avs::v1::ConnectResponse message);
  // Waits until a message is queued, the outbox closes, or `deadline` passes.
  std::optional<avs::v1::ConnectResponse> Pop(SteadyTime deadline);
  void Close();
  bool closed() const;

 private:
  const size_t capacity_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<avs::v1::ConnectResponse> queue_;
  bool closed_ = false;
};

// One live RobotLink stream.
struct Connection {
  std::string robot_id;
  uint64_t generation = 0;  // distinguishes successive connections of one robot
  std::shared_ptr<Outbox> outbox;
};

struct SessionOptions {
  size_t outbox_capacity = 1024;
};

struct AttachResult {
  std::shared_ptr<Connection> connection;
  avs::v1::Welcome welcome;  // heartbeat period left for the caller to fill in
};

// Called for every valid telemetry message, on the stream's reader thread.
using TelemetrySink = std::function<void(const std::string& robot_id, const avs::v1::Telemetry&)>;

class SessionRegistry {
 public:
  explicit SessionRegistry(SessionOptions options = {});

  // Opens (or resumes) the session for `hello.robot_id()`. ALREADY_EXISTS while
  // another connection of that id is live.
  absl::StatusOr<AttachResult> Attach(const avs::v1::Hello& hello, const google::protobuf::Timestamp& now);
  // Ends a connection; pending command waits for it fail with UNAVAILABLE.
  void Detach(const Connection& connection);

  // Records a message the robot sent (telemetry, acks, results, heartbeats).
  void OnMessage(const Connection& connection, const avs::v1::ConnectRequest& message,
                 const google::protobuf::Timestamp& now);
  // Counts a message that failed validation.
  void CountRejected(const Connection& connection);

  // Sends `command` (id assigned here) and waits for the robot's ack until
  // `deadline`. NOT_FOUND: no live connection; DEADLINE_EXCEEDED: no ack in time;
  // UNAVAILABLE: the connection closed or its outbox is full.
  absl::StatusOr<avs::v1::CommandAck> SendCommand(const std::string& robot_id, avs::v1::Command command,
                                                  SteadyTime deadline);
  // Queues `command` without waiting; returns its id.
  absl::StatusOr<uint64_t> PostCommand(const std::string& robot_id, avs::v1::Command command);
  // The robot's CommandResult for command `command_id`, waiting for it until
  // `deadline`. Results are kept per robot (the newest kResultsKept) across
  // reconnects, so a result that arrived before the call is returned at once.
  // NOT_FOUND: unknown robot; DEADLINE_EXCEEDED: no result yet.
  absl::StatusOr<avs::v1::CommandResult> WaitResult(const std::string& robot_id, uint64_t command_id,
                                                    SteadyTime deadline);
  static constexpr size_t kResultsKept = 256;
  // Queues any message to a live robot (e.g. map->odom corrections).
  absl::Status Post(const std::string& robot_id, avs::v1::ConnectResponse message);

  std::vector<avs::v1::Robot> ListRobots() const;
  absl::StatusOr<avs::v1::Robot> GetRobot(const std::string& robot_id) const;
  bool IsConnected(const std::string& robot_id) const;
  void SetActiveSearch(const std::string& robot_id, const std::string& search_id);

  void SetTelemetrySink(TelemetrySink sink);

 private:
  struct Session {
    avs::v1::Robot info;
    std::shared_ptr<Connection> live;
    uint64_t next_command_id = 1;
    uint64_t last_sequence = 0;
    // Command id -> ack, once received. Erased by the waiter.
    std::map<uint64_t, std::optional<avs::v1::CommandAck>> pending_acks;
    // Command id -> result, the newest kResultsKept.
    std::map<uint64_t, avs::v1::CommandResult> results;
    // Latest robot clock reading (Hello or Heartbeat) and when it arrived, so
    // commands can be stamped on the robot's clock.
    google::protobuf::Timestamp robot_stamp;
    SteadyTime robot_stamp_at{};
  };
  static void NoteRobotClock(Session& session, const google::protobuf::Timestamp& stamp);
  absl::StatusOr<uint64_t> QueueCommandLocked(Session& session, avs::v1::Command& command, bool track_ack);
  Session* FindLive(const Connection& connection);

  const SessionOptions options_;
  mutable std::mutex mu_;
  std::condition_variable acks_cv_;
  std::map<std::string, Session> sessions_;
  uint64_t next_generation_ = 1;
  uint64_t next_session_ = 1;
  TelemetrySink sink_;
};

}  // namespace avs::offboard::service
