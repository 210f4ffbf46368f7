find_package(OpenSSL REQUIRED)

avs_cc_library(NAME status HDRS status_macros.h DEPS absl::status absl::statusor)

avs_cc_library(NAME config
  SRCS config.cc
  HDRS config.h
  DEPS avs::status absl::strings yaml-cpp)

avs_cc_library(NAME sha256
  SRCS sha256.cc
  HDRS sha256.h
  DEPS absl::statusor absl::strings
  PRIVATE_DEPS OpenSSL::Crypto)

avs_cc_test(NAME config_test SRCS config_test.cc DEPS avs::config)
avs_cc_test(NAME sha256_test SRCS sha256_test.cc DEPS avs::sha256)

avs_cc_library(NAME flags_parser SRCS flags.cc HDRS flags.h DEPS absl::strings)
avs_cc_test(NAME flags_test SRCS flags_test.cc DEPS avs::flags_parser)

avs_cc_library(NAME proto_checks SRCS proto_checks.cc HDRS proto_checks.h DEPS protobuf::libprotobuf)
avs_cc_test(NAME proto_checks_test SRCS proto_checks_test.cc DEPS avs::proto_checks avs::protos)

avs_cc_library(NAME spsc_queue HDRS spsc_queue.h)
avs_cc_test(NAME spsc_queue_test SRCS spsc_queue_test.cc DEPS avs::spsc_queue Threads::Threads)

# Test binaries only: interposes malloc to count allocations (allocation_counter.h).
avs_cc_library(NAME allocation_counter SRCS allocation_counter.cc HDRS allocation_counter.h)
