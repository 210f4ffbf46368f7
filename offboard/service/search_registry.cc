#include "offboard/service/search_registry.h"

#include "absl/strings/str_cat.h"

namespace avs::offboard::service {
namespace {

double Seconds(const google::protobuf::Timestamp& t) { return t.seconds() + t.nanos() * 1e-9; }

}  // namespace

bool IsTerminal(avs::v1::SearchState state) {
  switch (state) {
    case avs::v1::SEARCH_STATE_FOUND:
    case avs::v1::SEARCH_STATE_EXHAUSTED:
    case avs::v1::SEARCH_STATE_CANCELLED:
    case avs::v1::SEARCH_STATE_TIMED_OUT:
    case avs::v1::SEARCH_STATE_FAILED:
      return true;
    default:
      return false;
  }
}

absl::StatusOr<avs::v1::Search> SearchRegistry::Start(const avs::v1::StartSearchRequest& request,
                                                      const google::protobuf::Timestamp& now) {
  std::lock_guard<std::mutex> lock(mu_);
  for (const auto& [id, record] : searches_) {
    if (record.search.robot_id() == request.robot_id() && !IsTerminal(record.search.state())) {
      return absl::FailedPreconditionError(
          absl::StrCat("robot '", request.robot_id(), "' is already running search ", id));
    }
  }
  const std::string id = absl::StrCat("search-", next_id_++);
  Record& record = searches_[id];
  avs::v1::Search& s = record.search;
  s.set_search_id(id);
  s.set_robot_id(request.robot_id());
  s.set_target_label(request.target_label());
  s.set_method(request.method() == avs::v1::SEARCH_METHOD_UNSPECIFIED ? avs::v1::SEARCH_METHOD_INFORMED
                                                                      : request.method());
  s.set_map_mode(request.map_mode() == avs::v1::MAP_MODE_UNSPECIFIED ? avs::v1::MAP_MODE_UNKNOWN
                                                                     : request.map_mode());
  s.set_timeout_s(request.timeout_s());
  if (s.map_mode() == avs::v1::MAP_MODE_KNOWN) {
    s.set_known_map(request.known_map());
    *s.mutable_start_pose_map() = request.start_pose_map();
  }
  *s.mutable_start_time() = now;
  s.set_state(avs::v1::SEARCH_STATE_RUNNING);
  avs::v1::SearchEvent started;
  started.set_state(avs::v1::SEARCH_STATE_RUNNING);
  AppendLocked(record, std::move(started), now);
  return s;
}

absl::StatusOr<avs::v1::Search> SearchRegistry::Get(const std::string& search_id) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = searches_.find(search_id);
  if (it == searches_.end()) return absl::NotFoundError(absl::StrCat("unknown search '", search_id, "'"));
  return it->second.search;
}

void SearchRegistry::AppendLocked(Record& record, avs::v1::SearchEvent event,
                                  const google::protobuf::Timestamp& now) {
  event.set_sequence(record.events.size() + 1);
  *event.mutable_stamp() = now;
  event.set_search_id(record.search.search_id());
  if (event.has_decision()) record.search.set_decisions(record.search.decisions() + 1);
  record.events.push_back(std::move(event));
  cv_.notify_all();
}

void SearchRegistry::FinishLocked(Record& record, avs::v1::SearchState state,
                                  const google::protobuf::Timestamp& now) {
  record.search.set_state(state);
  *record.search.mutable_end_time() = now;
  avs::v1::SearchEvent ended;
  ended.set_state(state);
  AppendLocked(record, std::move(ended), now);
}

absl::StatusOr<avs::v1::Search> SearchRegistry::Cancel(const std::string& search_id,
                                                       const google::protobuf::Timestamp& now) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = searches_.find(search_id);
  if (it == searches_.end()) return absl::NotFoundError(absl::StrCat("unknown search '", search_id, "'"));
  if (!IsTerminal(it->second.search.state())) FinishLocked(it->second, avs::v1::SEARCH_STATE_CANCELLED, now);
  return it->second.search;
}

absl::Status SearchRegistry::Append(const std::string& search_id, avs::v1::SearchEvent event,
                                    const google::protobuf::Timestamp& now) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = searches_.find(search_id);
  if (it == searches_.end()) return absl::NotFoundError(absl::StrCat("unknown search '", search_id, "'"));
  if (IsTerminal(it->second.search.state())) {
    return absl::FailedPreconditionError(absl::StrCat("search '", search_id, "' has ended"));
  }
  AppendLocked(it->second, std::move(event), now);
  return absl::OkStatus();
}

absl::Status SearchRegistry::SetProgress(const std::string& search_id, double trajectory_m, uint32_t views,
                                         uint32_t decisions, const avs::v1::Detection* found) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = searches_.find(search_id);
  if (it == searches_.end()) return absl::NotFoundError(absl::StrCat("unknown search '", search_id, "'"));
  avs::v1::Search& search = it->second.search;
  if (found != nullptr) *search.mutable_found() = *found;
  if (IsTerminal(search.state())) return absl::OkStatus();
  search.set_trajectory_m(trajectory_m);
  search.set_views(views);
  search.set_decisions(decisions);
  return absl::OkStatus();
}

absl::Status SearchRegistry::Finish(const std::string& search_id, avs::v1::SearchState state,
                                    const google::protobuf::Timestamp& now) {
  if (!IsTerminal(state)) return absl::InvalidArgumentError("Finish needs a terminal state");
  std::lock_guard<std::mutex> lock(mu_);
  auto it = searches_.find(search_id);
  if (it == searches_.end()) return absl::NotFoundError(absl::StrCat("unknown search '", search_id, "'"));
  if (IsTerminal(it->second.search.state())) {
    return absl::FailedPreconditionError(absl::StrCat("search '", search_id, "' has ended"));
  }
  FinishLocked(it->second, state, now);
  return absl::OkStatus();
}

std::vector<std::string> SearchRegistry::ExpireTimeouts(const google::protobuf::Timestamp& now) {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::string> expired;
  for (auto& [id, record] : searches_) {
    const avs::v1::Search& s = record.search;
    if (IsTerminal(s.state()) || s.timeout_s() <= 0) continue;
    if (Seconds(now) - Seconds(s.start_time()) >= s.timeout_s()) {
      FinishLocked(record, avs::v1::SEARCH_STATE_TIMED_OUT, now);
      expired.push_back(id);
    }
  }
  return expired;
}

absl::StatusOr<WatchBatch> SearchRegistry::Wait(const std::string& search_id, uint64_t from_sequence,
                                                SteadyTime deadline) const {
  std::unique_lock<std::mutex> lock(mu_);
  auto it = searches_.find(search_id);
  if (it == searches_.end()) return absl::NotFoundError(absl::StrCat("unknown search '", search_id, "'"));
  const Record& record = it->second;  // map nodes are stable
  const uint64_t from = std::max<uint64_t>(from_sequence, 1);
  cv_.wait_until(lock, deadline, [&] { return record.events.size() >= from; });
  WatchBatch batch;
  for (uint64_t seq = from; seq <= record.events.size(); ++seq) batch.events.push_back(record.events[seq - 1]);
  // The terminal event is always the last one, and a batch runs to the end.
  batch.ended = IsTerminal(record.search.state());
  return batch;
}

std::string SearchRegistry::ActiveSearch(const std::string& robot_id) const {
  std::lock_guard<std::mutex> lock(mu_);
  for (const auto& [id, record] : searches_) {
    if (record.search.robot_id() == robot_id && !IsTerminal(record.search.state())) return id;
  }
  return "";
}

std::vector<avs::v1::Search> SearchRegistry::Running() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<avs::v1::Search> running;
  for (const auto& [id, record] : searches_) {
    if (!IsTerminal(record.search.state())) running.push_back(record.search);
  }
  return running;
}

}  // namespace avs::offboard::service
