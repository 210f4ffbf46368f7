#include "offboard/service/session_registry.h"

#include <utility>

#include "absl/strings/str_cat.h"

namespace avs::offboard::service {

bool Outbox::Push(avs::v1::ConnectResponse message) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (closed_ || queue_.size() >= capacity_) return false;
    queue_.push_back(std::move(message));
  }
  cv_.notify_one();
  return true;
}

std::optional<avs::v1::ConnectResponse> Outbox::Pop(SteadyTime deadline) {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait_until(lock, deadline, [&] { return closed_ || !queue_.empty(); });
  if (queue_.empty()) return std::nullopt;
  avs::v1::ConnectResponse message = std::move(queue_.front());
  queue_.pop_front();
  return message;
}

void Outbox::Close() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    closed_ = true;
  }
  cv_.notify_all();
}

bool Outbox::closed() const {
  std::lock_guard<std::mutex> lock(mu_);
  return closed_;
}

SessionRegistry::SessionRegistry(SessionOptions options) : options_(options) {}

void SessionRegistry::NoteRobotClock(Session& session, const google::protobuf::Timestamp& stamp) {
  session.robot_stamp = stamp;
  session.robot_stamp_at = std::chrono::steady_clock::now();
}

absl::StatusOr<AttachResult> SessionRegistry::Attach(const avs::v1::Hello& hello,
                                                     const google::protobuf::Timestamp& now) {
  std::lock_guard<std::mutex> lock(mu_);
  auto [it, created] = sessions_.try_emplace(hello.robot_id());
  Session& session = it->second;
  if (session.live != nullptr) {
    return absl::AlreadyExistsError(
        absl::StrCat("robot '", hello.robot_id(), "' already has a live session on this server"));
  }
  if (created) {
    session.info.set_robot_id(hello.robot_id());
    session.info.set_session_id(absl::StrCat("session-", next_session_++, "-", hello.robot_id()));
  }
  auto connection = std::make_shared<Connection>();
  connection->robot_id = hello.robot_id();
  connection->generation = next_generation_++;
  connection->outbox = std::make_shared<Outbox>(options_.outbox_capacity);
  session.live = connection;
  session.info.set_connected(true);
  *session.info.mutable_hello() = hello;
  *session.info.mutable_last_seen() = now;
  session.info.set_connections(session.info.connections() + 1);
  NoteRobotClock(session, hello.stamp());

  AttachResult result;
  result.connection = connection;
  result.welcome.set_session_id(session.info.session_id());
  result.welcome.set_resumed(!created);
  result.welcome.set_last_sequence(session.last_sequence);
  return result;
}

SessionRegistry::Session* SessionRegistry::FindLive(const Connection& connection) {
  auto it = sessions_.find(connection.robot_id);
  if (it == sessions_.end() || it->second.live == nullptr ||
      it->second.live->generation != connection.generation) {
    return nullptr;
  }
  return &it->second;
}

void SessionRegistry::Detach(const Connection& connection) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    Session* session = FindLive(connection);
    if (session == nullptr) return;
    session->live->outbox->Close();
    session->live = nullptr;
    session->info.set_connected(false);
  }
  acks_cv_.notify_all();
}

void SessionRegistry::OnMessage(const Connection& connection, const avs::v1::ConnectRequest& message,
                                const google::protobuf::Timestamp& now) {
  TelemetrySink sink;
  {
    std::lock_guard<std::mutex> lock(mu_);
    Session* session = FindLive(connection);
    if (session == nullptr) return;
    *session->info.mutable_last_seen() = now;
    switch (message.message_case()) {
      case avs::v1::ConnectRequest::kTelemetry: {
        const avs::v1::Telemetry& t = message.telemetry();
        if (t.sequence() != 0 && t.sequence() <= session->last_sequence) {
          // A resend of something already stored (after a reconnect): ignore.
          return;
        }
        session->last_sequence = std::max(session->last_sequence, t.sequence());
        session->info.set_last_sequence(session->last_sequence);
        session->info.set_telemetry_received(session->info.telemetry_received() + 1);
        if (t.has_odometry()) *session->info.mutable_pose_odom() = t.odometry().pose();
        sink = sink_;
        break;
      }
      case avs::v1::ConnectRequest::kHeartbeat:
        NoteRobotClock(*session, message.heartbeat().stamp());
        return;
      case avs::v1::ConnectRequest::kCommandAck: {
        auto it = session->pending_acks.find(message.command_ack().command_id());
        if (it != session->pending_acks.end()) {
          it->second = message.command_ack();
          acks_cv_.notify_all();
        }
        return;
      }
      case avs::v1::ConnectRequest::kCommandResult: {
        session->results[message.command_result().command_id()] = message.command_result();
        while (session->results.size() > kResultsKept) session->results.erase(session->results.begin());
        acks_cv_.notify_all();
        return;
      }
      default:
        return;
    }
  }
  if (sink) sink(connection.robot_id, message.telemetry());
}

void SessionRegistry::CountRejected(const Connection& connection) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = sessions_.find(connection.robot_id);
  if (it != sessions_.end()) {
    it->second.info.set_rejected_messages(it->second.info.rejected_messages() + 1);
  }
}

absl::StatusOr<uint64_t> SessionRegistry::QueueCommandLocked(Session& session, avs::v1::Command& command,
                                                             bool track_ack) {
  if (session.live == nullptr) {
    return absl::NotFoundError(absl::StrCat("robot '", session.info.robot_id(), "' is not connected"));
  }
  const uint64_t id = session.next_command_id++;
  command.set_id(id);
  // Stamp on the robot's clock: its last reading plus the time since it arrived.
  const int64_t elapsed_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                 std::chrono::steady_clock::now() - session.robot_stamp_at)
                                 .count();
  const int64_t stamp_ns =
      session.robot_stamp.seconds() * 1000000000LL + session.robot_stamp.nanos() + elapsed_ns;
  command.mutable_header()->mutable_stamp()->set_seconds(stamp_ns / 1000000000LL);
  command.mutable_header()->mutable_stamp()->set_nanos(static_cast<int32_t>(stamp_ns % 1000000000LL));
  avs::v1::ConnectResponse message;
  *message.mutable_command() = command;
  if (track_ack) session.pending_acks[id] = std::nullopt;
  if (!session.live->outbox->Push(std::move(message))) {
    session.pending_acks.erase(id);
    return absl::UnavailableError(
        absl::StrCat("robot '", session.info.robot_id(), "': link closed or its send queue is full"));
  }
  return id;
}

absl::StatusOr<avs::v1::CommandAck> SessionRegistry::SendCommand(const std::string& robot_id,
                                                                 avs::v1::Command command,
                                                                 SteadyTime deadline) {
  std::unique_lock<std::mutex> lock(mu_);
  auto it = sessions_.find(robot_id);
  if (it == sessions_.end()) return absl::NotFoundError(absl::StrCat("unknown robot '", robot_id, "'"));
  absl::StatusOr<uint64_t> id = QueueCommandLocked(it->second, command, /*track_ack=*/true);
  if (!id.ok()) return id.status();
  const uint64_t generation = it->second.live->generation;
  // `sessions_` never erases entries, so `it` stays valid across waits.
  Session& session = it->second;
  bool acked = acks_cv_.wait_until(lock, deadline, [&] {
    return session.pending_acks[*id].has_value() || session.live == nullptr ||
           session.live->generation != generation;
  });
  std::optional<avs::v1::CommandAck> ack = std::move(session.pending_acks[*id]);
  session.pending_acks.erase(*id);
  if (ack.has_value()) return *ack;
  if (!acked) {
    return absl::DeadlineExceededError(
        absl::StrCat("robot '", robot_id, "' did not acknowledge command ", *id, " in time"));
  }
  return absl::UnavailableError(absl::StrCat("robot '", robot_id, "' disconnected before acknowledging"));
}

absl::StatusOr<avs::v1::CommandResult> SessionRegistry::WaitResult(const std::string& robot_id,
                                                                    uint64_t command_id, SteadyTime deadline) {
  std::unique_lock<std::mutex> lock(mu_);
  auto it = sessions_.find(robot_id);
  if (it == sessions_.end()) return absl::NotFoundError(absl::StrCat("unknown robot '", robot_id, "'"));
  Session& session = it->second;  // entries are never erased
  if (!acks_cv_.wait_until(lock, deadline, [&] { return session.results.count(command_id) > 0; })) {
    return absl::DeadlineExceededError(
        absl::StrCat("robot '", robot_id, "' has not finished command ", command_id, " yet"));
  }
  return session.results.at(command_id);
}

absl::StatusOr<uint64_t> SessionRegistry::PostCommand(const std::string& robot_id, avs::v1::Command command) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = sessions_.find(robot_id);
  if (it == sessions_.end()) return absl::NotFoundError(absl::StrCat("unknown robot '", robot_id, "'"));
  return QueueCommandLocked(it->second, command, /*track_ack=*/false);
}

absl::Status SessionRegistry::Post(const std::string& robot_id, avs::v1::ConnectResponse message) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = sessions_.find(robot_id);
  if (it == sessions_.end() || it->second.live == nullptr) {
    return absl::NotFoundError(absl::StrCat("robot '", robot_id, "' is not connected"));
  }
  if (!it->second.live->outbox->Push(std::move(message))) {
    return absl::UnavailableError(absl::StrCat("robot '", robot_id, "': send queue full"));
  }
  return absl::OkStatus();
}

std::vector<avs::v1::Robot> SessionRegistry::ListRobots() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<avs::v1::Robot> robots;
  for (const auto& [id, session] : sessions_) robots.push_back(session.info);
  return robots;
}

absl::StatusOr<avs::v1::Robot> SessionRegistry::GetRobot(const std::string& robot_id) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = sessions_.find(robot_id);
  if (it == sessions_.end()) return absl::NotFoundError(absl::StrCat("unknown robot '", robot_id, "'"));
  return it->second.info;
}

bool SessionRegistry::IsConnected(const std::string& robot_id) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = sessions_.find(robot_id);
  return it != sessions_.end() && it->second.live != nullptr;
}

void SessionRegistry::SetActiveSearch(const std::string& robot_id, const std::string& search_id) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = sessions_.find(robot_id);
  if (it != sessions_.end()) it->second.info.set_active_search_id(search_id);
}

void SessionRegistry::SetTelemetrySink(TelemetrySink sink) {
  std::lock_guard<std::mutex> lock(mu_);
  sink_ = std::move(sink);
}

}  // namespace avs::offboard::service
