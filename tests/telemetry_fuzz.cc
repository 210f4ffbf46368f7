// libFuzzer target for the server's telemetry decode path (DESIGN.md §10: decoders
// have fuzz targets): bytes → avs.v1.Telemetry (ParseFromArray) → WorldModel::Add, on a
// fresh model as the server makes one (default knowledge, committed place classifiers).
// An input is a sequence of frames (tests/support/telemetry_feed.h: 4-byte
// little-endian length, then one serialized message), so a run can build a map and
// then meet the malformed message. Any input must leave the process alive, and every
// rejected message must be counted once by the model and change nothing in it
// (world_model.h); a violation aborts with the frame that broke it.
//
// Run from the repository root (the knowledge and classifier files are found
// relative to it), seeded with frames cut from the committed recording:
//   build/bin/telemetry_fuzz_corpus tests/data/recordings/three_rooms.mcap /tmp/corpus
//   build/bin/telemetry_fuzz /tmp/corpus -max_len=65536
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "google/protobuf/stubs/logging.h"
#include "tests/support/telemetry_feed.h"

namespace {

const avs::testing::ServerWorldModels& Models() {
  static const avs::testing::ServerWorldModels* models = [] {
    absl::StatusOr<avs::testing::ServerWorldModels> loaded = avs::testing::ServerWorldModels::Load(true);
    if (!loaded.ok()) {
      std::fprintf(stderr, "telemetry_fuzz: %s (run from the repository root)\n",
                   std::string(loaded.status().message()).c_str());
      std::abort();
    }
    return new avs::testing::ServerWorldModels(std::move(*loaded));
  }();
  return *models;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > (1u << 20)) return 0;
  google::protobuf::LogSilencer quiet;  // protobuf logs every invalid UTF-8 string it meets
  absl::StatusOr<avs::offboard::world_model::WorldModel> model = Models().Make();
  if (!model.ok()) std::abort();
  absl::StatusOr<avs::testing::FeedCounts> counts =
      avs::testing::FeedFramesChecked(std::string_view(reinterpret_cast<const char*>(data), size), &*model);
  if (!counts.ok()) {
    std::fprintf(stderr, "telemetry_fuzz: %s\n", std::string(counts.status().message()).c_str());
    std::abort();
  }
  return 0;
}
