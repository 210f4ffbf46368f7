avs_cc_library(NAME link
  SRCS robot_link_client.cc
  HDRS robot_link_client.h
  DEPS avs::control avs::protos avs::proto_checks avs::spsc_queue avs::recorder gRPC::grpc++)
