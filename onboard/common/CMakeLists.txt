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
