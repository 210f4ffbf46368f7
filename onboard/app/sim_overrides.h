// Command-line overrides of the simulated world for avs-onboard's sim backend:
// where the robot starts and an object placed for this run (the search target of
// a trial: worlds never contain targets, tools/sim/README.md).
//
//   --start X,Y,YAW                 metres, metres, radians in the world frame
//   --place-object LABEL@FURNITURE[:DX:DY[:YAW]]
//                                   e.g. cereal_box@k_table or cereal_box@k_table:0.35:0:1.5708
//                                   (offset and yaw in the furniture frame, on its top surface;
//                                   yaw 0: the object's front faces the furniture's front, -y)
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
