# MCAP writer and reader written from the specification (https://mcap.dev/spec),
# with protobuf schemas as the spec's well-known "protobuf" encoding defines them.
avs_cc_library(NAME mcap
  SRCS crc32.cc mcap_records.cc mcap_writer.cc mcap_reader.cc protobuf_schema.cc
  HDRS crc32.h mcap_records.h mcap_writer.h mcap_reader.h protobuf_schema.h
  DEPS avs::status absl::status absl::statusor absl::strings protobuf::libprotobuf)

avs_cc_test(NAME mcap_test SRCS mcap_test.cc DEPS avs::mcap avs::protos)
