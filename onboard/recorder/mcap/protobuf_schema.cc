#include "onboard/recorder/mcap/protobuf_schema.h"

#include <set>
#include <vector>

#include "google/protobuf/descriptor.pb.h"

namespace avs::onboard::recorder::mcap {
namespace {

// Post-order walk over imports: every file comes after the files it imports.
void AddFile(const google::protobuf::FileDescriptor* file, std::set<std::string>* seen,
             google::protobuf::FileDescriptorSet* set) {
  if (!seen->insert(file->name()).second) return;
  for (int i = 0; i < file->dependency_count(); ++i) AddFile(file->dependency(i), seen, set);
  google::protobuf::FileDescriptorProto* proto = set->add_file();
  file->CopyTo(proto);
  file->CopyJsonNameTo(proto);
}

}  // namespace

class ProtobufSchema::ErrorCollector : public google::protobuf::DescriptorPool::ErrorCollector {
 public:
  void AddError(const std::string& filename, const std::string& element_name, const google::protobuf::Message*,
                ErrorLocation, const std::string& message) override {
    if (!errors.empty()) errors += "; ";
    absl::StrAppend(&errors, filename, ": ", element_name, ": ", message);
  }
  std::string errors;
};

ProtobufSchema::ProtobufSchema() : errors_(std::make_unique<ErrorCollector>()) {}
ProtobufSchema::~ProtobufSchema() = default;

std::string FileDescriptorSetFor(const google::protobuf::Descriptor* descriptor) {
  google::protobuf::FileDescriptorSet set;
  std::set<std::string> seen;
  AddFile(descriptor->file(), &seen, &set);
  return set.SerializeAsString();
}

absl::StatusOr<std::unique_ptr<ProtobufSchema>> ProtobufSchema::Parse(const Schema& schema) {
  const std::string where = absl::StrCat("schema ", schema.id, " ('", schema.name, "')");
  if (schema.encoding != kProtobufEncoding) {
    return absl::InvalidArgumentError(absl::StrCat(where, " has encoding '", schema.encoding, "', not protobuf"));
  }
  google::protobuf::FileDescriptorSet set;
  if (!set.ParseFromString(schema.data)) {
    return absl::DataLossError(absl::StrCat(where, ": data is not a serialized FileDescriptorSet"));
  }
  std::unique_ptr<ProtobufSchema> out(new ProtobufSchema());
  for (const google::protobuf::FileDescriptorProto& file : set.file()) {
    if (!out->database_.Add(file)) {
      return absl::DataLossError(absl::StrCat(where, ": file '", file.name(), "' is defined twice or malformed"));
    }
  }
  const std::string& errors = out->errors_->errors;
  out->pool_ = std::make_unique<google::protobuf::DescriptorPool>(&out->database_, out->errors_.get());
  out->descriptor_ = out->pool_->FindMessageTypeByName(schema.name);
  if (out->descriptor_ == nullptr) {
    return absl::DataLossError(absl::StrCat(where, ": the FileDescriptorSet does not define it",
                                            errors.empty() ? "" : " (", errors, errors.empty() ? "" : ")"));
  }
  out->factory_ = std::make_unique<google::protobuf::DynamicMessageFactory>(out->pool_.get());
  return out;
}

absl::StatusOr<std::unique_ptr<google::protobuf::Message>> ProtobufSchema::Decode(std::string_view data) const {
  std::unique_ptr<google::protobuf::Message> message(factory_->GetPrototype(descriptor_)->New());
  if (!message->ParseFromArray(data.data(), static_cast<int>(data.size()))) {
    return absl::DataLossError(absl::StrCat("bytes do not parse as ", descriptor_->full_name()));
  }
  return message;
}

}  // namespace avs::onboard::recorder::mcap
