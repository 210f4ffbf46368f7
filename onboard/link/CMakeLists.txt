avs_cc_library(NAME link
  SRCS robot_link_client.cc
  HDRS robot_link_client.h
  DEPS avs::control avs::protos avs::proto_checks avs::spsc_queue avs::recorder gRPC::grpc++)

# The client against a RobotLink peer the test serves on loopback.
avs_cc_test(NAME robot_link_client_test SRCS robot_link_client_test.cc DEPS avs::link gRPC::grpc++ LABELS integration)
