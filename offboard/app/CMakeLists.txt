avs_cc_library(NAME server_config
  SRCS server_config.cc
  HDRS server_config.h
  DEPS avs::config avs::status absl::strings)

avs_cc_library(NAME server
  SRCS map_store.cc search_runner.cc server.cc
  HDRS map_store.h search_runner.h server.h
  DEPS avs::server_config avs::service avs::executive avs::world_model avs::place_properties avs::knowledge gRPC::grpc++ gRPC::grpc++_reflection)

avs_cc_binary(NAME avs-server SRCS server_main.cc DEPS avs::server avs::knowledge avs::flags_parser)

avs_cc_test(NAME server_config_test SRCS server_config_test.cc DEPS avs::server_config)
avs_cc_test(NAME server_map_store_test SRCS map_store_test.cc DEPS avs::server avs::world_model)
