// Reads MCAP files (https://mcap.dev/spec): the summary, the schemas and channels,
// and every message in log-time order, validating everything it touches.
//
// Two ways to open a file:
//  - kIndexed: the normal way for a finished file. Checks both magics, the Header,
//    the Footer, the summary CRC, the DataEnd that must precede the summary, every
//    summary record and every Summary Offset group, and the bounds of every Chunk
//    Index. Files without a summary (summary_start 0) are scanned linearly, still
//    strictly. Any problem is an error.
//  - kRecover: for a file whose writer died. Scans the data section from the start
//    and keeps every complete, valid record up to the first one that is cut short
//    or corrupt (recovery() says where and why); the summary is not used.
//
// Messages are read chunk by chunk: each chunk is checked (bounds, lengths, CRC of
// its records, every message inside its declared time range and on a known
// channel) when the cursor reaches it, and only chunks whose time ranges overlap
// the read position are held in memory. Verify() does a full consistency check of
// a finished file: data section CRC, every chunk, the message indexes after each
// chunk, and the summary (chunk indexes, statistics, schemas, channels) against
// what the data section actually holds.
//
// Errors are absl::Status (DataLoss for corrupt or truncated files, Unimplemented
// for compressed chunks, NotFound for a missing file) and read
// "<path>: offset <byte>: <what>". No input makes the reader crash, loop or
// allocate more than the file's size at once. A reader may be used from one thread
// at a time; cursors hold a reference to their reader.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <queue>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "onboard/recorder/mcap/mcap_records.h"

namespace avs::onboard::recorder::mcap {

enum class OpenMode { kIndexed, kRecover };

// Where a kRecover scan stopped.
struct RecoveryReport {
  // Bytes from the start of the file that held valid records (all of them were kept).
  uint64_t valid_bytes = 0;
  // OK if the scan reached a valid DataEnd; otherwise why it stopped at valid_bytes.
  absl::Status stop_reason;
  uint64_t chunks = 0;
  uint64_t messages = 0;
};

// One message; valid until the cursor that produced it advances.
struct MessageView {
  const Channel* channel = nullptr;
  const Schema* schema = nullptr;  // null if the channel has no schema
  uint32_t sequence = 0;
  uint64_t log_time = 0;      // nanoseconds
  uint64_t publish_time = 0;  // nanoseconds
  std::string_view data;
};

namespace internal {
class File;
// Where a chunk's records can be found: a Chunk record in the file, or (for messages
// written outside chunks) a buffer of Message records collected by the scan.
struct ChunkRef {
  uint64_t offset = 0;  // of the Chunk record (or of the first loose message)
  uint64_t length = 0;  // whole record
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  std::shared_ptr<const std::string> loose_messages;
};
}  // namespace internal

class McapReader;

// Iterates messages in log-time order (ties in file order).
class MessageCursor {
 public:
  explicit MessageCursor(const McapReader* reader);
  // True and `*out` filled, false at the end, or an error (the cursor is then done).
  absl::StatusOr<bool> Next(MessageView* out);

 private:
  struct Entry {
    uint64_t log_time;
    uint64_t chunk_offset;  // ties go in file order
    uint32_t index;         // position in the chunk
    uint32_t chunk;         // position in order_
    MessageRecord record;
    bool operator>(const Entry& o) const {
      if (log_time != o.log_time) return log_time > o.log_time;
      if (chunk_offset != o.chunk_offset) return chunk_offset > o.chunk_offset;
      return index > o.index;
    }
  };
  struct Loaded {
    std::shared_ptr<const std::string> buffer;
    size_t remaining = 0;
  };
  absl::Status LoadNextChunk();

  const McapReader* reader_;
  std::vector<size_t> order_;  // chunk refs by (start time, file offset)
  size_t next_chunk_ = 0;
  std::map<uint32_t, Loaded> loaded_;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> heap_;
  std::optional<uint32_t> released_;  // chunk of the message handed out last
  bool failed_ = false;
};

class McapReader {
 public:
  static absl::StatusOr<std::unique_ptr<McapReader>> Open(const std::string& path, OpenMode mode = OpenMode::kIndexed);
  ~McapReader();

  const std::string& path() const { return path_; }
  const Header& header() const { return header_; }
  const std::map<uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<uint16_t, Channel>& channels() const { return channels_; }
  // From the summary (kIndexed) or rebuilt by the scan.
  const std::vector<ChunkIndex>& chunk_indexes() const { return chunk_indexes_; }
  const std::optional<Statistics>& statistics() const { return statistics_; }
  // True if the summary section was read (kIndexed on a file that has one).
  bool indexed() const { return indexed_; }
  // kRecover only.
  const RecoveryReport& recovery() const { return recovery_; }

  // Metadata records (through the summary's Metadata Index when indexed).
  absl::StatusOr<std::vector<Metadata>> ReadMetadata() const;

  MessageCursor Messages() const { return MessageCursor(this); }
  // Calls `fn` for every message in log-time order; stops at the first error.
  absl::Status ForEachMessage(const std::function<absl::Status(const MessageView&)>& fn) const;

  // Full consistency check of a finished file (see the file comment).
  absl::Status Verify() const;

 private:
  friend class MessageCursor;
  struct ScanResult;
  explicit McapReader(std::string path);

  absl::Status OpenIndexed();
  absl::Status ReadSummary(const Footer& footer, uint64_t footer_offset);
  absl::Status OpenRecover();
  // Walks the data section from after the Header; fills `scan` with everything
  // valid before the first error, which it returns.
  absl::Status Scan(ScanResult* scan) const;
  void AdoptScan(ScanResult* scan);
  absl::Status ReadHeader();
  // Reads a chunk's records and the messages in it, checking it against `ref`.
  absl::Status LoadChunk(const internal::ChunkRef& ref, std::shared_ptr<const std::string>* buffer,
                         std::vector<MessageRecord>* messages) const;
  absl::Status Annotate(const absl::Status& s) const;

  std::string path_;
  std::unique_ptr<internal::File> file_;
  uint64_t header_end_ = 0;
  Header header_;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::vector<internal::ChunkRef> chunks_;
  std::vector<MetadataIndex> metadata_indexes_;
  std::vector<Metadata> scanned_metadata_;
  std::optional<Statistics> statistics_;
  std::optional<Footer> footer_;
  bool indexed_ = false;
  RecoveryReport recovery_;
};

}  // namespace avs::onboard::recorder::mcap
