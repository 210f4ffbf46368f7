avs_cc_binary(NAME avsctl SRCS avsctl_main.cc DEPS avs::protos avs::grpc_client_protos avs::flags_parser avs::place_map_svg avs::service absl::strings absl::str_format gRPC::grpc++)
