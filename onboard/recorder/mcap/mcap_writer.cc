#include "onboard/recorder/mcap/mcap_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include "absl/strings/str_cat.h"
#include "onboard/common/status_macros.h"

namespace avs::onboard::recorder::mcap {

// A file written through a user-space buffer with explicit write(2)/fdatasync(2),
// so that Checkpoint() can later cut its tail off again with ftruncate(2).
class McapWriter::Sink {
 public:
  static absl::StatusOr<std::unique_ptr<Sink>> Open(const std::string& path) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) return Errno(path, "cannot create");
    return std::unique_ptr<Sink>(new Sink(path, fd));
  }
  ~Sink() {
    if (fd_ >= 0) ::close(fd_);
  }

  absl::Status Write(std::string_view bytes) {
    if (buffer_.size() + bytes.size() <= kBufferBytes) {
      buffer_.append(bytes);
      return absl::OkStatus();
    }
    AVS_RETURN_IF_ERROR(Flush());
    if (bytes.size() >= kBufferBytes) return WriteAll(bytes);
    buffer_.append(bytes);
    return absl::OkStatus();
  }

  absl::Status Flush() {
    AVS_RETURN_IF_ERROR(WriteAll(buffer_));
    buffer_.clear();
    return absl::OkStatus();
  }

  absl::Status Sync() {
    AVS_RETURN_IF_ERROR(Flush());
    if (::fdatasync(fd_) != 0) return Errno(path_, "fdatasync failed on");
    return absl::OkStatus();
  }

  // Drops everything from `size` on and continues writing there.
  absl::Status TruncateTo(uint64_t size) {
    AVS_RETURN_IF_ERROR(Flush());
    if (::ftruncate(fd_, static_cast<off_t>(size)) != 0) return Errno(path_, "ftruncate failed on");
    if (::lseek(fd_, static_cast<off_t>(size), SEEK_SET) < 0) return Errno(path_, "lseek failed on");
    return absl::OkStatus();
  }

  absl::Status Close() {
    absl::Status s = Flush();
    if (::close(fd_) != 0 && s.ok()) s = Errno(path_, "close failed on");
    fd_ = -1;
    return s;
  }

 private:
  static constexpr size_t kBufferBytes = 256 * 1024;

  Sink(std::string path, int fd) : path_(std::move(path)), fd_(fd) { buffer_.reserve(kBufferBytes); }

  static absl::Status Errno(const std::string& path, const char* what) {
    const int e = errno;
    return absl::ErrnoToStatus(e, absl::StrCat(what, " ", path));
  }

  absl::Status WriteAll(std::string_view bytes) {
    while (!bytes.empty()) {
      const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
      if (n < 0) {
        if (errno == EINTR) continue;
        return Errno(path_, "write failed on");
      }
      bytes.remove_prefix(static_cast<size_t>(n));
    }
    return absl::OkStatus();
  }

  const std::string path_;
  int fd_;
  std::string buffer_;
};

absl::StatusOr<std::unique_ptr<McapWriter>> McapWriter::Create(const std::string& path, McapWriterOptions options) {
  if (options.chunk_bytes == 0) return absl::InvalidArgumentError("McapWriterOptions.chunk_bytes must be > 0");
  AVS_ASSIGN_OR_RETURN(std::unique_ptr<Sink> sink, Sink::Open(path));
  std::unique_ptr<McapWriter> writer(new McapWriter(path, std::move(options), std::move(sink)));
  std::string start(kMagic);
  AppendHeader(Header{writer->options_.profile, writer->options_.library}, &start);
  AVS_RETURN_IF_ERROR(writer->WriteData(start));
  AVS_RETURN_IF_ERROR(writer->sink_->Flush());
  return writer;
}

McapWriter::McapWriter(std::string path, McapWriterOptions options, std::unique_ptr<Sink> sink)
    : path_(std::move(path)), options_(std::move(options)), sink_(std::move(sink)) {}

McapWriter::~McapWriter() { (void)Close(); }

absl::Status McapWriter::CheckOpen() const {
  if (!error_.ok()) return error_;
  if (closed_) return absl::FailedPreconditionError(absl::StrCat(path_, ": writer is closed"));
  return absl::OkStatus();
}

absl::Status McapWriter::WriteData(std::string_view bytes) {
  if (tail_on_disk_) {
    error_ = sink_->TruncateTo(data_offset_);
    AVS_RETURN_IF_ERROR(error_);
    tail_on_disk_ = false;
  }
  error_ = sink_->Write(bytes);
  AVS_RETURN_IF_ERROR(error_);
  data_crc_.Update(bytes);
  data_offset_ += bytes.size();
  return absl::OkStatus();
}

absl::StatusOr<uint16_t> McapWriter::AddSchema(std::string name, std::string encoding, std::string data) {
  AVS_RETURN_IF_ERROR(CheckOpen());
  const uint16_t id = schemas_.empty() ? 1 : schemas_.rbegin()->first + 1;
  if (id == 0) return absl::ResourceExhaustedError(absl::StrCat(path_, ": more than 65535 schemas"));
  Schema schema{id, std::move(name), std::move(encoding), std::move(data)};
  const size_t at = chunk_records_.size();
  AppendSchema(schema, &chunk_records_);
  chunk_crc_.Update(std::string_view(chunk_records_).substr(at));
  schemas_.emplace(id, std::move(schema));
  return id;
}

absl::StatusOr<uint16_t> McapWriter::AddChannel(std::string topic, std::string message_encoding, uint16_t schema_id,
                                                std::map<std::string, std::string> metadata) {
  AVS_RETURN_IF_ERROR(CheckOpen());
  if (schema_id != 0 && !schemas_.contains(schema_id)) {
    return absl::InvalidArgumentError(absl::StrCat(path_, ": channel '", topic, "' names unknown schema ", schema_id));
  }
  const uint16_t id = channels_.empty() ? 1 : channels_.rbegin()->first + 1;
  if (id == 0) return absl::ResourceExhaustedError(absl::StrCat(path_, ": more than 65535 channels"));
  Channel channel{id, schema_id, std::move(topic), std::move(message_encoding), std::move(metadata)};
  const size_t at = chunk_records_.size();
  AppendChannel(channel, &chunk_records_);
  chunk_crc_.Update(std::string_view(chunk_records_).substr(at));
  channels_.emplace(id, std::move(channel));
  return id;
}

absl::Status McapWriter::WriteMessage(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
                                      std::string_view data) {
  AVS_RETURN_IF_ERROR(CheckOpen());
  if (!channels_.contains(channel_id)) {
    return absl::InvalidArgumentError(absl::StrCat(path_, ": message on unknown channel ", channel_id));
  }
  const uint64_t at = chunk_records_.size();
  AppendMessage(MessageRecord{channel_id, sequence, log_time, publish_time, data}, &chunk_records_);
  chunk_crc_.Update(std::string_view(chunk_records_).substr(at));

  MessageIndex& index = chunk_message_indexes_[channel_id];
  index.channel_id = channel_id;
  index.entries.emplace_back(log_time, at);
  if (!chunk_has_messages_) {
    chunk_start_time_ = chunk_end_time_ = log_time;
    chunk_has_messages_ = true;
  }
  chunk_start_time_ = std::min(chunk_start_time_, log_time);
  chunk_end_time_ = std::max(chunk_end_time_, log_time);

  if (statistics_.message_count == 0) statistics_.message_start_time = statistics_.message_end_time = log_time;
  statistics_.message_start_time = std::min(statistics_.message_start_time, log_time);
  statistics_.message_end_time = std::max(statistics_.message_end_time, log_time);
  ++statistics_.message_count;
  ++statistics_.channel_message_counts[channel_id];

  if (chunk_records_.size() >= options_.chunk_bytes) return FlushChunk();
  return absl::OkStatus();
}

absl::Status McapWriter::AddMetadata(std::string name, std::map<std::string, std::string> metadata) {
  AVS_RETURN_IF_ERROR(CheckOpen());
  AVS_RETURN_IF_ERROR(FlushChunk());
  std::string record;
  AppendMetadata(Metadata{name, std::move(metadata)}, &record);
  const uint64_t offset = data_offset_;
  AVS_RETURN_IF_ERROR(WriteData(record));
  metadata_indexes_.push_back(MetadataIndex{offset, record.size(), std::move(name)});
  return absl::OkStatus();
}

absl::Status McapWriter::FlushChunk() {
  AVS_RETURN_IF_ERROR(CheckOpen());
  if (!chunk_records_.empty()) {
    ChunkIndex index;
    index.message_start_time = chunk_has_messages_ ? chunk_start_time_ : 0;
    index.message_end_time = chunk_has_messages_ ? chunk_end_time_ : 0;
    index.chunk_start_offset = data_offset_;
    index.compressed_size = index.uncompressed_size = chunk_records_.size();

    std::string prefix;
    AppendChunkPrefix(index.message_start_time, index.message_end_time, chunk_records_.size(), chunk_crc_.value(),
                      &prefix);
    AVS_RETURN_IF_ERROR(WriteData(prefix));
    AVS_RETURN_IF_ERROR(WriteData(chunk_records_));
    index.chunk_length = data_offset_ - index.chunk_start_offset;

    std::string indexes;
    for (const auto& [channel_id, message_index] : chunk_message_indexes_) {
      index.message_index_offsets[channel_id] = data_offset_ + indexes.size();
      AppendMessageIndex(message_index, &indexes);
    }
    index.message_index_length = indexes.size();
    AVS_RETURN_IF_ERROR(WriteData(indexes));

    chunk_indexes_.push_back(std::move(index));
    chunk_records_.clear();
    chunk_crc_ = Crc32();
    chunk_has_messages_ = false;
    chunk_message_indexes_.clear();
  }
  error_ = sink_->Flush();
  return error_;
}

std::string McapWriter::BuildSummaryAndFooter(uint64_t summary_start) const {
  std::string tail;
  AppendDataEnd(data_crc_.value(), &tail);
  const size_t summary_at = tail.size();  // == kDataEndRecordBytes
  std::vector<SummaryOffset> groups;
  auto group = [&](Opcode op, auto&& append_all) {
    const size_t begin = tail.size();
    append_all();
    if (tail.size() > begin) {
      groups.push_back(
          SummaryOffset{static_cast<uint8_t>(op), summary_start + (begin - summary_at), tail.size() - begin});
    }
  };
  group(Opcode::kSchema, [&] {
    for (const auto& [id, s] : schemas_) AppendSchema(s, &tail);
  });
  group(Opcode::kChannel, [&] {
    for (const auto& [id, c] : channels_) AppendChannel(c, &tail);
  });
  group(Opcode::kChunkIndex, [&] {
    for (const ChunkIndex& c : chunk_indexes_) AppendChunkIndex(c, &tail);
  });
  group(Opcode::kMetadataIndex, [&] {
    for (const MetadataIndex& m : metadata_indexes_) AppendMetadataIndex(m, &tail);
  });
  group(Opcode::kStatistics, [&] {
    Statistics stats = statistics_;
    stats.schema_count = static_cast<uint16_t>(schemas_.size());
    stats.channel_count = static_cast<uint32_t>(channels_.size());
    stats.metadata_count = static_cast<uint32_t>(metadata_indexes_.size());
    stats.chunk_count = static_cast<uint32_t>(chunk_indexes_.size());
    AppendStatistics(stats, &tail);
  });
  const uint64_t summary_offset_start = summary_start + (tail.size() - summary_at);
  for (const SummaryOffset& g : groups) AppendSummaryOffset(g, &tail);

  // The summary CRC covers the summary, the summary offsets and the footer up to
  // (not including) its summary_crc field.
  AppendFooter(Footer{summary_start, summary_offset_start, 0}, &tail);
  const uint32_t crc = Crc32::Of(std::string_view(tail).substr(summary_at, tail.size() - summary_at - 4));
  for (int i = 0; i < 4; ++i) tail[tail.size() - 4 + i] = static_cast<char>((crc >> (8 * i)) & 0xFF);
  tail.append(kMagic);
  return tail;
}

absl::Status McapWriter::Checkpoint() {
  AVS_RETURN_IF_ERROR(FlushChunk());
  if (tail_on_disk_) return options_.sync ? (error_ = sink_->Sync()) : absl::OkStatus();
  const std::string tail = BuildSummaryAndFooter(data_offset_ + kDataEndRecordBytes);
  error_ = sink_->Write(tail);
  AVS_RETURN_IF_ERROR(error_);
  error_ = options_.sync ? sink_->Sync() : sink_->Flush();
  AVS_RETURN_IF_ERROR(error_);
  tail_on_disk_ = true;
  return absl::OkStatus();
}

absl::Status McapWriter::Close() {
  if (closed_) return error_;
  absl::Status s = Checkpoint();
  const absl::Status c = sink_->Close();
  if (s.ok()) s = c;
  closed_ = true;
  if (error_.ok()) error_ = s;
  return s;
}

uint64_t McapWriter::data_bytes() const { return data_offset_ + chunk_records_.size(); }

}  // namespace avs::onboard::recorder::mcap
