// Writes a WorldSpec as a world file (the YAML schema of tools/sim/README.md),
// the inverse of ParseWorldSpec: for every spec it writes,
// ParseWorldSpec(WorldSpecToYaml(spec)) gives back the same spec, every number
// bit for bit (numbers are written in the shortest form that reads back exactly,
// std::to_chars), and the same spec always gives the same bytes.
//
// Layout follows the shipped worlds: one flow mapping per line, sections in schema
// order, optional keys only when they differ from the schema default (door `open`
// is always written). Strings that YAML would not read back as the same plain
// scalar are double-quoted.
#pragma once

#include <string>
#include <string_view>

#include "tools/sim/world/world.h"

namespace avs::sim::worldgen {

// `header_comment` is written first, each line prefixed with "# " (may be empty).
std::string WorldSpecToYaml(const WorldSpec& spec, std::string_view header_comment = {});

// The shortest decimal that reads back as exactly `v` ("-0" is written "0").
std::string FormatNumber(double v);

}  // namespace avs::sim::worldgen
