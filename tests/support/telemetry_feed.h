// Test and fuzzing support for recorded streams (DESIGN.md §10): the telemetry of an
// avs-onboard MCAP recording read back with our reader (onboard/recorder/mcap), and
// serialized avs.v1.Telemetry fed to a server-side WorldModel the way the server's
// link does — bytes → ParseFromArray → WorldModel::Add — with every outcome counted.
//
// Multi-message inputs (the fuzz target, telemetry_fuzz_corpus) are frames: a
// 4-byte little-endian length, then that many bytes of one serialized message. A
// length running past the end takes what is left (a truncated last message).
//
// The invariant the world model promises (world_model.h: "Malformed or out-of-order
// telemetry is rejected with a Status and counted; nothing in the model changes
// then") is checked with a fingerprint of everything a rejected message must leave
// alone.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "avs/v1/telemetry.pb.h"
#include "offboard/knowledge/knowledge.h"
#include "offboard/place_properties/classifier.h"
#include "offboard/world_model/world_model.h"

namespace avs::testing {

// One /telemetry message of a recording, in the file's log-time order.
struct RecordedTelemetry {
  uint64_t log_time_ns = 0;
  std::string bytes;  // as recorded
  avs::v1::Telemetry telemetry;
};

// What a recording holds besides telemetry, by topic.
struct RecordingContents {
  std::vector<RecordedTelemetry> telemetry;
  std::vector<avs::v1::Command> commands;
  std::vector<avs::v1::CommandResult> results;
  uint64_t map_to_odom = 0;  // corrections the robot received
  uint64_t messages = 0;     // on every topic
  uint64_t file_bytes = 0;
};

// Opens `path` as a finished MCAP file (indexed, Verify()ed) and decodes every
// message of the recorder's topics with the generated classes. Errors name the
// file and what is wrong.
absl::StatusOr<RecordingContents> ReadRecording(const std::string& path);

enum class FeedOutcome { kAccepted, kUndecodable, kRejected };

struct FeedCounts {
  uint64_t accepted = 0;
  uint64_t undecodable = 0;  // ParseFromArray failed (the model never saw it)
  uint64_t rejected = 0;     // WorldModel::Add returned an error
  uint64_t corrections = 0;  // map→odom corrections the model produced
};

// Parses `bytes` as avs.v1.Telemetry and adds it to `model`; `*error` (if given)
// gets the parse or Add error.
FeedOutcome FeedSerialized(std::string_view bytes, offboard::world_model::WorldModel* model, FeedCounts* counts,
                           absl::Status* error = nullptr);

// Everything a rejected message must leave unchanged: the place map snapshot, the
// grid's cells, the 3-D map's revision, map→odom, the latest pose, and the model's
// counters other than `rejected` / `last_error`. Equal fingerprints: nothing changed.
// Comparable across models fed the same telemetry except for the 3-D map, which is
// compared by its per-model revision only.
std::string ModelFingerprint(const offboard::world_model::WorldModel& model);

// Frames (see the header comment).
void AppendFrame(std::string_view message, std::string* out);
std::vector<std::string_view> SplitFrames(std::string_view input);

// Fresh models as the server makes them (offboard/app/server.cc): default options, the
// default knowledge, and the committed place classifiers when asked for (paths relative
// to the repository root). Loads the files once; Make() is cheap.
class ServerWorldModels {
 public:
  static absl::StatusOr<ServerWorldModels> Load(bool classifiers);
  absl::StatusOr<offboard::world_model::WorldModel> Make() const;

 private:
  offboard::knowledge::Knowledge knowledge_;
  std::optional<offboard::place_properties::PlaceClassifiers> classifiers_;
};
// Load(classifiers) then Make().
absl::StatusOr<offboard::world_model::WorldModel> MakeServerWorldModel(bool classifiers);

// Feeds every frame of `input` to `model`, checking the rejection invariant and the
// model's own count of rejections after each. Returns the counts, or Internal
// naming the first frame that broke an invariant.
absl::StatusOr<FeedCounts> FeedFramesChecked(std::string_view input, offboard::world_model::WorldModel* model);

}  // namespace avs::testing
