avs_cc_library(NAME world_model
  SRCS world_model.cc
  HDRS world_model.h
  DEPS avs::mapping avs::place_map avs::semantics avs::knowledge avs::protos avs::proto_checks avs::status
       absl::strings)

avs_cc_library(NAME place_map_svg
  SRCS place_map_svg.cc
  HDRS place_map_svg.h
  DEPS avs::protos absl::strings absl::str_format)

avs_cc_test(NAME world_model_test SRCS world_model_test.cc
  DEPS avs::world_model avs::sim_engine avs::sim_world avs::robot_config avs::sim_hardware)
avs_cc_test(NAME place_map_svg_test SRCS place_map_svg_test.cc DEPS avs::place_map_svg)
