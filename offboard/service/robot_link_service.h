// avs.v1.RobotLink: the server end of each robot's bidirectional stream
// (protocol in protos/avs/v1/robot_link.proto).
//
// Per stream: read the Hello, attach the session, answer with a Welcome, then a
// writer thread drains the connection's outbox and sends heartbeats while the
// handler thread reads and validates robot messages. Robot silence beyond the
// heartbeat timeout cancels the stream; the session survives for a reconnect.
#pragma once

#include <atomic>
#include <cstdint>

#include "avs/v1/robot_link.grpc.pb.h"
#include "offboard/service/session_registry.h"

namespace avs::offboard::service {

struct RobotLinkOptions {
  double heartbeat_period_s = 0.1;
  double heartbeat_timeout_s = 1.0;
};

class RobotLinkService final : public avs::v1::RobotLink::Service {
 public:
  RobotLinkService(SessionRegistry* sessions, RobotLinkOptions options);

  grpc::Status Connect(grpc::ServerContext* context,
                       grpc::ServerReaderWriter<avs::v1::ConnectResponse, avs::v1::ConnectRequest>* stream) override;

  // Messages rejected as malformed, over all streams.
  uint64_t rejected_messages() const { return rejected_.load(); }

 private:
  SessionRegistry* const sessions_;
  const RobotLinkOptions options_;
  std::atomic<uint64_t> rejected_{0};
};

// Current server wall time as a protobuf Timestamp.
google::protobuf::Timestamp NowTimestamp();

}  // namespace avs::offboard::service
