avs_cc_library(NAME executive
  SRCS executive.cc search_world.cc
  HDRS executive.h search_world.h
  DEPS avs::planner avs::views avs::mapping avs::knowledge avs::protos absl::status absl::statusor absl::strings
       absl::str_format)

avs_cc_test(NAME search_world_test SRCS search_world_test.cc DEPS avs::executive)
avs_cc_test(NAME executive_test SRCS executive_test.cc DEPS avs::executive)
