#include "tests/support/telemetry_feed.h"

#include <filesystem>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "avs/v1/command.pb.h"
#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"
#include "onboard/common/status_macros.h"
#include "onboard/recorder/mcap/mcap_reader.h"
#include "onboard/recorder/mcap/protobuf_schema.h"
#include "onboard/recorder/recorder.h"

namespace avs::testing {

namespace mcap = onboard::recorder::mcap;
namespace recorder = onboard::recorder;
using offboard::world_model::WorldModel;

absl::StatusOr<RecordingContents> ReadRecording(const std::string& path) {
  AVS_ASSIGN_OR_RETURN(std::unique_ptr<mcap::McapReader> reader, mcap::McapReader::Open(path));
  AVS_RETURN_IF_ERROR(reader->Verify());
  RecordingContents out;
  std::error_code ec;
  out.file_bytes = std::filesystem::file_size(path, ec);
  const absl::Status read = reader->ForEachMessage([&](const mcap::MessageView& view) -> absl::Status {
    ++out.messages;
    const std::string& topic = view.channel->topic;
    if (topic == recorder::kTelemetryTopic) {
      AVS_ASSIGN_OR_RETURN(avs::v1::Telemetry t, mcap::ParseAs<avs::v1::Telemetry>(view));
      out.telemetry.push_back({view.log_time, std::string(view.data), std::move(t)});
    } else if (topic == recorder::kCommandTopic) {
      AVS_ASSIGN_OR_RETURN(avs::v1::Command c, mcap::ParseAs<avs::v1::Command>(view));
      out.commands.push_back(std::move(c));
    } else if (topic == recorder::kResultTopic) {
      AVS_ASSIGN_OR_RETURN(avs::v1::CommandResult r, mcap::ParseAs<avs::v1::CommandResult>(view));
      out.results.push_back(std::move(r));
    } else if (topic == recorder::kMapToOdomTopic) {
      AVS_RETURN_IF_ERROR(mcap::ParseAs<avs::v1::Transform2D>(view).status());
      ++out.map_to_odom;
    }
    return absl::OkStatus();
  });
  if (!read.ok()) {
    const std::string message(read.message());
    return message.rfind(path, 0) == 0 ? read : absl::Status(read.code(), absl::StrCat(path, ": ", message));
  }
  return out;
}

FeedOutcome FeedSerialized(std::string_view bytes, WorldModel* model, FeedCounts* counts, absl::Status* error) {
  avs::v1::Telemetry telemetry;
  if (bytes.size() > static_cast<size_t>(INT32_MAX) ||
      !telemetry.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    ++counts->undecodable;
    if (error != nullptr) *error = absl::InvalidArgumentError("not an avs.v1.Telemetry");
    return FeedOutcome::kUndecodable;
  }
  absl::StatusOr<std::optional<avs::v1::Transform2D>> added = model->Add(telemetry);
  if (!added.ok()) {
    ++counts->rejected;
    if (error != nullptr) *error = added.status();
    return FeedOutcome::kRejected;
  }
  ++counts->accepted;
  if (added->has_value()) ++counts->corrections;
  if (error != nullptr) *error = absl::OkStatus();
  return FeedOutcome::kAccepted;
}

namespace {

// FNV-1a, 64 bits: a short, stable digest of the binary parts.
uint64_t Digest(std::string_view bytes, uint64_t h = 1469598103934665603ull) {
  for (char c : bytes) h = (h ^ static_cast<uint8_t>(c)) * 1099511628211ull;
  return h;
}

// Map fields (the place properties) serialize in hash order unless asked not to.
std::string DeterministicBytes(const google::protobuf::Message& message) {
  std::string bytes;
  {
    google::protobuf::io::StringOutputStream stream(&bytes);
    google::protobuf::io::CodedOutputStream coded(&stream);
    coded.SetSerializationDeterministic(true);
    message.SerializeToCodedStream(&coded);
  }
  return bytes;
}

}  // namespace

std::string ModelFingerprint(const WorldModel& model) {
  const offboard::world_model::WorldModelStats& s = model.stats();
  const auto& X = model.mapper().map_to_odom();
  const std::optional<offboard::mapping::Pose2> latest = model.mapper().LatestX_map_base();
  // The grid by content (its revision numbers are unique across grids, so two models
  // that saw the same telemetry have equal grids with different revisions).
  const offboard::mapping::OccupancyGrid& grid = model.mapper().grid();
  const auto& log_odds = grid.log_odds();
  const uint64_t grid_digest =
      Digest(std::string_view(reinterpret_cast<const char*>(grid.observed().data()), grid.observed().size()),
             Digest(std::string_view(reinterpret_cast<const char*>(log_odds.data()), log_odds.size() * sizeof(float))));
  std::string out = absl::StrFormat(
      "place_map rev %d digest %016x | grid [%d,%d)x[%d,%d) digest %016x | depth rev %d | map_odom %.17g (%.17g, "
      "%.17g, %.17g)",
      model.place_map().revision(), Digest(DeterministicBytes(model.place_map())), grid.bounds().min.x,
      grid.bounds().max.x, grid.bounds().min.y, grid.bounds().max.y, grid_digest, model.depth_map().revision(),
      X.stamp_s, X.X_map_odom.p.x, X.X_map_odom.p.y, X.X_map_odom.yaw_rad);
  if (latest) absl::StrAppendFormat(&out, " | latest (%.17g, %.17g, %.17g)", latest->p.x, latest->p.y, latest->yaw_rad);
  absl::StrAppendFormat(&out, " | odometry %d scans %d matched %d refreshes %d depth %d/%d", s.odometry, s.scans,
                        s.scans_matched, s.place_map_updates, s.depth_frames, s.depth_frames_integrated);
  absl::StrAppendFormat(&out, " | places %d doors %d placeholders %d rooms %d", model.places().places().size(),
                        model.places().doors().size(), model.places().placeholders().size(),
                        model.places().rooms().size());
  return out;
}

void AppendFrame(std::string_view message, std::string* out) {
  const uint32_t n = static_cast<uint32_t>(message.size());
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((n >> (8 * i)) & 0xff));
  out->append(message);
}

std::vector<std::string_view> SplitFrames(std::string_view input) {
  std::vector<std::string_view> out;
  while (input.size() >= 4) {
    uint32_t n = 0;
    for (int i = 0; i < 4; ++i) n |= static_cast<uint32_t>(static_cast<uint8_t>(input[i])) << (8 * i);
    input.remove_prefix(4);
    const size_t take = std::min<size_t>(n, input.size());
    out.push_back(input.substr(0, take));
    input.remove_prefix(take);
  }
  return out;
}

absl::StatusOr<ServerWorldModels> ServerWorldModels::Load(bool classifiers) {
  ServerWorldModels out;
  AVS_ASSIGN_OR_RETURN(out.knowledge_, offboard::knowledge::LoadKnowledge());
  if (classifiers) {
    AVS_ASSIGN_OR_RETURN(out.classifiers_, offboard::place_properties::LoadPlaceClassifiers(
                                               offboard::place_properties::kDefaultModelDir, out.knowledge_));
  }
  return out;
}

absl::StatusOr<WorldModel> ServerWorldModels::Make() const { return WorldModel::Create({}, knowledge_, classifiers_); }

absl::StatusOr<WorldModel> MakeServerWorldModel(bool classifiers) {
  AVS_ASSIGN_OR_RETURN(ServerWorldModels models, ServerWorldModels::Load(classifiers));
  return models.Make();
}

absl::StatusOr<FeedCounts> FeedFramesChecked(std::string_view input, WorldModel* model) {
  FeedCounts counts;
  size_t index = 0;
  for (std::string_view frame : SplitFrames(input)) {
    const std::string before = ModelFingerprint(*model);
    const uint64_t rejected_before = model->stats().rejected;
    absl::Status error;
    const FeedOutcome outcome = FeedSerialized(frame, model, &counts, &error);
    const uint64_t rejected_now = model->stats().rejected;
    if (outcome == FeedOutcome::kRejected) {
      if (rejected_now != rejected_before + 1) {
        return absl::InternalError(absl::StrCat("frame ", index, ": rejected (", error.message(),
                                                ") but the model counted ", rejected_now - rejected_before));
      }
      if (ModelFingerprint(*model) != before) {
        return absl::InternalError(
            absl::StrCat("frame ", index, ": rejected (", error.message(), ") but the model changed"));
      }
    } else if (rejected_now != rejected_before) {
      return absl::InternalError(absl::StrCat("frame ", index, ": not rejected, but the model's count moved"));
    } else if (outcome == FeedOutcome::kUndecodable && ModelFingerprint(*model) != before) {
      return absl::InternalError(absl::StrCat("frame ", index, ": undecodable, but the model changed"));
    }
    ++index;
  }
  return counts;
}

}  // namespace avs::testing
