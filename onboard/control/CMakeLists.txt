avs_cc_library(NAME control
  SRCS control_loop.cc loop_clock.cc stop_reason.cc
  HDRS control_loop.h control_types.h hardware_interface.h fake_hardware.h loop_timing.h loop_clock.h pose_history.h
       stop_reason.h
  DEPS avs::spsc_queue absl::status Threads::Threads
  PRIVATE_DEPS absl::strings absl::str_format)

avs_cc_test(NAME control_loop_test SRCS control_loop_test.cc DEPS avs::control)
avs_cc_test(NAME stop_reason_test SRCS stop_reason_test.cc DEPS avs::control)
avs_cc_test(NAME loop_timing_test SRCS loop_timing_test.cc DEPS avs::control)
avs_cc_test(NAME loop_clock_test SRCS loop_clock_test.cc DEPS avs::control)
avs_cc_test(NAME pose_history_test SRCS pose_history_test.cc DEPS avs::control Threads::Threads)
# The PROCESSVIEW and pan-tilt paths of the cycle under a malloc interposer
# (tests/rt_noalloc_test covers the path-following cycle over the CAN drives).
avs_cc_test(NAME control_loop_noalloc_test SRCS control_loop_noalloc_test.cc DEPS avs::control avs::allocation_counter)
avs_cc_benchmark(NAME control_loop_benchmark SRCS control_loop_benchmark.cc DEPS avs::control)
