avs_cc_library(NAME place_map
  SRCS place_map.cc
  HDRS place_map.h
  DEPS avs::mapping avs::status absl::status absl::statusor absl::strings)

avs_cc_test(NAME place_map_test SRCS place_map_test.cc DEPS avs::place_map avs::mapping avs::sim_world)
