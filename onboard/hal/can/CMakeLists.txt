# onboard/hal/can: CAN frames, the CanBusInterface and its transports
# (DESIGN.md §5 "CAN"): in-process, UDP (cannelloni format), SocketCAN.

# Frame type, bus interface, error-frame decoding, SPSC ring, fake bus.
avs_cc_library(NAME can_core
  SRCS can_frame.cc can_bus_interface.cc can_error.cc
  HDRS can_frame.h can_frame_buffer.h can_bus_interface.h can_counters.h can_error.h spsc_ring.h
       fake_can_bus.h
  DEPS absl::status)

# The cannelloni wire format, shared by the onboard transport and the simulator.
avs_cc_library(NAME can_cannelloni
  SRCS cannelloni_codec.cc
  HDRS cannelloni_codec.h
  DEPS avs::can_core)

# Transports and the config-driven factory.
avs_cc_library(NAME can
  SRCS in_process_bus.cc udp_can_bus.cc socket_can_bus.cc can_bus_config.cc
  HDRS in_process_bus.h udp_can_bus.h socket_can_bus.h can_bus_config.h
  DEPS avs::can_core avs::can_cannelloni avs::config absl::strings Threads::Threads)

avs_cc_test(NAME can_test
  SRCS can_frame_test.cc cannelloni_codec_test.cc can_error_test.cc spsc_ring_test.cc in_process_bus_test.cc
       udp_can_bus_test.cc can_bus_config_test.cc
  DEPS avs::can)

# Needs a vcan/can interface; every case skips with a message where none exists.
avs_cc_test(NAME socket_can_bus_test SRCS socket_can_bus_test.cc DEPS avs::can)

avs_cc_benchmark(NAME can_benchmark SRCS can_benchmark.cc DEPS avs::can)

# libFuzzer target for the packet decoder (DESIGN.md §10); needs clang.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(cannelloni_codec_fuzz cannelloni_codec_fuzz.cc)
  target_compile_options(cannelloni_codec_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(cannelloni_codec_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(cannelloni_codec_fuzz PRIVATE avs::flags avs::can_cannelloni)
endif()
