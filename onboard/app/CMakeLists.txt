avs_cc_library(NAME robot_config
  SRCS robot_config.cc
  HDRS robot_config.h
  DEPS avs::config avs::status avs::control avs::link avs::recorder avs::can avs::canopen avs::sim_drives)

avs_cc_library(NAME drive_base
  SRCS drive_base.cc
  HDRS drive_base.h
  DEPS avs::control avs::canopen avs::can avs::status)

avs_cc_library(NAME sim_hardware
  SRCS sim_hardware.cc
  HDRS sim_hardware.h
  DEPS avs::robot_config avs::drive_base avs::control avs::spsc_queue avs::sim_world avs::sim_engine avs::can
       absl::strings)

avs_cc_binary(NAME avs-onboard
  SRCS onboard_main.cc
  DEPS avs::robot_config avs::sim_hardware avs::replay_hardware avs::link avs::recorder avs::control avs::flags_parser avs::sha256
       avs::sim_world)

avs_cc_test(NAME robot_config_test SRCS robot_config_test.cc DEPS avs::robot_config)

avs_cc_library(NAME replay_hardware
  SRCS replay_hardware.cc
  HDRS replay_hardware.h
  DEPS avs::control avs::recorder avs::mcap avs::protos avs::spsc_queue absl::strings)
avs_cc_test(NAME replay_hardware_test SRCS replay_hardware_test.cc DEPS avs::replay_hardware avs::control)
