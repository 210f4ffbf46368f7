#include "offboard/service/robot_link_service.h"

#include <chrono>
#include <cmath>
#include <thread>

#include "absl/strings/str_cat.h"
#include "onboard/common/proto_checks.h"

namespace avs::offboard::service {
namespace {

using Clock = std::chrono::steady_clock;

std::chrono::nanoseconds Seconds(double s) {
  return std::chrono::nanoseconds(static_cast<int64_t>(s * 1e9));
}

bool ValidRobotId(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  for (char c : id) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
  }
  return true;
}

}  // namespace

google::protobuf::Timestamp NowTimestamp() {
  auto now = std::chrono::system_clock::now().time_since_epoch();
  google::protobuf::Timestamp t;
  t.set_seconds(std::chrono::duration_cast<std::chrono::seconds>(now).count());
  t.set_nanos(static_cast<int32_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(now).count() % 1000000000));
  return t;
}

RobotLinkService::RobotLinkService(SessionRegistry* sessions, RobotLinkOptions options)
    : sessions_(sessions), options_(options) {}

grpc::Status RobotLinkService::Connect(
    grpc::ServerContext* context,
    grpc::ServerReaderWriter<avs::v1::ConnectResponse, avs::v1::ConnectRequest>* stream) {
  avs::v1::ConnectRequest first;
  if (!stream->Read(&first)) {
    return grpc::Status(grpc::StatusCode::CANCELLED, "stream closed before the Hello");
  }
  if (!first.has_hello()) {
    rejected_++;
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "the first message on RobotLink.Connect must be a Hello");
  }
  const avs::v1::Hello& hello = first.hello();
  if (!ValidRobotId(hello.robot_id())) {
    rejected_++;
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "Hello.robot_id must be 1-64 characters of [A-Za-z0-9_.-]");
  }
  if (!common::AllFinite(hello) || hello.heartbeat_period_s() < 0 || hello.heartbeat_period_s() > 10) {
    rejected_++;
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "Hello.heartbeat_period_s must be in [0, 10] seconds");
  }
  absl::StatusOr<AttachResult> attached = sessions_->Attach(hello, NowTimestamp());
  if (!attached.ok()) {
    return grpc::Status(static_cast<grpc::StatusCode>(attached.status().code()),
                        std::string(attached.status().message()));
  }
  std::shared_ptr<Connection> connection = attached->connection;
  avs::v1::ConnectResponse welcome;
  *welcome.mutable_welcome() = attached->welcome;
  welcome.mutable_welcome()->set_heartbeat_period_s(options_.heartbeat_period_s);
  if (!stream->Write(welcome)) {
    sessions_->Detach(*connection);
    return grpc::Status(grpc::StatusCode::UNAVAILABLE, "could not send the Welcome");
  }

  std::atomic<int64_t> last_rx_ns{Clock::now().time_since_epoch().count()};
  std::atomic<bool> timed_out{false};
  std::thread writer([&] {
    uint64_t sent = 1;
    const auto period = Seconds(options_.heartbeat_period_s);
    const auto timeout = Seconds(options_.heartbeat_timeout_s);
    auto next_heartbeat = Clock::now() + period;
    while (!connection->outbox->closed()) {
      std::optional<avs::v1::ConnectResponse> message = connection->outbox->Pop(next_heartbeat);
      const auto now = Clock::now();
      if (now - Clock::time_point(Clock::duration(last_rx_ns.load())) > timeout) {
        timed_out = true;
        context->TryCancel();
        break;
      }
      if (!message && now >= next_heartbeat) {
        message.emplace();
        *message->mutable_heartbeat()->mutable_stamp() = NowTimestamp();
        message->mutable_heartbeat()->set_sent(sent);
        next_heartbeat = now + period;
      }
      if (message) {
        if (!stream->Write(*message)) break;
        ++sent;
      }
    }
  });

  avs::v1::ConnectRequest message;
  while (stream->Read(&message)) {
    last_rx_ns = Clock::now().time_since_epoch().count();
    std::string bad_field;
    if (message.message_case() == avs::v1::ConnectRequest::MESSAGE_NOT_SET || message.has_hello() ||
        !common::AllFinite(message, &bad_field)) {
      rejected_++;
      sessions_->CountRejected(*connection);
      continue;
    }
    sessions_->OnMessage(*connection, message, NowTimestamp());
  }
  connection->outbox->Close();
  writer.join();
  sessions_->Detach(*connection);
  if (timed_out) {
    return grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                        absl::StrCat("robot '", hello.robot_id(), "' silent for more than ",
                                     options_.heartbeat_timeout_s, " s"));
  }
  return context->IsCancelled() ? grpc::Status::CANCELLED : grpc::Status::OK;
}

}  // namespace avs::offboard::service
