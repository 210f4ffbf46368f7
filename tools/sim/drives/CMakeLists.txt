# tools/sim/drives: simulated CiA 402 drives answering the CAN protocol of
# DESIGN.md §5 (§6 "Drives"), stepped on simulated time.
avs_cc_library(NAME sim_drives
  SRCS sim_cia402_drive.cc sim_drive_group.cc
  HDRS sim_cia402_drive.h sim_drive_group.h
  DEPS avs::canopen avs::can_core avs::config avs::status absl::status)

# The drives as a process of their own on a UDP CAN bus (cannelloni).
avs_cc_binary(NAME avs-sim-drives SRCS sim_drives_main.cc DEPS avs::sim_drives avs::can absl::strings)

avs_cc_test(NAME sim_drives_test
  SRCS sim_cia402_drive_test.cc drives_integration_test.cc
  DEPS avs::sim_drives avs::can)

# Master and drives in separate processes over UDP; runs avs-sim-drives.
avs_cc_test(NAME sim_drives_process_test SRCS sim_drives_process_test.cc DEPS avs::sim_drives avs::can)
if(TARGET sim_drives_process_test)
  add_dependencies(sim_drives_process_test avs-sim-drives)
endif()

avs_cc_benchmark(NAME sim_drives_benchmark SRCS sim_drives_benchmark.cc DEPS avs::sim_drives avs::can)
