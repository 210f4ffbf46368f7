// World files: YAML descriptions of a floor (DESIGN.md §6 core schema, extended;
// the full schema is documented in tools/sim/README.md). Loading parses with the
// typed ConfigReader (unknown keys, wrong types, unknown categories / types /
// labels are errors) and then validates the world as a whole (BuildWorld in
// world.h). Every error is InvalidArgument naming file, line and column, the key
// path and what is wrong, e.g.
//
//   tools/sim/worlds/x.yaml:12:40: doors[1].center: door 'd2' at [5, 4.3] is not
//   on a wall shared by rooms 'corridor' and 'office_1' (0.3 m from ...)
//
// An unreadable file is NotFound. Loading is pure apart from reading the file.
#pragma once

#include <string>
#include <string_view>
#include <utility>

#include "absl/status/statusor.h"
#include "tools/sim/world/world.h"

namespace avs::sim {

absl::StatusOr<World> LoadWorld(const std::string& path);
// Parses YAML text; `file_name` stands for the file in messages.
absl::StatusOr<World> ParseWorld(std::string_view yaml_text, std::string file_name);

// The parsed but not yet validated description, with the source location of
// every element (for tools that edit or generate worlds).
absl::StatusOr<std::pair<WorldSpec, WorldSourceMap>> ParseWorldSpec(std::string_view yaml_text,
                                                                     std::string file_name);

}  // namespace avs::sim
