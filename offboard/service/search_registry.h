// Search records and their event histories, for SearchService.
//
// A search is created for a connected robot, runs until it is found, exhausted,
// cancelled, timed out or failed, and keeps its full event history so a watcher
// that joins late (or reconnects) replays it from any sequence number. The
// executive (offboard/executive) drives searches through `Append`/`Finish`; this
// registry only keeps state and wakes watchers.
//
// Thread-safe. Time comes in as arguments (server wall time at the service edge).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "avs/v1/search.pb.h"
#include "offboard/service/session_registry.h"

namespace avs::offboard::service {

// True for FOUND, EXHAUSTED, CANCELLED, TIMED_OUT and FAILED.
bool IsTerminal(avs::v1::SearchState state);

struct WatchBatch {
  std::vector<avs::v1::SearchEvent> events;  // sequence >= the requested one, in order
  bool ended = false;                         // the search is over and `events` holds its last event
};

class SearchRegistry {
 public:
  // Creates a RUNNING search. FAILED_PRECONDITION if the robot already runs one.
  absl::StatusOr<avs::v1::Search> Start(const avs::v1::StartSearchRequest& request,
                                        const google::protobuf::Timestamp& now);
  absl::StatusOr<avs::v1::Search> Get(const std::string& search_id) const;
  // Ends a running search as CANCELLED; an ended search is returned unchanged.
  absl::StatusOr<avs::v1::Search> Cancel(const std::string& search_id, const google::protobuf::Timestamp& now);
  // Appends an event (its sequence, stamp and search id are filled in).
  absl::Status Append(const std::string& search_id, avs::v1::SearchEvent event,
                      const google::protobuf::Timestamp& now);
  // Ends a running search in a terminal `state`.
  absl::Status Finish(const std::string& search_id, avs::v1::SearchState state,
                      const google::protobuf::Timestamp& now);
  // The executive's progress figures (Search.trajectory_m, views, decisions) and, on
  // FOUND, the detection; ignored once the search has ended, except `found`.
  absl::Status SetProgress(const std::string& search_id, double trajectory_m, uint32_t views, uint32_t decisions,
                           const avs::v1::Detection* found = nullptr);
  // Ends every running search whose time limit has passed; returns their ids.
  std::vector<std::string> ExpireTimeouts(const google::protobuf::Timestamp& now);
  // Events with sequence >= `from_sequence`; waits until `deadline` if there are none.
  absl::StatusOr<WatchBatch> Wait(const std::string& search_id, uint64_t from_sequence, SteadyTime deadline) const;
  // The running search of a robot, if any.
  std::string ActiveSearch(const std::string& robot_id) const;
  // Running searches.
  std::vector<avs::v1::Search> Running() const;

 private:
  struct Record {
    avs::v1::Search search;
    std::vector<avs::v1::SearchEvent> events;
  };
  void AppendLocked(Record& record, avs::v1::SearchEvent event, const google::protobuf::Timestamp& now);
  void FinishLocked(Record& record, avs::v1::SearchState state, const google::protobuf::Timestamp& now);

  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  std::map<std::string, Record> searches_;
  uint64_t next_id_ = 1;
};

}  // namespace avs::offboard::service
