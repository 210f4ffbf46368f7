// Structural checks on decoded protobuf messages from the wire. Both processes run
// them on everything the peer sends, before any field is used (DESIGN.md §10:
// NaN/inf values and malformed messages are rejected and counted).
#pragma once

#include <string>

#include "google/protobuf/message.h"

namespace avs::common {

// True if every float and double field, at any depth (repeated and map fields
// included), is finite. On failure, `*bad_field` (if given) is set to the dotted
// path of the first offending field, e.g. "laser_scan.ranges[12]".
// Exception: float fields named `ranges` may hold +inf (LaserScan "no return").
bool AllFinite(const google::protobuf::Message& message, std::string* bad_field = nullptr);

}  // namespace avs::common
