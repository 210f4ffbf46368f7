# The onboard recorder (DESIGN.md §5 "Recorder"): telemetry and commands to MCAP.
add_subdirectory(mcap)

avs_cc_library(NAME recorder
  SRCS recorder.cc
  HDRS recorder.h
  DEPS avs::mcap avs::status absl::status absl::statusor absl::strings protobuf::libprotobuf Threads::Threads)

avs_cc_test(NAME recorder_test SRCS recorder_test.cc DEPS avs::recorder avs::mcap avs::protos)
# Reads recordings with Foxglove's @mcap/core through mcap/mcap_verify.mjs (needs node).
avs_cc_test(NAME mcap_interop_test SRCS mcap_interop_test.cc DEPS avs::recorder avs::mcap avs::protos)

avs_cc_benchmark(NAME mcap_benchmark SRCS mcap_benchmark.cc DEPS avs::recorder avs::mcap avs::protos)
