// The onboard recorder (DESIGN.md §5 "Recorder"): every telemetry message the
// robot produces and every command it receives, written to MCAP files with their
// protobuf schemas embedded, so that recordings open in Foxglove and replay into
// tests.
//
// Record() is called from the non-RT threads (link thread, laser thread, ...) and
// is thread-safe. It serializes the message and hands it to a bounded queue; a
// writer thread owned by the Recorder does all file I/O, so a caller never waits
// for the disk. If the queue is full (the disk stalled for longer than the queue
// covers) the message is dropped and counted; the count is in stats() and in a
// Metadata record ("avs.recorder") written at the end of every file. The default
// queue (16384 messages, 64 MiB) holds minutes of the robot's normal telemetry.
//
// Recording does not depend on the server link at all: what the robot publishes
// while the link is down is recorded like anything else.
//
// Files are `<directory>/<prefix>-NNNN.mcap`, numbered on from the highest number
// already there (nothing is overwritten). A file is closed — summary and footer
// written — once it passes max_bytes, and the next message starts a new one; every
// file is self-contained (its own schemas, channels, index and statistics). The
// open chunk is written at least every flush_period_s, so a crash loses at most
// that much; such a file is read back with McapReader::Open(path, kRecover).
//
// Each (topic, message type) is one MCAP channel; its message sequence numbers
// count up across files, so a gap is visible. Log times are the caller's (robot
// clock, nanoseconds); publish_time is set to the log time.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/message.h"
#include "onboard/recorder/mcap/mcap_writer.h"

namespace avs::onboard::recorder {

// Topics the onboard process records (message type in brackets).
inline constexpr std::string_view kTelemetryTopic = "/telemetry";    // avs.v1.Telemetry, robot -> server
inline constexpr std::string_view kCommandTopic = "/commands";       // avs.v1.Command, server -> robot
inline constexpr std::string_view kAckTopic = "/acks";               // avs.v1.CommandAck
inline constexpr std::string_view kResultTopic = "/results";         // avs.v1.CommandResult
inline constexpr std::string_view kMapToOdomTopic = "/map_to_odom";  // avs.v1.Transform2D

struct RecorderOptions {
  // Where the files go; created if missing.
  std::string directory;
  // File name prefix: files are `<prefix>-NNNN.mcap`.
  std::string prefix = "avs";
  // A file is finished once its size passes this, bytes.
  uint64_t max_bytes = uint64_t{256} << 20;
  // Target chunk size, bytes (uncompressed records).
  uint64_t chunk_bytes = uint64_t{1} << 20;
  // Messages, and bytes of serialized messages, that may wait for the writer thread.
  size_t queue_capacity = 16384;
  uint64_t queue_capacity_bytes = uint64_t{64} << 20;
  // The open chunk is written to the file at least this often, seconds.
  double flush_period_s = 1.0;
  // fdatasync() on Flush() and when a file is finished.
  bool sync = true;
};

// InvalidArgument naming the field if `options` cannot work.
absl::Status ValidateRecorderOptions(const RecorderOptions& options);

struct RecorderStats {
  uint64_t recorded = 0;             // messages written to a file
  uint64_t dropped_queue_full = 0;   // Record() found the queue full
  uint64_t dropped_write_error = 0;  // lost to a failing file (see last_error)
  uint64_t dropped_closed = 0;       // Record() after Close()
  uint64_t queue_high_water = 0;     // most messages waiting at once
  uint64_t bytes = 0;                // size of all files written
  uint64_t files = 0;                // files started
  absl::Status last_error;           // latest I/O error, OK if none
};

class Recorder {
 public:
  // Validates the options, creates the directory and checks it is writable.
  // Nothing is written before the first message.
  static absl::StatusOr<std::unique_ptr<Recorder>> Create(RecorderOptions options);
  // Close()s.
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Starts the writer thread. Messages recorded before are kept in the queue.
  // Flush() and Close() start it too.
  void Start();

  // Queues `message` on `topic`; never blocks on I/O. False if it was dropped
  // (queue full, or the recorder closed). Thread-safe; not for the RT loop (it
  // allocates).
  bool Record(std::string_view topic, const google::protobuf::Message& message, uint64_t log_time_ns);

  // Waits until everything recorded before the call is in the current file and
  // that file is complete on disk (summary and footer written, synced), so that
  // any MCAP tool can open it; recording then carries on in the same file. Returns
  // the latest write error, if any. Thread-safe; blocks (not for the RT loop).
  absl::Status Flush();

  // Writes everything queued, finishes the current file and stops the writer
  // thread. Idempotent. Returns the first write error of the session, if any.
  absl::Status Close();

  RecorderStats stats() const;
  // Paths of the files started so far, oldest first.
  std::vector<std::string> files() const;
  const RecorderOptions& options() const { return options_; }

 private:
  struct Item {
    std::string topic;
    const google::protobuf::Descriptor* descriptor = nullptr;
    std::string data;
    uint64_t log_time_ns = 0;
  };
  struct ChannelKey {
    std::string topic;
    const google::protobuf::Descriptor* descriptor;
    auto operator<=>(const ChannelKey&) const = default;
  };

  Recorder(RecorderOptions options, uint32_t first_index);
  void Run();
  void Write(const Item& item);
  absl::Status OpenNextFile();
  void FinishFile();
  void NoteError(const absl::Status& s);
  // The writer's current file size plus the finished files' sizes.
  void UpdateBytes();

  const RecorderOptions options_;

  std::mutex close_mu_;              // serializes Close()
  mutable std::mutex mu_;            // guards the fields down to `first_error_`
  std::condition_variable wake_;     // the writer: work, flush, stop
  std::condition_variable flushed_;  // Flush() callers
  std::deque<Item> queue_;
  uint64_t queued_bytes_ = 0;
  uint64_t flush_requested_ = 0;  // generation counters
  uint64_t flush_done_ = 0;
  absl::Status flush_status_;
  bool started_ = false;
  bool stopping_ = false;
  bool closed_ = false;
  std::vector<std::string> files_;
  absl::Status last_error_;
  absl::Status first_error_;

  std::atomic<uint64_t> recorded_{0};
  std::atomic<uint64_t> dropped_queue_full_{0};
  std::atomic<uint64_t> dropped_write_error_{0};
  std::atomic<uint64_t> dropped_closed_{0};
  std::atomic<uint64_t> queue_high_water_{0};
  std::atomic<uint64_t> bytes_{0};

  std::thread thread_;

  // Writer thread only.
  std::unique_ptr<mcap::McapWriter> writer_;
  uint32_t next_index_;
  uint64_t finished_bytes_ = 0;
  uint64_t dropped_reported_ = 0;  // drops already reported in an earlier file's metadata
  std::map<const google::protobuf::Descriptor*, std::string> schema_data_;  // FileDescriptorSets, all files
  std::map<const google::protobuf::Descriptor*, uint16_t> file_schemas_;    // current file's schema ids
  std::map<ChannelKey, uint16_t> file_channels_;                            // current file's channel ids
  std::map<ChannelKey, uint32_t> sequences_;                                // next sequence per channel
  std::chrono::steady_clock::time_point retry_after_{};
};

// The recording files `<prefix>-NNNN.mcap` in `directory`, in number order.
std::vector<std::string> ListRecordingFiles(const std::string& directory, const std::string& prefix);

}  // namespace avs::onboard::recorder
