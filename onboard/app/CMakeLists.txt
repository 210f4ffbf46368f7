avs_cc_library(NAME robot_config
  SRCS robot_config.cc
  HDRS robot_config.h
  DEPS avs::config avs::status avs::control avs::link avs::recorder avs::can avs::canopen avs::sim_drives
       avs::perception)

avs_cc_library(NAME drive_base
  SRCS drive_base.cc
  HDRS drive_base.h
  DEPS avs::control avs::canopen avs::can avs::status avs::spsc_queue Threads::Threads)
# The control loop over DriveBase and the simulated drives on the in-process
# bus: a paused master's EMCY 0x8130 is reset by itself, other faults are not.
avs_cc_test(NAME drive_base_test SRCS drive_base_test.cc
  DEPS avs::drive_base avs::control avs::canopen avs::sim_drives avs::can avs::spsc_queue avs::allocation_counter)

# The robot's camera geometry and the camera interface the perception side uses.
avs_cc_library(NAME camera_rig
  SRCS camera_rig.cc
  HDRS camera_rig.h camera_interface.h
  DEPS avs::robot_config avs::control avs::perception avs::protos)

avs_cc_library(NAME sim_hardware
  SRCS sim_hardware.cc
  HDRS sim_hardware.h
  DEPS avs::robot_config avs::camera_rig avs::drive_base avs::control avs::spsc_queue avs::sim_world avs::sim_engine
       avs::sim_render avs::can absl::strings)

avs_cc_library(NAME perception_pipeline
  SRCS perception_pipeline.cc
  HDRS perception_pipeline.h
  DEPS avs::camera_rig avs::robot_config avs::control avs::link avs::perception avs::spsc_queue avs::protos
       absl::strings Threads::Threads)

avs_cc_library(NAME sim_overrides
  SRCS sim_overrides.cc
  HDRS sim_overrides.h
  DEPS avs::sim_world absl::status absl::statusor absl::strings)
avs_cc_test(NAME sim_overrides_test SRCS sim_overrides_test.cc DEPS avs::sim_overrides avs::sim_world)

avs_cc_binary(NAME avs-onboard
  SRCS onboard_main.cc
  DEPS avs::sim_overrides avs::robot_config avs::sim_hardware avs::perception_pipeline avs::replay_hardware avs::link avs::recorder
       avs::control avs::perception avs::flags_parser avs::sha256 avs::sim_world)

avs_cc_test(NAME robot_config_test SRCS robot_config_test.cc DEPS avs::robot_config)
# The simulated cameras and pan-tilt unit against the robot's own camera model
# (incl. the tilt sign at the sim boundary), and the perception pipeline on them.
avs_cc_test(NAME sim_cameras_test SRCS sim_cameras_test.cc
  DEPS avs::sim_hardware avs::camera_rig avs::robot_config avs::sim_world avs::sim_render avs::control TIMEOUT 300)
avs_cc_test(NAME perception_pipeline_test SRCS perception_pipeline_test.cc
  DEPS avs::perception_pipeline avs::sim_hardware avs::camera_rig avs::robot_config avs::sim_world avs::control
       avs::link TIMEOUT 300)

avs_cc_library(NAME replay_hardware
  SRCS replay_hardware.cc
  HDRS replay_hardware.h
  DEPS avs::control avs::recorder avs::mcap avs::protos avs::spsc_queue absl::strings)
avs_cc_test(NAME replay_hardware_test SRCS replay_hardware_test.cc DEPS avs::replay_hardware avs::control)
