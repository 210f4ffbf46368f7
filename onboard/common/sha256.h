// SHA-256 digests, used to identify a firmware_config file in the robot's Hello
// (the same hex string `sha256sum` prints).
#pragma once

#include <string>
#include <string_view>

#include "absl/status/statusor.h"

namespace avs::common {

// Lower-case hex SHA-256 of `data`.
std::string Sha256Hex(std::string_view data);
// Lower-case hex SHA-256 of a file's bytes; NotFound if it cannot be read.
absl::StatusOr<std::string> Sha256HexOfFile(const std::string& path);

}  // namespace avs::common
