avs_cc_library(NAME sim_engine
  SRCS sim_robot.cc
  HDRS sim_robot.h
  DEPS avs::sim_world avs::sim_drives avs::sim_render avs::canopen avs::can avs::status absl::strings ${OpenCV_LIBS})

avs_cc_test(NAME sim_robot_test SRCS sim_robot_test.cc
  DEPS avs::sim_engine avs::drive_base avs::robot_config avs::sim_hardware avs::sim_world)
avs_cc_benchmark(NAME sim_step_benchmark SRCS sim_step_benchmark.cc
  DEPS avs::sim_engine avs::drive_base avs::robot_config avs::sim_hardware avs::sim_world)
