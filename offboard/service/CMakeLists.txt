avs_cc_library(NAME service
  SRCS auth.cc robot_link_service.cc search_registry.cc search_service.cc session_registry.cc
    telemetry_dispatcher.cc
  HDRS auth.h robot_link_service.h search_registry.h search_service.h session_registry.h
    telemetry_dispatcher.h
  DEPS avs::protos avs::proto_checks absl::status absl::statusor absl::strings gRPC::grpc++)

avs_cc_test(NAME session_registry_test SRCS session_registry_test.cc DEPS avs::service)
avs_cc_test(NAME search_registry_test SRCS search_registry_test.cc DEPS avs::service)
avs_cc_test(NAME telemetry_dispatcher_test SRCS telemetry_dispatcher_test.cc DEPS avs::service)
avs_cc_test(NAME robot_link_service_test SRCS robot_link_service_test.cc DEPS avs::service)
