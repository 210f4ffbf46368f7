// OctoMap files read defensively and written in full (issue 5 item 6, issue 7 item 5:
// the known-map archive's 3-D map; map_export.h's .bt exports).
//
// Formats (OctoMap 1.9, octomap::AbstractOcTree / AbstractOccupancyOcTree):
//  - .bt, "# Octomap OcTree binary file": a text header (comment lines starting
//    with '#', then `id OcTree`, `size <nodes>`, `res <metres>`, `data`), then the
//    max-likelihood tree depth-first: per inner node two bytes, two bits per child
//    (01 occupied leaf, 10 free leaf, 11 inner node whose bytes follow, 00 none).
//    Leaves read back at the receiving tree's clamping thresholds.
//  - .ot, "# Octomap OcTree file": the same header, then every node depth-first as
//    its float32 log-odds and one byte with a bit per existing child: exact.
//
// Why not octomap's readers alone: they trust their input. A truncated or corrupted
// stream makes them read uninitialised bytes as child masks and recurse past the
// tree's 16 levels (a crash or an unbounded allocation). ReadOcTreeFile walks the
// stream first — bounded by the depth, counting nodes against the header's size,
// checking every byte is accounted for and every log-odds is finite — and hands
// octomap only a stream that passed.
//
// Pure functions; thread-compatible.
#pragma once

#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "octomap/OcTree.h"

namespace avs::offboard::world_model {

enum class OcTreeFileFormat { kBinary, kFull };  // .bt, .ot

// Reads a .bt or .ot file's bytes (the format from its first line) into `into`,
// which must be empty; its resolution becomes the file's, its sensor model and
// clamping stay (a .bt's leaves take its clamping thresholds). `name` stands for the
// file in messages. InvalidArgument "name: line 3: size: ..." for header problems and
// "name: byte 1234: ..." for data problems (truncation, a node below the finest
// level, a non-finite log-odds, a node count other than the header's, trailing bytes).
absl::StatusOr<OcTreeFileFormat> ReadOcTreeFile(std::string_view bytes, const std::string& name,
                                                octomap::OcTree* into);

// The bytes of a .ot file of `tree` (octomap::AbstractOcTree::write): every node's
// log-odds. Internal if octomap reports a failure.
absl::StatusOr<std::string> OcTreeToFullFile(const octomap::OcTree& tree);

}  // namespace avs::offboard::world_model
