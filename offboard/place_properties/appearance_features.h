// The appearance feature of a place for the appearance classifier (paper §VI-B: "general
// room appearance captured by a camera"): the robot's appearance descriptors
// (onboard/perception/appearance.h, kind "hsv_grad_hist_v1", 64 floats in three L1-normalised
// blocks) of the images taken at the place, averaged.
//
// Why the mean: every block of a descriptor is a histogram normalised to 1, so the
// element-wise mean of several descriptors is again a valid descriptor — the histogram of all
// the pixels of all the views together, each view weighted equally. It accumulates the views
// acquired within a place before classification, where the paper accumulates the per-view
// confidences ([41]); the classifier is trained on means of one to several views, so both
// single views and several views are in its training distribution.
//
// Pure functions, thread-safe.
#pragma once

#include <span>

#include "absl/status/statusor.h"
#include "avs/v1/telemetry.pb.h"
#include "onboard/perception/appearance.h"

namespace avs::offboard::place_properties {

using AppearanceDescriptor = onboard::perception::AppearanceDescriptor;
inline constexpr int kAppearanceFeatureLength = onboard::perception::kAppearanceDescriptorLength;

// Checks one descriptor: every value finite and in [0, 1], every block summing to 1 within
// 1e-3. InvalidArgument naming the value or block.
absl::Status ValidateDescriptor(const AppearanceDescriptor& d);

// The element-wise mean of `descriptors` (validated first). InvalidArgument for an empty
// list or an invalid descriptor ("descriptors[2]: values[5] = -1 is outside [0, 1]").
absl::StatusOr<AppearanceDescriptor> MeanDescriptor(std::span<const AppearanceDescriptor> descriptors);

// The descriptor in an avs.v1.AppearanceDescriptor: kind must be "hsv_grad_hist_v1" and there
// must be 64 values, valid as above.
absl::StatusOr<AppearanceDescriptor> DescriptorFromProto(const avs::v1::AppearanceDescriptor& msg);

}  // namespace avs::offboard::place_properties
