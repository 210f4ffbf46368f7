#include "onboard/common/proto_checks.h"

#include <cmath>

#include "google/protobuf/descriptor.h"

namespace avs::common {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;

bool FiniteOrAllowed(double v, const FieldDescriptor* field) {
  if (std::isfinite(v)) return true;
  return field->name() == "ranges" && v > 0 && std::isinf(v);
}

bool Check(const Message& message, const std::string& prefix, std::string* bad_field) {
  const auto* reflection = message.GetReflection();
  std::vector<const FieldDescriptor*> fields;
  reflection->ListFields(message, &fields);
  for (const FieldDescriptor* field : fields) {
    const std::string name = prefix.empty() ? field->name() : prefix + "." + field->name();
    auto fail = [&](int index) {
      if (bad_field != nullptr) *bad_field = index < 0 ? name : name + "[" + std::to_string(index) + "]";
      return false;
    };
    switch (field->cpp_type()) {
      case FieldDescriptor::CPPTYPE_DOUBLE:
        if (field->is_repeated()) {
          for (int i = 0; i < reflection->FieldSize(message, field); ++i) {
            if (!FiniteOrAllowed(reflection->GetRepeatedDouble(message, field, i), field)) return fail(i);
          }
        } else if (!FiniteOrAllowed(reflection->GetDouble(message, field), field)) {
          return fail(-1);
        }
        break;
      case FieldDescriptor::CPPTYPE_FLOAT:
        if (field->is_repeated()) {
          for (int i = 0; i < reflection->FieldSize(message, field); ++i) {
            if (!FiniteOrAllowed(reflection->GetRepeatedFloat(message, field, i), field)) return fail(i);
          }
        } else if (!FiniteOrAllowed(reflection->GetFloat(message, field), field)) {
          return fail(-1);
        }
        break;
      case FieldDescriptor::CPPTYPE_MESSAGE:
        if (field->is_repeated()) {
          for (int i = 0; i < reflection->FieldSize(message, field); ++i) {
            if (!Check(reflection->GetRepeatedMessage(message, field, i),
                       name + "[" + std::to_string(i) + "]", bad_field)) {
              return false;
            }
          }
        } else if (!Check(reflection->GetMessage(message, field), name, bad_field)) {
          return false;
        }
        break;
      default:
        break;
    }
  }
  return true;
}

}  // namespace

bool AllFinite(const Message& message, std::string* bad_field) { return Check(message, "", bad_field); }

}  // namespace avs::common
