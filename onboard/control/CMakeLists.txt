avs_cc_library(NAME control
  SRCS control_loop.cc
  HDRS control_loop.h control_types.h hardware_interface.h fake_hardware.h loop_timing.h
  DEPS avs::spsc_queue absl::status Threads::Threads)

avs_cc_test(NAME control_loop_test SRCS control_loop_test.cc DEPS avs::control)
avs_cc_test(NAME loop_timing_test SRCS loop_timing_test.cc DEPS avs::control)
avs_cc_benchmark(NAME control_loop_benchmark SRCS control_loop_benchmark.cc DEPS avs::control)
