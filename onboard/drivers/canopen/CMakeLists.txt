# onboard/drivers/canopen: CANopen master for CiA 402 drives in velocity mode
# (DESIGN.md §5 "Drives").
avs_cc_library(NAME canopen
  SRCS canopen_protocol.cc cia402.cc pdo.cc drives_config.cc cia402_drive.cc fault_recovery.cc drive_system.cc
  HDRS canopen_protocol.h cia402.h heartbeat.h pdo.h drives_config.h cia402_drive.h fault_recovery.h drive_system.h
  DEPS avs::can_core avs::config avs::status absl::status absl::strings absl::str_format)

avs_cc_test(NAME canopen_test
  SRCS canopen_protocol_test.cc cia402_test.cc heartbeat_test.cc pdo_test.cc drives_config_test.cc
       cia402_drive_test.cc fault_recovery_test.cc drive_system_test.cc
  DEPS avs::canopen avs::can)

# Separate program: it replaces global operator new to catch allocations.
avs_cc_test(NAME canopen_noalloc_test SRCS canopen_noalloc_test.cc DEPS avs::canopen avs::can)

avs_cc_benchmark(NAME canopen_benchmark SRCS canopen_benchmark.cc DEPS avs::canopen avs::can)
