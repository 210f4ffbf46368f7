// Protobuf schemas for MCAP, as the specification's well-known "protobuf" schema
// encoding defines them: Schema.name is the message's full name ("avs.v1.Telemetry"),
// Schema.data a serialized google.protobuf.FileDescriptorSet holding the message's
// .proto file and every file it imports, dependencies first. Foxglove and the
// other MCAP tools decode messages with nothing but that.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/descriptor_database.h"
#include "google/protobuf/dynamic_message.h"
#include "google/protobuf/message.h"
#include "onboard/recorder/mcap/mcap_reader.h"
#include "onboard/recorder/mcap/mcap_records.h"

namespace avs::onboard::recorder::mcap {

inline constexpr std::string_view kProtobufEncoding = "protobuf";

// The serialized FileDescriptorSet for `descriptor` (from the generated pool).
std::string FileDescriptorSetFor(const google::protobuf::Descriptor* descriptor);

// A "protobuf" schema turned back into descriptors: decodes messages without the
// generated classes (what a reader of someone else's recording does).
class ProtobufSchema {
 public:
  // Fails if the encoding is not "protobuf", the data is not a FileDescriptorSet,
  // its files do not link (a missing import, a bad type reference) or it does not
  // define `schema.name`.
  static absl::StatusOr<std::unique_ptr<ProtobufSchema>> Parse(const Schema& schema);

  ~ProtobufSchema();

  const google::protobuf::Descriptor* descriptor() const { return descriptor_; }
  // A dynamic message of the schema's type parsed from `data`.
  absl::StatusOr<std::unique_ptr<google::protobuf::Message>> Decode(std::string_view data) const;

 private:
  class ErrorCollector;
  ProtobufSchema();

  // Destroyed in reverse order: the pool refers to the database and the collector.
  google::protobuf::SimpleDescriptorDatabase database_;
  std::unique_ptr<ErrorCollector> errors_;
  std::unique_ptr<google::protobuf::DescriptorPool> pool_;
  std::unique_ptr<google::protobuf::DynamicMessageFactory> factory_;
  const google::protobuf::Descriptor* descriptor_ = nullptr;
};

// Parses `message` as the generated type T, after checking that its channel and
// schema say it is one (encoding "protobuf", schema name T's full name).
template <typename T>
absl::StatusOr<T> ParseAs(const MessageView& message) {
  const std::string& want = T::descriptor()->full_name();
  if (message.channel->message_encoding != kProtobufEncoding || message.schema == nullptr ||
      message.schema->encoding != kProtobufEncoding || message.schema->name != want) {
    return absl::InvalidArgumentError(absl::StrCat("message on '", message.channel->topic, "' is '",
                                                   message.schema == nullptr ? "" : message.schema->name, "' (",
                                                   message.channel->message_encoding, "), not ", want));
  }
  T out;
  if (!out.ParseFromArray(message.data.data(), static_cast<int>(message.data.size()))) {
    return absl::DataLossError(absl::StrCat("message on '", message.channel->topic, "' at log time ", message.log_time,
                                            " does not parse as ", want));
  }
  return out;
}

}  // namespace avs::onboard::recorder::mcap
