#include "tests/support/hand_robot.h"

namespace avs::testing {

HandRobot::HandRobot(avs::v1::RobotLink::Stub* stub, const std::string& robot_id) {
  stream = stub->Connect(&context);
  avs::v1::ConnectRequest hello;
  hello.mutable_hello()->set_robot_id(robot_id);
  hello.mutable_hello()->set_heartbeat_period_s(0.1);
  stream->Write(hello);
  got_first = stream->Read(&first);
}

HandRobot::~HandRobot() { context.TryCancel(); }

}  // namespace avs::testing
