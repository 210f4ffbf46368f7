#include "offboard/place_properties/appearance_features.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::place_properties {

namespace perception = onboard::perception;

absl::Status ValidateDescriptor(const AppearanceDescriptor& d) {
  for (int i = 0; i < kAppearanceFeatureLength; ++i) {
    const float v = d[static_cast<size_t>(i)];
    if (!std::isfinite(v) || v < 0.0F || v > 1.0F) {
      return absl::InvalidArgumentError(absl::StrFormat("values[%d] = %g is outside [0, 1]", i, v));
    }
  }
  constexpr int kBounds[] = {perception::kColourBlockBegin, perception::kEdgeBlockBegin,
                             perception::kTextureBlockBegin, perception::kAppearanceDescriptorLength};
  constexpr const char* kBlocks[] = {"colour", "edge", "texture"};
  for (int b = 0; b < 3; ++b) {
    double sum = 0.0;
    for (int i = kBounds[b]; i < kBounds[b + 1]; ++i) sum += d[static_cast<size_t>(i)];
    if (std::fabs(sum - 1.0) > 1e-3) {
      return absl::InvalidArgumentError(absl::StrFormat("the %s block (values[%d, %d)) sums to %.6f, expected 1",
                                                        kBlocks[b], kBounds[b], kBounds[b + 1], sum));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<AppearanceDescriptor> MeanDescriptor(std::span<const AppearanceDescriptor> descriptors) {
  if (descriptors.empty()) return absl::InvalidArgumentError("no appearance descriptors");
  std::array<double, kAppearanceFeatureLength> sum{};
  for (size_t k = 0; k < descriptors.size(); ++k) {
    if (absl::Status st = ValidateDescriptor(descriptors[k]); !st.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("descriptors[", k, "]: ", st.message()));
    }
    for (int i = 0; i < kAppearanceFeatureLength; ++i) sum[static_cast<size_t>(i)] += descriptors[k][static_cast<size_t>(i)];
  }
  AppearanceDescriptor mean{};
  for (int i = 0; i < kAppearanceFeatureLength; ++i) {
    mean[static_cast<size_t>(i)] = static_cast<float>(sum[static_cast<size_t>(i)] / static_cast<double>(descriptors.size()));
  }
  return mean;
}

absl::StatusOr<AppearanceDescriptor> DescriptorFromProto(const avs::v1::AppearanceDescriptor& msg) {
  if (msg.kind() != perception::kAppearanceDescriptorKind) {
    return absl::InvalidArgumentError(absl::StrCat("appearance descriptor kind '", msg.kind(), "', expected '",
                                                   perception::kAppearanceDescriptorKind, "'"));
  }
  if (msg.values_size() != kAppearanceFeatureLength) {
    return absl::InvalidArgumentError(absl::StrCat("appearance descriptor has ", msg.values_size(), " values, expected ",
                                                   kAppearanceFeatureLength));
  }
  AppearanceDescriptor d{};
  for (int i = 0; i < kAppearanceFeatureLength; ++i) d[static_cast<size_t>(i)] = msg.values(i);
  AVS_RETURN_IF_ERROR(ValidateDescriptor(d));
  return d;
}

}  // namespace avs::offboard::place_properties
