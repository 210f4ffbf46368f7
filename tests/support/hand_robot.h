// Test support: a robot connection made by hand on RobotLink.Connect — a Hello,
// then the server's first answer — for tests that speak the protocol directly.
#pragma once

#include <memory>
#include <string>

#include "avs/v1/robot_link.grpc.pb.h"

namespace avs::testing {

struct HandRobot {
  HandRobot(avs::v1::RobotLink::Stub* stub, const std::string& robot_id);
  ~HandRobot();  // cancels the stream
  HandRobot(const HandRobot&) = delete;
  HandRobot& operator=(const HandRobot&) = delete;

  // The server answered the Hello with a Welcome.
  bool welcomed() const { return got_first && first.has_welcome(); }

  grpc::ClientContext context;
  std::unique_ptr<grpc::ClientReaderWriter<avs::v1::ConnectRequest, avs::v1::ConnectResponse>> stream;
  avs::v1::ConnectResponse first;  // the server's first message
  bool got_first = false;
};

}  // namespace avs::testing
