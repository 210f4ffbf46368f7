// The records of the MCAP container format (MCAP specification, major version 0:
// https://mcap.dev/spec), their little-endian encoding and bounds-checked decoding.
//
// Every record on disk is <opcode:uint8><content length:uint64><content>. Encoders
// append a whole record to a string; decoders take the content bytes and the file
// offset they start at, so that every error names the absolute byte offset of the
// field that is wrong ("offset 1234: Chunk.compression: string of 4294967295 bytes
// runs past the record end (12 left)"). Decoders never read outside the given
// bytes and never allocate more than the bytes they were given; fields appended by
// future versions of the specification are ignored, as the specification asks.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace avs::onboard::recorder::mcap {

// 0x89 'M' 'C' 'A' 'P' '0' '\r' '\n': the first and last eight bytes of every file.
inline constexpr std::string_view kMagic{"\x89MCAP0\r\n", 8};
// Opcode byte plus the uint64 content length.
inline constexpr uint64_t kRecordPrefixBytes = 9;
// A Footer record: prefix plus summary_start, summary_offset_start, summary_crc.
inline constexpr uint64_t kFooterRecordBytes = kRecordPrefixBytes + 8 + 8 + 4;
// A Data End record: prefix plus data_section_crc.
inline constexpr uint64_t kDataEndRecordBytes = kRecordPrefixBytes + 4;

enum class Opcode : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// "Schema", "Chunk", ... or "opcode 0x83" for opcodes this version does not know.
std::string OpcodeName(uint8_t opcode);

struct Header {
  std::string profile;
  std::string library;
};

struct Footer {
  uint64_t summary_start = 0;         // 0: no summary section
  uint64_t summary_offset_start = 0;  // 0: no summary offset section
  uint32_t summary_crc = 0;           // 0: not available
};

struct Schema {
  uint16_t id = 0;  // never 0
  std::string name;
  std::string encoding;  // "protobuf" for us
  std::string data;      // a serialized google.protobuf.FileDescriptorSet for "protobuf"
  bool operator==(const Schema&) const = default;
};

struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;  // 0: no schema
  std::string topic;
  std::string message_encoding;
  std::map<std::string, std::string> metadata;
  bool operator==(const Channel&) const = default;
};

// A Message record; `data` points into the buffer the record was decoded from.
struct MessageRecord {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;      // nanoseconds
  uint64_t publish_time = 0;  // nanoseconds
  std::string_view data;
};

// A Chunk record; `records` points into the buffer it was decoded from.
struct ChunkRecord {
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  uint64_t uncompressed_size = 0;
  uint32_t uncompressed_crc = 0;  // 0: not available
  std::string compression;        // "" (none) is the only one this library writes or reads
  std::string_view records;
};

struct MessageIndex {
  uint16_t channel_id = 0;
  // (log_time, offset of the Message record from the start of the chunk's records).
  std::vector<std::pair<uint64_t, uint64_t>> entries;
};

struct ChunkIndex {
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  uint64_t chunk_start_offset = 0;                     // of the Chunk record's opcode, from the start of the file
  uint64_t chunk_length = 0;                           // whole record, prefix included
  std::map<uint16_t, uint64_t> message_index_offsets;  // channel id -> file offset
  uint64_t message_index_length = 0;
  std::string compression;
  uint64_t compressed_size = 0;
  uint64_t uncompressed_size = 0;
  bool operator==(const ChunkIndex&) const = default;
};

struct AttachmentIndex {
  uint64_t offset = 0;
  uint64_t length = 0;
  uint64_t log_time = 0;
  uint64_t create_time = 0;
  uint64_t data_size = 0;
  std::string name;
  std::string content_type;
};

struct Statistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0;
  uint32_t attachment_count = 0;
  uint32_t metadata_count = 0;
  uint32_t chunk_count = 0;
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
  bool operator==(const Statistics&) const = default;
};

struct Metadata {
  std::string name;
  std::map<std::string, std::string> metadata;
  bool operator==(const Metadata&) const = default;
};

struct MetadataIndex {
  uint64_t offset = 0;
  uint64_t length = 0;
  std::string name;
};

struct SummaryOffset {
  uint8_t group_opcode = 0;
  uint64_t group_start = 0;
  uint64_t group_length = 0;
};

// ---- Encoding: each appends one complete record (prefix included) to `out`. ----
void AppendHeader(const Header& r, std::string* out);
void AppendFooter(const Footer& r, std::string* out);
void AppendSchema(const Schema& r, std::string* out);
void AppendChannel(const Channel& r, std::string* out);
void AppendMessage(const MessageRecord& r, std::string* out);
// The Chunk record's prefix and fields up to and including the uint64 length of
// `records`; the caller writes the `records_size` record bytes right after.
void AppendChunkPrefix(uint64_t message_start_time, uint64_t message_end_time, uint64_t records_size,
                       uint32_t records_crc, std::string* out);
void AppendMessageIndex(const MessageIndex& r, std::string* out);
void AppendChunkIndex(const ChunkIndex& r, std::string* out);
void AppendStatistics(const Statistics& r, std::string* out);
void AppendMetadata(const Metadata& r, std::string* out);
void AppendMetadataIndex(const MetadataIndex& r, std::string* out);
void AppendSummaryOffset(const SummaryOffset& r, std::string* out);
void AppendDataEnd(uint32_t data_section_crc, std::string* out);

// Little-endian field reader over one record's content. Every failure is a
// DataLoss status naming the absolute offset and the field.
class ByteReader {
 public:
  // `base_offset` is the file offset of `data[0]`.
  ByteReader(std::string_view data, uint64_t base_offset) : data_(data), base_(base_offset) {}

  absl::Status U8(const char* field, uint8_t* v);
  absl::Status U16(const char* field, uint16_t* v);
  absl::Status U32(const char* field, uint32_t* v);
  absl::Status U64(const char* field, uint64_t* v);
  // uint32-length-prefixed bytes (String and the Schema's data).
  absl::Status String(const char* field, std::string* v);
  absl::Status StringView(const char* field, std::string_view* v);
  // uint64-length-prefixed bytes, as a view.
  absl::Status Bytes64(const char* field, std::string_view* v);
  // uint32-length-prefixed Map<string,string>, Map<uint16,uint64>.
  absl::Status StringMap(const char* field, std::map<std::string, std::string>* v);
  absl::Status U16U64Map(const char* field, std::map<uint16_t, uint64_t>* v);
  // All the remaining bytes.
  std::string_view Rest();

  uint64_t offset() const { return base_ + pos_; }
  size_t remaining() const { return data_.size() - pos_; }
  // A DataLoss error at the current offset.
  absl::Status Error(const std::string& what) const;

 private:
  absl::Status Need(const char* field, uint64_t n, const char* what);
  // Reads a uint32 byte length and checks it fits.
  absl::Status Length32(const char* field, uint32_t* n);

  std::string_view data_;
  uint64_t base_;
  size_t pos_ = 0;
};

// ---- Decoding: `content` is the record content (no prefix) found at file offset
// `offset` (of the content's first byte). ----
absl::StatusOr<Header> ParseHeader(std::string_view content, uint64_t offset);
absl::StatusOr<Footer> ParseFooter(std::string_view content, uint64_t offset);
absl::StatusOr<Schema> ParseSchema(std::string_view content, uint64_t offset);
absl::StatusOr<Channel> ParseChannel(std::string_view content, uint64_t offset);
absl::StatusOr<MessageRecord> ParseMessage(std::string_view content, uint64_t offset);
absl::StatusOr<ChunkRecord> ParseChunk(std::string_view content, uint64_t offset);
absl::StatusOr<MessageIndex> ParseMessageIndex(std::string_view content, uint64_t offset);
absl::StatusOr<ChunkIndex> ParseChunkIndex(std::string_view content, uint64_t offset);
absl::StatusOr<AttachmentIndex> ParseAttachmentIndex(std::string_view content, uint64_t offset);
absl::StatusOr<Statistics> ParseStatistics(std::string_view content, uint64_t offset);
absl::StatusOr<Metadata> ParseMetadata(std::string_view content, uint64_t offset);
absl::StatusOr<MetadataIndex> ParseMetadataIndex(std::string_view content, uint64_t offset);
absl::StatusOr<SummaryOffset> ParseSummaryOffset(std::string_view content, uint64_t offset);
absl::StatusOr<uint32_t> ParseDataEnd(std::string_view content, uint64_t offset);

// One record located in a buffer: opcode, file offset of its opcode byte, content.
struct RecordView {
  uint8_t opcode = 0;
  uint64_t offset = 0;
  std::string_view content;
  uint64_t size() const { return kRecordPrefixBytes + content.size(); }
  uint64_t content_offset() const { return offset + kRecordPrefixBytes; }
};

// Walks the records of an in-memory sequence (a chunk's records, a summary
// section). Next() returns false at the end; a record whose prefix or content
// runs past the end is a DataLoss error naming its offset, so a walk over any
// bytes ends after at most size/9 steps.
class RecordWalker {
 public:
  RecordWalker(std::string_view data, uint64_t base_offset) : data_(data), base_(base_offset) {}
  absl::StatusOr<bool> Next(RecordView* out);
  uint64_t offset() const { return base_ + pos_; }

 private:
  std::string_view data_;
  uint64_t base_;
  size_t pos_ = 0;
};

}  // namespace avs::onboard::recorder::mcap
