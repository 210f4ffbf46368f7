#include "onboard/recorder/mcap/mcap_reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <limits>
#include <numeric>
#include <set>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "onboard/common/status_macros.h"
#include "onboard/recorder/mcap/crc32.h"

namespace avs::onboard::recorder::mcap {
namespace internal {

// A read-only file read with pread(2); every read is bounds-checked against its size.
class File {
 public:
  static absl::StatusOr<std::unique_ptr<File>> Open(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
      const int e = errno;
      return absl::ErrnoToStatus(e, absl::StrCat("cannot open ", path));
    }
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd);
      return absl::InvalidArgumentError(absl::StrCat(path, " is not a regular file"));
    }
    return std::unique_ptr<File>(new File(fd, static_cast<uint64_t>(st.st_size)));
  }
  ~File() { ::close(fd_); }

  uint64_t size() const { return size_; }

  absl::StatusOr<std::string> Read(uint64_t offset, uint64_t n) const {
    if (offset > size_ || n > size_ - offset) {
      return absl::DataLossError(absl::StrCat("offset ", offset, ": need ", n, " bytes but the file ends after ", size_,
                                              " bytes (truncated?)"));
    }
    std::string out(n, '\0');
    uint64_t done = 0;
    while (done < n) {
      const ssize_t r = ::pread(fd_, out.data() + done, n - done, static_cast<off_t>(offset + done));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) {
        const int e = r < 0 ? errno : EIO;
        return absl::ErrnoToStatus(e, absl::StrCat("offset ", offset + done, ": read failed"));
      }
      done += static_cast<uint64_t>(r);
    }
    return out;
  }

 private:
  File(int fd, uint64_t size) : fd_(fd), size_(size) {}
  int fd_;
  uint64_t size_;
};

}  // namespace internal

namespace {

using internal::ChunkRef;

absl::Status DataLossAt(uint64_t offset, const std::string& what) {
  return absl::DataLossError(absl::StrCat("offset ", offset, ": ", what));
}

std::string Hex(uint32_t v) { return absl::StrFormat("0x%08x", v); }

struct Prefix {
  uint8_t opcode = 0;
  uint64_t length = 0;
};

Prefix DecodePrefix(std::string_view nine) {
  ByteReader r(nine, 0);
  Prefix p;
  (void)r.U8("opcode", &p.opcode);
  (void)r.U64("length", &p.length);
  return p;
}

// One table of records keyed by id (schemas or channels) being checked: `known`
// holds what was accepted before, `added` (if any) collects new entries; without
// `added`, new ids are errors.
template <typename T>
struct Table {
  const std::map<uint16_t, T>* known;
  std::map<uint16_t, T>* added = nullptr;

  const T* Find(uint16_t id) const {
    if (auto it = known->find(id); it != known->end()) return &it->second;
    if (added == nullptr) return nullptr;
    auto it = added->find(id);
    return it == added->end() ? nullptr : &it->second;
  }

  // `what` names the record in errors, e.g. "Schema 3 ('avs.v1.Telemetry')".
  absl::Status Accept(T record, uint64_t offset, const std::string& what) {
    if (const T* old = Find(record.id)) {
      if (*old == record) return absl::OkStatus();
      return DataLossAt(offset, absl::StrCat(what, " differs from an earlier record with the same id"));
    }
    if (added == nullptr) return DataLossAt(offset, absl::StrCat(what, " is missing from the summary"));
    const uint16_t id = record.id;
    added->emplace(id, std::move(record));
    return absl::OkStatus();
  }
};

struct Tables {
  Table<Schema> schemas;
  Table<Channel> channels;

  const Channel* FindChannel(uint16_t id) const { return channels.Find(id); }

  absl::Status AcceptSchema(Schema schema, uint64_t offset) {
    if (schema.id == 0) return absl::OkStatus();  // invalid by the spec; ignored
    const std::string what = absl::StrCat("Schema ", schema.id, " ('", schema.name, "')");
    return schemas.Accept(std::move(schema), offset, what);
  }

  absl::Status AcceptChannel(Channel channel, uint64_t offset) {
    const std::string what = absl::StrCat("Channel ", channel.id, " ('", channel.topic, "')");
    if (channel.schema_id != 0 && schemas.Find(channel.schema_id) == nullptr) {
      return DataLossAt(offset, absl::StrCat(what, " refers to unknown schema ", channel.schema_id));
    }
    return channels.Accept(std::move(channel), offset, what);
  }
};

// Decodes a Chunk record's content found at `content_offset`, checks its records'
// size and CRC, and walks them: Schema and Channel records go through `tables`,
// Message records (which must be on a known channel and inside the chunk's time
// range) are appended to `messages` as views into `content`.
absl::Status ParseChunkContent(std::string_view content, uint64_t content_offset, Tables* tables, ChunkRecord* chunk,
                               std::vector<MessageRecord>* messages, std::vector<uint64_t>* message_offsets) {
  const uint64_t record_offset = content_offset - kRecordPrefixBytes;
  AVS_ASSIGN_OR_RETURN(*chunk, ParseChunk(content, content_offset));
  const uint64_t records_offset = content_offset + static_cast<uint64_t>(chunk->records.data() - content.data());
  if (!chunk->compression.empty()) {
    return absl::UnimplementedError(absl::StrCat("offset ", record_offset, ": chunk compression '", chunk->compression,
                                                 "' is not supported (only uncompressed chunks)"));
  }
  if (chunk->uncompressed_size != chunk->records.size()) {
    return DataLossAt(record_offset, absl::StrCat("chunk says its records are ", chunk->uncompressed_size,
                                                  " bytes uncompressed but holds ", chunk->records.size()));
  }
  if (chunk->uncompressed_crc != 0) {
    const uint32_t crc = Crc32::Of(chunk->records);
    if (crc != chunk->uncompressed_crc) {
      return DataLossAt(record_offset, absl::StrCat("chunk CRC mismatch: the ", chunk->records.size(),
                                                    " record bytes at offset ", records_offset, " hash to ", Hex(crc),
                                                    ", the chunk says ", Hex(chunk->uncompressed_crc)));
    }
  }
  RecordWalker walker(chunk->records, records_offset);
  RecordView rec;
  while (true) {
    AVS_ASSIGN_OR_RETURN(const bool more, walker.Next(&rec));
    if (!more) break;
    switch (static_cast<Opcode>(rec.opcode)) {
      case Opcode::kSchema: {
        AVS_ASSIGN_OR_RETURN(Schema s, ParseSchema(rec.content, rec.content_offset()));
        AVS_RETURN_IF_ERROR(tables->AcceptSchema(std::move(s), rec.offset));
        break;
      }
      case Opcode::kChannel: {
        AVS_ASSIGN_OR_RETURN(Channel c, ParseChannel(rec.content, rec.content_offset()));
        AVS_RETURN_IF_ERROR(tables->AcceptChannel(std::move(c), rec.offset));
        break;
      }
      case Opcode::kMessage: {
        AVS_ASSIGN_OR_RETURN(MessageRecord m, ParseMessage(rec.content, rec.content_offset()));
        if (tables->FindChannel(m.channel_id) == nullptr) {
          return DataLossAt(rec.offset, absl::StrCat("message on unknown channel ", m.channel_id));
        }
        if (m.log_time < chunk->message_start_time || m.log_time > chunk->message_end_time) {
          return DataLossAt(rec.offset,
                            absl::StrCat("message log_time ", m.log_time, " lies outside its chunk's range [",
                                         chunk->message_start_time, ", ", chunk->message_end_time, "]"));
        }
        messages->push_back(m);
        if (message_offsets != nullptr) message_offsets->push_back(rec.offset - records_offset);
        break;
      }
      default:
        if (rec.opcode <= static_cast<uint8_t>(Opcode::kDataEnd)) {
          return DataLossAt(rec.offset, absl::StrCat(OpcodeName(rec.opcode), " record not allowed inside a chunk"));
        }
        break;  // unknown opcodes (extensions) are skipped
    }
  }
  return absl::OkStatus();
}

}  // namespace

// What a linear scan of the data section found.
struct McapReader::ScanResult {
  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  std::vector<ChunkRef> chunks;
  std::vector<ChunkIndex> chunk_indexes;  // one per real chunk, as found
  // Per real chunk: earliest and latest message log_time actually in it (none if empty).
  std::vector<std::optional<std::pair<uint64_t, uint64_t>>> chunk_times;
  std::vector<Metadata> metadata;
  std::vector<MetadataIndex> metadata_indexes;
  Statistics stats;  // counted (message, per-channel, times, chunks, attachments, metadata)
  uint64_t valid_end = 0;
  std::optional<uint64_t> data_end_offset;
};

McapReader::McapReader(std::string path) : path_(std::move(path)) {}
McapReader::~McapReader() = default;

absl::Status McapReader::Annotate(const absl::Status& s) const {
  if (s.ok()) return s;
  return absl::Status(s.code(), absl::StrCat(path_, ": ", s.message()));
}

absl::StatusOr<std::unique_ptr<McapReader>> McapReader::Open(const std::string& path, OpenMode mode) {
  std::unique_ptr<McapReader> reader(new McapReader(path));
  AVS_ASSIGN_OR_RETURN(reader->file_, internal::File::Open(path));
  const absl::Status s = mode == OpenMode::kIndexed ? reader->OpenIndexed() : reader->OpenRecover();
  if (!s.ok()) return reader->Annotate(s);
  return reader;
}

absl::Status McapReader::ReadHeader() {
  const uint64_t size = file_->size();
  if (size < kMagic.size() + kRecordPrefixBytes) {
    return DataLossAt(0, absl::StrCat("file of ", size, " bytes is too short to hold the MCAP magic and Header"));
  }
  AVS_ASSIGN_OR_RETURN(const std::string start, file_->Read(0, kMagic.size() + kRecordPrefixBytes));
  if (std::string_view(start).substr(0, kMagic.size()) != kMagic) {
    return DataLossAt(0, "not an MCAP file (bad leading magic)");
  }
  const Prefix p = DecodePrefix(std::string_view(start).substr(kMagic.size()));
  if (p.opcode != static_cast<uint8_t>(Opcode::kHeader)) {
    return DataLossAt(kMagic.size(), absl::StrCat("expected a Header record, found ", OpcodeName(p.opcode)));
  }
  const uint64_t content_offset = kMagic.size() + kRecordPrefixBytes;
  if (p.length > size - content_offset) {
    return DataLossAt(kMagic.size(),
                      absl::StrCat("Header record of ", p.length, " bytes runs past the end of the file"));
  }
  AVS_ASSIGN_OR_RETURN(const std::string content, file_->Read(content_offset, p.length));
  AVS_ASSIGN_OR_RETURN(header_, ParseHeader(content, content_offset));
  header_end_ = content_offset + p.length;
  return absl::OkStatus();
}

absl::Status McapReader::OpenIndexed() {
  AVS_RETURN_IF_ERROR(ReadHeader());
  const uint64_t size = file_->size();
  const uint64_t tail = kFooterRecordBytes + kMagic.size();
  if (size < header_end_ + tail) {
    return DataLossAt(header_end_,
                      absl::StrCat("file of ", size, " bytes has no room for a Footer and trailing magic; ",
                                   "it is truncated or still being written (open it with kRecover)"));
  }
  const uint64_t footer_offset = size - tail;
  AVS_ASSIGN_OR_RETURN(const std::string end, file_->Read(footer_offset, tail));
  if (std::string_view(end).substr(kFooterRecordBytes) != kMagic) {
    return DataLossAt(size - kMagic.size(),
                      "no trailing magic: the file is truncated or still being written "
                      "(open it with kRecover)");
  }
  const Prefix p = DecodePrefix(end);
  if (p.opcode != static_cast<uint8_t>(Opcode::kFooter) || p.length != kFooterRecordBytes - kRecordPrefixBytes) {
    return DataLossAt(footer_offset, absl::StrCat("expected a Footer record of 20 bytes, found ", OpcodeName(p.opcode),
                                                  " of ", p.length));
  }
  AVS_ASSIGN_OR_RETURN(const Footer footer, ParseFooter(std::string_view(end).substr(kRecordPrefixBytes, p.length),
                                                        footer_offset + kRecordPrefixBytes));
  footer_ = footer;
  if (footer.summary_start == 0) {
    // No summary: the data section is the only source, read strictly.
    ScanResult scan;
    AVS_RETURN_IF_ERROR(Scan(&scan));
    AdoptScan(&scan);
    return absl::OkStatus();
  }
  return ReadSummary(footer, footer_offset);
}

absl::Status McapReader::ReadSummary(const Footer& footer, uint64_t footer_offset) {
  const uint64_t footer_field_offset = footer_offset + kRecordPrefixBytes;
  if (footer.summary_start < header_end_ + kDataEndRecordBytes || footer.summary_start > footer_offset) {
    return DataLossAt(footer_field_offset, absl::StrCat("Footer.summary_start ", footer.summary_start, " is outside [",
                                                        header_end_ + kDataEndRecordBytes, ", ", footer_offset, "]"));
  }
  uint64_t summary_end = footer_offset;
  if (footer.summary_offset_start != 0) {
    if (footer.summary_offset_start < footer.summary_start || footer.summary_offset_start > footer_offset) {
      return DataLossAt(footer_field_offset + 8,
                        absl::StrCat("Footer.summary_offset_start ", footer.summary_offset_start, " is outside [",
                                     footer.summary_start, ", ", footer_offset, "]"));
    }
    summary_end = footer.summary_offset_start;
  }
  const uint64_t data_end_offset = footer.summary_start - kDataEndRecordBytes;
  AVS_ASSIGN_OR_RETURN(const std::string bytes,
                       file_->Read(data_end_offset, footer_offset + kFooterRecordBytes - data_end_offset));
  const std::string_view all(bytes);
  const Prefix de = DecodePrefix(all);
  if (de.opcode != static_cast<uint8_t>(Opcode::kDataEnd) || de.length != 4) {
    return DataLossAt(data_end_offset, absl::StrCat("expected the DataEnd record right before the summary, found ",
                                                    OpcodeName(de.opcode), " of ", de.length, " bytes"));
  }
  if (footer.summary_crc != 0) {
    // From the summary start through the footer's summary_offset_start field.
    const uint64_t n = footer_offset + kRecordPrefixBytes + 16 - footer.summary_start;
    const uint32_t crc = Crc32::Of(all.substr(kDataEndRecordBytes, n));
    if (crc != footer.summary_crc) {
      return DataLossAt(footer.summary_start, absl::StrCat("summary CRC mismatch: bytes [", footer.summary_start, ", ",
                                                           footer.summary_start + n, ") hash to ", Hex(crc),
                                                           ", the footer says ", Hex(footer.summary_crc)));
    }
  }

  std::map<uint64_t, uint8_t> record_opcodes;  // offset -> opcode of each summary record
  Tables tables{{&schemas_, &schemas_}, {&channels_, &channels_}};
  std::vector<Channel> channels;
  RecordWalker walker(all.substr(kDataEndRecordBytes, summary_end - footer.summary_start), footer.summary_start);
  RecordView rec;
  while (true) {
    AVS_ASSIGN_OR_RETURN(const bool more, walker.Next(&rec));
    if (!more) break;
    record_opcodes[rec.offset] = rec.opcode;
    switch (static_cast<Opcode>(rec.opcode)) {
      case Opcode::kSchema: {
        AVS_ASSIGN_OR_RETURN(Schema s, ParseSchema(rec.content, rec.content_offset()));
        AVS_RETURN_IF_ERROR(tables.AcceptSchema(std::move(s), rec.offset));
        break;
      }
      case Opcode::kChannel: {
        // Checked once all schemas are known (groups may come in any order).
        AVS_ASSIGN_OR_RETURN(Channel c, ParseChannel(rec.content, rec.content_offset()));
        channels.push_back(std::move(c));
        break;
      }
      case Opcode::kChunkIndex: {
        AVS_ASSIGN_OR_RETURN(ChunkIndex c, ParseChunkIndex(rec.content, rec.content_offset()));
        const uint64_t min_chunk = kRecordPrefixBytes + 8 + 8 + 8 + 4 + 4 + 8;
        if (c.chunk_start_offset < header_end_ || c.chunk_length < min_chunk ||
            c.chunk_start_offset > data_end_offset || c.chunk_length > data_end_offset - c.chunk_start_offset) {
          return DataLossAt(rec.offset,
                            absl::StrCat("ChunkIndex points at [", c.chunk_start_offset, ", +", c.chunk_length,
                                         "), outside the data section [", header_end_, ", ", data_end_offset, ")"));
        }
        const uint64_t chunk_end = c.chunk_start_offset + c.chunk_length;
        if (c.message_index_length > data_end_offset - chunk_end) {
          return DataLossAt(rec.offset, "ChunkIndex.message_index_length runs past the data section");
        }
        for (const auto& [channel_id, offset] : c.message_index_offsets) {
          if (offset < chunk_end || offset >= chunk_end + c.message_index_length) {
            return DataLossAt(
                rec.offset, absl::StrCat("ChunkIndex: message index of channel ", channel_id, " at ", offset,
                                         " lies outside [", chunk_end, ", ", chunk_end + c.message_index_length, ")"));
          }
        }
        if (c.message_start_time > c.message_end_time) {
          return DataLossAt(rec.offset, "ChunkIndex: message_start_time after message_end_time");
        }
        chunk_indexes_.push_back(std::move(c));
        break;
      }
      case Opcode::kMetadataIndex: {
        AVS_ASSIGN_OR_RETURN(MetadataIndex m, ParseMetadataIndex(rec.content, rec.content_offset()));
        if (m.offset < header_end_ || m.length < kRecordPrefixBytes || m.offset > data_end_offset ||
            m.length > data_end_offset - m.offset) {
          return DataLossAt(rec.offset, "MetadataIndex points outside the data section");
        }
        metadata_indexes_.push_back(std::move(m));
        break;
      }
      case Opcode::kAttachmentIndex:
        AVS_RETURN_IF_ERROR(ParseAttachmentIndex(rec.content, rec.content_offset()).status());
        break;
      case Opcode::kStatistics: {
        if (statistics_.has_value()) return DataLossAt(rec.offset, "second Statistics record in the summary");
        AVS_ASSIGN_OR_RETURN(statistics_, ParseStatistics(rec.content, rec.content_offset()));
        break;
      }
      default:
        if (rec.opcode <= static_cast<uint8_t>(Opcode::kDataEnd)) {
          return DataLossAt(rec.offset,
                            absl::StrCat(OpcodeName(rec.opcode), " record not allowed in the summary section"));
        }
        break;
    }
  }
  for (Channel& c : channels) {
    // Offsets are not kept per channel; name the summary start.
    AVS_RETURN_IF_ERROR(tables.AcceptChannel(std::move(c), footer.summary_start));
  }
  for (const ChunkIndex& c : chunk_indexes_) {
    for (const auto& [channel_id, offset] : c.message_index_offsets) {
      if (!channels_.contains(channel_id)) {
        return DataLossAt(footer.summary_start,
                          absl::StrCat("ChunkIndex of the chunk at ", c.chunk_start_offset, " names channel ",
                                       channel_id, ", which the summary does not hold"));
      }
    }
  }

  // Summary Offset groups must cover whole runs of records with their opcode.
  if (footer.summary_offset_start != 0) {
    RecordWalker offsets(
        all.substr(kDataEndRecordBytes + (summary_end - footer.summary_start), footer_offset - summary_end),
        summary_end);
    while (true) {
      AVS_ASSIGN_OR_RETURN(const bool more, offsets.Next(&rec));
      if (!more) break;
      if (rec.opcode != static_cast<uint8_t>(Opcode::kSummaryOffset)) {
        return DataLossAt(rec.offset, absl::StrCat(OpcodeName(rec.opcode), " record in the summary offset section"));
      }
      AVS_ASSIGN_OR_RETURN(const SummaryOffset g, ParseSummaryOffset(rec.content, rec.content_offset()));
      const uint64_t g_end = g.group_start + g.group_length;
      auto it = record_opcodes.find(g.group_start);
      bool ok = it != record_opcodes.end() && g.group_length > 0 && g.group_length <= summary_end - g.group_start;
      for (; ok && it != record_opcodes.end() && it->first < g_end; ++it) ok = it->second == g.group_opcode;
      ok = ok && (it == record_opcodes.end() ? g_end == summary_end : it->first == g_end);
      if (!ok) {
        return DataLossAt(rec.offset,
                          absl::StrCat("SummaryOffset for ", OpcodeName(g.group_opcode), " [", g.group_start, ", +",
                                       g.group_length, ") does not span a run of such records in the summary"));
      }
    }
  }

  indexed_ = true;
  for (const ChunkIndex& c : chunk_indexes_) {
    chunks_.push_back(
        ChunkRef{c.chunk_start_offset, c.chunk_length, c.message_start_time, c.message_end_time, nullptr});
  }
  if (chunk_indexes_.empty() && statistics_.has_value() && statistics_->message_count > 0) {
    // Messages outside chunks are not indexed: find them with a scan.
    ScanResult scan;
    AVS_RETURN_IF_ERROR(Scan(&scan));
    chunks_ = std::move(scan.chunks);
  }
  return absl::OkStatus();
}

absl::Status McapReader::OpenRecover() {
  AVS_RETURN_IF_ERROR(ReadHeader());
  ScanResult scan;
  recovery_.stop_reason = Annotate(Scan(&scan));
  recovery_.valid_bytes = scan.valid_end;
  recovery_.chunks = scan.chunk_indexes.size();
  recovery_.messages = scan.stats.message_count;
  AdoptScan(&scan);
  return absl::OkStatus();
}

void McapReader::AdoptScan(ScanResult* scan) {
  schemas_ = std::move(scan->schemas);
  channels_ = std::move(scan->channels);
  chunks_ = std::move(scan->chunks);
  chunk_indexes_ = std::move(scan->chunk_indexes);
  scanned_metadata_ = std::move(scan->metadata);
  metadata_indexes_ = std::move(scan->metadata_indexes);
}

absl::Status McapReader::Scan(ScanResult* scan) const {
  const uint64_t size = file_->size();
  Crc32 crc;
  {
    AVS_ASSIGN_OR_RETURN(const std::string start, file_->Read(0, header_end_));
    crc.Update(start);
  }
  Tables tables{{&scan->schemas, &scan->schemas}, {&scan->channels, &scan->channels}};
  uint64_t pos = header_end_;
  scan->valid_end = pos;

  // Messages outside chunks, gathered into in-memory pseudo-chunks.
  std::shared_ptr<std::string> loose;
  auto close_loose = [&] {
    if (loose != nullptr) scan->chunks.back().loose_messages = std::move(loose);
    loose = nullptr;
  };
  // Message indexes expected after the last chunk, per channel (sorted entries).
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> expected_indexes;
  bool after_chunk = false;
  std::set<uint16_t> indexed_channels;

  auto count_message = [&](const MessageRecord& m) {
    Statistics& st = scan->stats;
    if (st.message_count == 0) st.message_start_time = st.message_end_time = m.log_time;
    st.message_start_time = std::min(st.message_start_time, m.log_time);
    st.message_end_time = std::max(st.message_end_time, m.log_time);
    ++st.message_count;
    ++st.channel_message_counts[m.channel_id];
  };

  while (true) {
    if (pos == size) {
      close_loose();
      return DataLossAt(pos, "the file ends without a DataEnd record (truncated: the writer did not finish)");
    }
    if (size - pos < kRecordPrefixBytes) {
      close_loose();
      return DataLossAt(pos, absl::StrCat("truncated record prefix (", size - pos, " of 9 bytes)"));
    }
    AVS_ASSIGN_OR_RETURN(const std::string prefix_bytes, file_->Read(pos, kRecordPrefixBytes));
    const Prefix p = DecodePrefix(prefix_bytes);
    if (p.length > size - pos - kRecordPrefixBytes) {
      close_loose();
      return DataLossAt(
          pos, absl::StrCat(OpcodeName(p.opcode), " record of ", p.length, " bytes runs past the end of the file (",
                            size - pos - kRecordPrefixBytes, " bytes left; truncated?)"));
    }
    const uint64_t content_offset = pos + kRecordPrefixBytes;
    AVS_ASSIGN_OR_RETURN(const std::string content, file_->Read(content_offset, p.length));
    const Opcode op = static_cast<Opcode>(p.opcode);
    if (op != Opcode::kMessage) close_loose();
    if (op != Opcode::kMessageIndex) after_chunk = false;

    switch (op) {
      case Opcode::kDataEnd: {
        AVS_ASSIGN_OR_RETURN(const uint32_t stored, ParseDataEnd(content, content_offset));
        if (stored != 0 && stored != crc.value()) {
          return DataLossAt(pos, absl::StrCat("data section CRC mismatch: bytes [0, ", pos, ") hash to ",
                                              Hex(crc.value()), ", DataEnd says ", Hex(stored)));
        }
        scan->data_end_offset = pos;
        scan->valid_end = content_offset + p.length;
        scan->stats.chunk_count = static_cast<uint32_t>(scan->chunk_indexes.size());
        scan->stats.metadata_count = static_cast<uint32_t>(scan->metadata.size());
        scan->stats.schema_count = static_cast<uint16_t>(scan->schemas.size());
        scan->stats.channel_count = static_cast<uint32_t>(scan->channels.size());
        return absl::OkStatus();
      }
      case Opcode::kSchema: {
        AVS_ASSIGN_OR_RETURN(Schema s, ParseSchema(content, content_offset));
        AVS_RETURN_IF_ERROR(tables.AcceptSchema(std::move(s), pos));
        break;
      }
      case Opcode::kChannel: {
        AVS_ASSIGN_OR_RETURN(Channel c, ParseChannel(content, content_offset));
        AVS_RETURN_IF_ERROR(tables.AcceptChannel(std::move(c), pos));
        break;
      }
      case Opcode::kMessage: {
        AVS_ASSIGN_OR_RETURN(const MessageRecord m, ParseMessage(content, content_offset));
        if (tables.FindChannel(m.channel_id) == nullptr) {
          return DataLossAt(pos,
                            absl::StrCat("message on channel ", m.channel_id, ", which no earlier Channel defines"));
        }
        if (loose == nullptr) {
          loose = std::make_shared<std::string>();
          scan->chunks.push_back(ChunkRef{pos, 0, m.log_time, m.log_time, nullptr});
        }
        loose->append(prefix_bytes);
        loose->append(content);
        ChunkRef& ref = scan->chunks.back();
        ref.message_start_time = std::min(ref.message_start_time, m.log_time);
        ref.message_end_time = std::max(ref.message_end_time, m.log_time);
        count_message(m);
        break;
      }
      case Opcode::kChunk: {
        std::map<uint16_t, Schema> added_schemas;
        std::map<uint16_t, Channel> added_channels;
        Tables chunk_tables{{&scan->schemas, &added_schemas}, {&scan->channels, &added_channels}};
        ChunkRecord chunk;
        std::vector<MessageRecord> messages;
        std::vector<uint64_t> offsets;
        AVS_RETURN_IF_ERROR(ParseChunkContent(content, content_offset, &chunk_tables, &chunk, &messages, &offsets));
        scan->schemas.merge(added_schemas);
        scan->channels.merge(added_channels);
        expected_indexes.clear();
        indexed_channels.clear();
        std::optional<std::pair<uint64_t, uint64_t>> times;
        for (size_t i = 0; i < messages.size(); ++i) {
          const uint64_t t = messages[i].log_time;
          expected_indexes[messages[i].channel_id].emplace_back(t, offsets[i]);
          times = times ? std::pair{std::min(times->first, t), std::max(times->second, t)} : std::pair{t, t};
          count_message(messages[i]);
        }
        for (auto& [id, entries] : expected_indexes) std::sort(entries.begin(), entries.end());
        ChunkIndex index;
        index.message_start_time = chunk.message_start_time;
        index.message_end_time = chunk.message_end_time;
        index.chunk_start_offset = pos;
        index.chunk_length = kRecordPrefixBytes + p.length;
        index.compression = chunk.compression;
        index.compressed_size = chunk.records.size();
        index.uncompressed_size = chunk.uncompressed_size;
        scan->chunk_indexes.push_back(std::move(index));
        scan->chunk_times.push_back(times);
        scan->chunks.push_back(
            ChunkRef{pos, kRecordPrefixBytes + p.length, chunk.message_start_time, chunk.message_end_time, nullptr});
        after_chunk = true;
        break;
      }
      case Opcode::kMessageIndex: {
        if (!after_chunk) return DataLossAt(pos, "MessageIndex record that does not follow a chunk");
        AVS_ASSIGN_OR_RETURN(MessageIndex mi, ParseMessageIndex(content, content_offset));
        std::sort(mi.entries.begin(), mi.entries.end());
        auto it = expected_indexes.find(mi.channel_id);
        const bool duplicate = !indexed_channels.insert(mi.channel_id).second;
        if (duplicate || it == expected_indexes.end() || it->second != mi.entries) {
          return DataLossAt(pos, absl::StrCat("MessageIndex for channel ", mi.channel_id,
                                              duplicate ? " appears twice after its chunk"
                                                        : " does not match the messages of the chunk before it"));
        }
        ChunkIndex& index = scan->chunk_indexes.back();
        index.message_index_offsets[mi.channel_id] = pos;
        index.message_index_length += kRecordPrefixBytes + p.length;
        after_chunk = true;
        break;
      }
      case Opcode::kMetadata: {
        AVS_ASSIGN_OR_RETURN(Metadata m, ParseMetadata(content, content_offset));
        scan->metadata_indexes.push_back(MetadataIndex{pos, kRecordPrefixBytes + p.length, m.name});
        scan->metadata.push_back(std::move(m));
        break;
      }
      case Opcode::kAttachment:
        ++scan->stats.attachment_count;  // contents are not interpreted
        break;
      case Opcode::kHeader:
      case Opcode::kFooter:
      case Opcode::kChunkIndex:
      case Opcode::kAttachmentIndex:
      case Opcode::kStatistics:
      case Opcode::kMetadataIndex:
      case Opcode::kSummaryOffset:
        return DataLossAt(pos, absl::StrCat(OpcodeName(p.opcode), " record not allowed in the data section"));
      default:
        break;  // unknown opcodes (extensions) are skipped
    }
    crc.Update(prefix_bytes);
    crc.Update(content);
    pos = content_offset + p.length;
    scan->valid_end = pos;
  }
}

absl::Status McapReader::LoadChunk(const ChunkRef& ref, std::shared_ptr<const std::string>* buffer,
                                   std::vector<MessageRecord>* messages) const {
  Tables tables{{&schemas_}, {&channels_}};
  if (ref.loose_messages != nullptr) {
    *buffer = ref.loose_messages;
    RecordWalker walker(**buffer, ref.offset);
    RecordView rec;
    while (true) {
      AVS_ASSIGN_OR_RETURN(const bool more, walker.Next(&rec));
      if (!more) return absl::OkStatus();
      AVS_ASSIGN_OR_RETURN(MessageRecord m, ParseMessage(rec.content, rec.content_offset()));
      if (tables.FindChannel(m.channel_id) == nullptr) {
        return DataLossAt(rec.offset, absl::StrCat("message outside chunks on channel ", m.channel_id,
                                                   ", which the summary does not hold"));
      }
      messages->push_back(m);
    }
  }
  AVS_ASSIGN_OR_RETURN(std::string bytes, file_->Read(ref.offset, ref.length));
  const Prefix p = DecodePrefix(bytes);
  if (p.opcode != static_cast<uint8_t>(Opcode::kChunk) || p.length != ref.length - kRecordPrefixBytes) {
    return DataLossAt(ref.offset, absl::StrCat("expected a Chunk record of ", ref.length - kRecordPrefixBytes,
                                               " bytes (as indexed), found ", OpcodeName(p.opcode), " of ", p.length));
  }
  auto owned = std::make_shared<const std::string>(std::move(bytes));
  ChunkRecord chunk;
  AVS_RETURN_IF_ERROR(ParseChunkContent(std::string_view(*owned).substr(kRecordPrefixBytes),
                                        ref.offset + kRecordPrefixBytes, &tables, &chunk, messages, nullptr));
  if (chunk.message_start_time < ref.message_start_time || chunk.message_end_time > ref.message_end_time) {
    return DataLossAt(ref.offset, absl::StrCat("chunk time range [", chunk.message_start_time, ", ",
                                               chunk.message_end_time, "] is not inside its index's [",
                                               ref.message_start_time, ", ", ref.message_end_time, "]"));
  }
  *buffer = std::move(owned);
  return absl::OkStatus();
}

absl::StatusOr<std::vector<Metadata>> McapReader::ReadMetadata() const {
  if (!indexed_) return scanned_metadata_;
  std::vector<Metadata> out;
  for (const MetadataIndex& index : metadata_indexes_) {
    auto bytes = file_->Read(index.offset, index.length);
    if (!bytes.ok()) return Annotate(bytes.status());
    const Prefix p = DecodePrefix(*bytes);
    if (p.opcode != static_cast<uint8_t>(Opcode::kMetadata) || p.length != index.length - kRecordPrefixBytes) {
      return Annotate(DataLossAt(index.offset, absl::StrCat("expected the indexed Metadata record '", index.name,
                                                            "', found ", OpcodeName(p.opcode))));
    }
    auto m = ParseMetadata(std::string_view(*bytes).substr(kRecordPrefixBytes), index.offset + kRecordPrefixBytes);
    if (!m.ok()) return Annotate(m.status());
    out.push_back(*std::move(m));
  }
  return out;
}

absl::Status McapReader::ForEachMessage(const std::function<absl::Status(const MessageView&)>& fn) const {
  MessageCursor cursor = Messages();
  MessageView view;
  while (true) {
    AVS_ASSIGN_OR_RETURN(const bool more, cursor.Next(&view));
    if (!more) return absl::OkStatus();
    AVS_RETURN_IF_ERROR(fn(view));
  }
}

absl::Status McapReader::Verify() const {
  ScanResult scan;
  AVS_RETURN_IF_ERROR(Annotate(Scan(&scan)));
  for (size_t i = 0; i < scan.chunk_indexes.size(); ++i) {
    const ChunkIndex& c = scan.chunk_indexes[i];
    // Exactly the earliest and latest log_time; zero for a chunk without messages.
    const std::pair<uint64_t, uint64_t> actual = scan.chunk_times[i].value_or(std::pair<uint64_t, uint64_t>{0, 0});
    if (c.message_start_time != actual.first || c.message_end_time != actual.second) {
      return Annotate(DataLossAt(
          c.chunk_start_offset, absl::StrCat("chunk claims log times [", c.message_start_time, ", ", c.message_end_time,
                                             "] but its messages span [", actual.first, ", ", actual.second, "]")));
    }
  }
  if (!indexed_) return absl::OkStatus();

  const uint64_t summary_start = footer_->summary_start;
  auto summary_error = [&](const std::string& what) { return Annotate(DataLossAt(summary_start, what)); };
  if (*scan.data_end_offset + kDataEndRecordBytes != summary_start) {
    return summary_error(
        absl::StrCat("the data section's DataEnd is at ", *scan.data_end_offset, ", not right before the summary"));
  }
  for (const auto& [id, s] : schemas_) {
    auto it = scan.schemas.find(id);
    if (it == scan.schemas.end() || it->second != s) {
      return summary_error(absl::StrCat("summary Schema ", id, " ('", s.name, "') is not in the data section as such"));
    }
  }
  for (const auto& [id, c] : channels_) {
    auto it = scan.channels.find(id);
    if (it == scan.channels.end() || it->second != c) {
      return summary_error(
          absl::StrCat("summary Channel ", id, " ('", c.topic, "') is not in the data section as such"));
    }
  }
  if (chunk_indexes_.size() != scan.chunk_indexes.size()) {
    return summary_error(absl::StrCat("summary indexes ", chunk_indexes_.size(), " chunks, the data section holds ",
                                      scan.chunk_indexes.size()));
  }
  for (size_t i = 0; i < chunk_indexes_.size(); ++i) {
    ChunkIndex found = scan.chunk_indexes[i];
    if (chunk_indexes_[i].message_index_offsets.empty()) {  // "no message indexing available"
      found.message_index_offsets.clear();
      found.message_index_length = chunk_indexes_[i].message_index_length;
    }
    if (!(chunk_indexes_[i] == found)) {
      return summary_error(absl::StrCat("ChunkIndex ", i, " does not describe the chunk at offset ",
                                        found.chunk_start_offset, " as it is"));
    }
  }
  if (statistics_.has_value()) {
    Statistics expected = scan.stats;
    if (statistics_->channel_message_counts.empty()) expected.channel_message_counts.clear();
    if (!(*statistics_ == expected)) {
      return summary_error(absl::StrCat("Statistics (", statistics_->message_count, " messages, ",
                                        statistics_->chunk_count, " chunks) do not match the data section (",
                                        expected.message_count, " messages, ", expected.chunk_count, " chunks)"));
    }
  }
  if (metadata_indexes_.size() != scan.metadata_indexes.size()) {
    return summary_error("summary Metadata Index records do not match the data section's Metadata records");
  }
  for (size_t i = 0; i < metadata_indexes_.size(); ++i) {
    const MetadataIndex& a = metadata_indexes_[i];
    const MetadataIndex& b = scan.metadata_indexes[i];
    if (a.offset != b.offset || a.length != b.length || a.name != b.name) {
      return summary_error(absl::StrCat("MetadataIndex ", i, " does not point at Metadata record '", b.name, "'"));
    }
  }
  return absl::OkStatus();
}

// ---------------------------------------------------------------------------

MessageCursor::MessageCursor(const McapReader* reader) : reader_(reader), order_(reader->chunks_.size()) {
  std::iota(order_.begin(), order_.end(), size_t{0});
  const auto& chunks = reader->chunks_;
  std::stable_sort(order_.begin(), order_.end(), [&](size_t a, size_t b) {
    if (chunks[a].message_start_time != chunks[b].message_start_time) {
      return chunks[a].message_start_time < chunks[b].message_start_time;
    }
    return chunks[a].offset < chunks[b].offset;
  });
}

absl::Status MessageCursor::LoadNextChunk() {
  const uint32_t position = static_cast<uint32_t>(next_chunk_++);
  std::shared_ptr<const std::string> buffer;
  std::vector<MessageRecord> messages;
  const internal::ChunkRef& ref = reader_->chunks_[order_[position]];
  AVS_RETURN_IF_ERROR(reader_->LoadChunk(ref, &buffer, &messages));
  if (messages.empty()) return absl::OkStatus();
  for (size_t i = 0; i < messages.size(); ++i) {
    heap_.push(Entry{messages[i].log_time, ref.offset, static_cast<uint32_t>(i), position, messages[i]});
  }
  loaded_[position] = Loaded{std::move(buffer), messages.size()};
  return absl::OkStatus();
}

absl::StatusOr<bool> MessageCursor::Next(MessageView* out) {
  if (failed_) return false;
  if (released_.has_value()) {
    auto it = loaded_.find(*released_);
    if (--it->second.remaining == 0) loaded_.erase(it);
    released_.reset();
  }
  // A chunk may hold messages older than the current head only if it starts no later.
  while (next_chunk_ < order_.size() &&
         (heap_.empty() || reader_->chunks_[order_[next_chunk_]].message_start_time <= heap_.top().log_time)) {
    if (absl::Status s = LoadNextChunk(); !s.ok()) {
      failed_ = true;
      return reader_->Annotate(s);
    }
  }
  if (heap_.empty()) return false;
  const Entry e = heap_.top();
  heap_.pop();
  released_ = e.chunk;
  const Channel& channel = reader_->channels_.at(e.record.channel_id);
  out->channel = &channel;
  out->schema = channel.schema_id == 0 ? nullptr : &reader_->schemas_.at(channel.schema_id);
  out->sequence = e.record.sequence;
  out->log_time = e.record.log_time;
  out->publish_time = e.record.publish_time;
  out->data = e.record.data;
  return true;
}

}  // namespace avs::onboard::recorder::mcap
