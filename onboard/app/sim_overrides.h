// Command-line overrides of the simulated world for avs-onboard's sim backend:
// where the robot starts and an object placed for this run (the search target of
// a trial: worlds never contain targets, tools/sim/README.md).
//
//   --start X,Y,YAW                 metres, metres, radians in the world frame
//   --place-object LABEL@FURNITURE[:DX:DY]
//                                   e.g. cereal_box@k_table or cereal_box@k_table:0.35:0
//                                   (offset in the furniture frame, on its top surface)
#pragma once

#include <array>
#include <string>

#include "absl/status/statusor.h"
#include "tools/sim/world/world.h"

namespace avs::onboard::app {

// InvalidArgument naming the flag and what is wrong.
absl::StatusOr<std::array<double, 3>> ParseStartPose(const std::string& text);
absl::StatusOr<sim::ObjectSpec> ParseObjectPlacement(const std::string& text);

}  // namespace avs::onboard::app
