#include "onboard/recorder/mcap/mcap_records.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "onboard/common/status_macros.h"

namespace avs::onboard::recorder::mcap {
namespace {

void PutU8(uint8_t v, std::string* out) { out->push_back(static_cast<char>(v)); }
void PutU16(uint16_t v, std::string* out) {
  for (int i = 0; i < 2; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void PutU32(uint32_t v, std::string* out) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void PutU64(uint64_t v, std::string* out) {
  for (int i = 0; i < 8; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void PutString(std::string_view s, std::string* out) {
  PutU32(static_cast<uint32_t>(s.size()), out);
  out->append(s);
}
void PutStringMap(const std::map<std::string, std::string>& m, std::string* out) {
  uint64_t bytes = 0;
  for (const auto& [k, v] : m) bytes += 8 + k.size() + v.size();
  PutU32(static_cast<uint32_t>(bytes), out);
  for (const auto& [k, v] : m) {
    PutString(k, out);
    PutString(v, out);
  }
}
void PutU16U64Map(const std::map<uint16_t, uint64_t>& m, std::string* out) {
  PutU32(static_cast<uint32_t>(m.size() * 10), out);
  for (const auto& [k, v] : m) {
    PutU16(k, out);
    PutU64(v, out);
  }
}

// Starts a record: opcode and a placeholder length; returns the position of the length.
size_t BeginRecord(Opcode op, std::string* out) {
  PutU8(static_cast<uint8_t>(op), out);
  const size_t at = out->size();
  PutU64(0, out);
  return at;
}
void EndRecord(size_t length_at, std::string* out) {
  const uint64_t length = out->size() - length_at - 8;
  for (int i = 0; i < 8; ++i) (*out)[length_at + i] = static_cast<char>((length >> (8 * i)) & 0xFF);
}

}  // namespace

std::string OpcodeName(uint8_t opcode) {
  static constexpr const char* kNames[] = {nullptr,      "Header",        "Footer",          "Schema",
                                           "Channel",    "Message",       "Chunk",           "MessageIndex",
                                           "ChunkIndex", "Attachment",    "AttachmentIndex", "Statistics",
                                           "Metadata",   "MetadataIndex", "SummaryOffset",   "DataEnd"};
  if (opcode >= 1 && opcode <= 0x0F) return kNames[opcode];
  return absl::StrFormat("opcode 0x%02x", opcode);
}

void AppendHeader(const Header& r, std::string* out) {
  const size_t at = BeginRecord(Opcode::kHeader, out);
  PutString(r.profile, out);
  PutString(r.library, out);
  EndRecord(at, out);
}

void AppendFooter(const Footer& r, std::string* out) {
  const size_t at = BeginRecord(Opcode::kFooter, out);
  PutU64(r.summary_start, out);
  PutU64(r.summary_offset_start, out);
  PutU32(r.summary_crc, out);
  EndRecord(at, out);
}

void AppendSchema(const Schema& r, std::string* out) {
  const size_t at = BeginRecord(Opcode::kSchema, out);
  PutU16(r.id, out);
  PutString(r.name, out);
  PutString(r.encoding, out);
  PutString(r.data, out);
  EndRecord(at, out);
}

void AppendChannel(const Channel& r, std::string* out) {
  const size_t at = BeginRecord(Opcode::kChannel, out);
  PutU16(r.id, out);
  PutU16(r.schema_id, out);
  PutString(r.topic, out);
  PutString(r.message_encoding, out);
  PutStringMap(r.metadata, out);
  EndRecord(at, out);
}

void AppendMessage(const MessageRecord& r, std::string* out) {
  PutU8(static_cast<uint8_t>(Opcode::kMessage), out);
  PutU64(2 + 4 + 8 + 8 + r.data.size(), out);
  PutU16(r.channel_id, out);
  PutU32(r.sequence, out);
  PutU64(r.log_time, out);
  PutU64(r.publish_time, out);
  out->append(r.data);
}

void AppendChunkPrefix(uint64_t message_start_time, uint64_t message_end_time, uint64_t records_size,
                       uint32_t records_crc, std::string* out) {
  PutU8(static_cast<uint8_t>(Opcode::kChunk), out);
  // start, end, uncompressed_size, crc, compression "" (4), records length (8).
  PutU64(8 + 8 + 8 + 4 + 4 + 8 + records_size, out);
  PutU64(message_start_time, out);
  PutU64(message_end_time, out);
  PutU64(records_size, out);
  PutU32(records_crc, out);
  PutString("", out);
  PutU64(records_size, out);
}

void AppendMessageIndex(const MessageIndex& r, std::string* out) {
  const size_t at = BeginRecord(Opcode::kMessageIndex, out);
  PutU16(r.channel_id, out);
  PutU32(static_cast<uint32_t>(r.entries.size() * 16), out);
  for (const auto& [t, o] : r.entries) {
    PutU64(t, out);
    PutU64(o, out);
  }
  EndRecord(at, out);
}

void AppendChunkIndex(const ChunkIndex& r, std::string* out) {
  const size_t at = BeginRecord(Opcode::kChunkIndex, out);
  PutU64(r.message_start_time, out);
  PutU64(r.message_end_time, out);
  PutU64(r.chunk_start_offset, out);
  PutU64(r.chunk_length, out);
  PutU16U64Map(r.message_index_offsets, out);
  PutU64(r.message_index_length, out);
  PutString(r.compression, out);
  PutU64(r.compressed_size, out);
  PutU64(r.uncompressed_size, out);
  EndRecord(at, out);
}

void AppendStatistics(const Statistics& r, std::string* out) {
  const size_t at = BeginRecord(Opcode::kStatistics, out);
  PutU64(r.message_count, out);
  PutU16(r.schema_count, out);
  PutU32(r.channel_count, out);
  PutU32(r.attachment_count, out);
  PutU32(r.metadata_count, out);
  PutU32(r.chunk_count, out);
  PutU64(r.message_start_time, out);
  PutU64(r.message_end_time, out);
  PutU16U64Map(r.channel_message_counts, out);
  EndRecord(at, out);
}

void AppendMetadata(const Metadata& r, std::string* out) {
  const size_t at = BeginRecord(Opcode::kMetadata, out);
  PutString(r.name, out);
  PutStringMap(r.metadata, out);
  EndRecord(at, out);
}

void AppendMetadataIndex(const MetadataIndex& r, std::string* out) {
  const size_t at = BeginRecord(Opcode::kMetadataIndex, out);
  PutU64(r.offset, out);
  PutU64(r.length, out);
  PutString(r.name, out);
  EndRecord(at, out);
}

void AppendSummaryOffset(const SummaryOffset& r, std::string* out) {
  const size_t at = BeginRecord(Opcode::kSummaryOffset, out);
  PutU8(r.group_opcode, out);
  PutU64(r.group_start, out);
  PutU64(r.group_length, out);
  EndRecord(at, out);
}

void AppendDataEnd(uint32_t data_section_crc, std::string* out) {
  const size_t at = BeginRecord(Opcode::kDataEnd, out);
  PutU32(data_section_crc, out);
  EndRecord(at, out);
}

// ---------------------------------------------------------------------------

absl::Status ByteReader::Error(const std::string& what) const {
  return absl::DataLossError(absl::StrCat("offset ", offset(), ": ", what));
}

absl::Status ByteReader::Need(const char* field, uint64_t n, const char* what) {
  if (n <= remaining()) return absl::OkStatus();
  return Error(absl::StrCat(field, ": ", what, " of ", n, " bytes runs past the record end (", remaining(), " left)"));
}

absl::Status ByteReader::U8(const char* field, uint8_t* v) {
  AVS_RETURN_IF_ERROR(Need(field, 1, "uint8"));
  *v = static_cast<uint8_t>(data_[pos_++]);
  return absl::OkStatus();
}

absl::Status ByteReader::U16(const char* field, uint16_t* v) {
  AVS_RETURN_IF_ERROR(Need(field, 2, "uint16"));
  *v = static_cast<uint16_t>(static_cast<uint8_t>(data_[pos_]) | static_cast<uint8_t>(data_[pos_ + 1]) << 8);
  pos_ += 2;
  return absl::OkStatus();
}

absl::Status ByteReader::U32(const char* field, uint32_t* v) {
  AVS_RETURN_IF_ERROR(Need(field, 4, "uint32"));
  uint32_t x = 0;
  for (int i = 3; i >= 0; --i) x = (x << 8) | static_cast<uint8_t>(data_[pos_ + i]);
  *v = x;
  pos_ += 4;
  return absl::OkStatus();
}

absl::Status ByteReader::U64(const char* field, uint64_t* v) {
  AVS_RETURN_IF_ERROR(Need(field, 8, "uint64"));
  uint64_t x = 0;
  for (int i = 7; i >= 0; --i) x = (x << 8) | static_cast<uint8_t>(data_[pos_ + i]);
  *v = x;
  pos_ += 8;
  return absl::OkStatus();
}

absl::Status ByteReader::Length32(const char* field, uint32_t* n) {
  const uint64_t at = offset();
  AVS_RETURN_IF_ERROR(U32(field, n));
  if (*n > remaining()) {
    return absl::DataLossError(absl::StrCat("offset ", at, ": ", field, ": length ", *n, " runs past the record end (",
                                            remaining(), " left)"));
  }
  return absl::OkStatus();
}

absl::Status ByteReader::StringView(const char* field, std::string_view* v) {
  uint32_t n = 0;
  AVS_RETURN_IF_ERROR(Length32(field, &n));
  *v = data_.substr(pos_, n);
  pos_ += n;
  return absl::OkStatus();
}

absl::Status ByteReader::String(const char* field, std::string* v) {
  std::string_view view;
  AVS_RETURN_IF_ERROR(StringView(field, &view));
  v->assign(view);
  return absl::OkStatus();
}

absl::Status ByteReader::Bytes64(const char* field, std::string_view* v) {
  const uint64_t at = offset();
  uint64_t n = 0;
  AVS_RETURN_IF_ERROR(U64(field, &n));
  if (n > remaining()) {
    return absl::DataLossError(
        absl::StrCat("offset ", at, ": ", field, ": length ", n, " runs past the record end (", remaining(), " left)"));
  }
  *v = data_.substr(pos_, n);
  pos_ += n;
  return absl::OkStatus();
}

absl::Status ByteReader::StringMap(const char* field, std::map<std::string, std::string>* v) {
  std::string_view bytes;
  const uint64_t at = offset() + 4;
  AVS_RETURN_IF_ERROR(StringView(field, &bytes));
  ByteReader entries(bytes, at);
  v->clear();
  while (entries.remaining() > 0) {
    std::string key, value;
    AVS_RETURN_IF_ERROR(entries.String(field, &key));
    AVS_RETURN_IF_ERROR(entries.String(field, &value));
    if (!v->emplace(std::move(key), std::move(value)).second) {
      return entries.Error(absl::StrCat(field, ": duplicate key"));
    }
  }
  return absl::OkStatus();
}

absl::Status ByteReader::U16U64Map(const char* field, std::map<uint16_t, uint64_t>* v) {
  std::string_view bytes;
  const uint64_t at = offset() + 4;
  AVS_RETURN_IF_ERROR(StringView(field, &bytes));
  if (bytes.size() % 10 != 0) {
    return absl::DataLossError(
        absl::StrCat("offset ", at, ": ", field, ": map of ", bytes.size(), " bytes is not a whole number of entries"));
  }
  ByteReader entries(bytes, at);
  v->clear();
  while (entries.remaining() > 0) {
    uint16_t key = 0;
    uint64_t value = 0;
    AVS_RETURN_IF_ERROR(entries.U16(field, &key));
    AVS_RETURN_IF_ERROR(entries.U64(field, &value));
    if (!v->emplace(key, value).second) return entries.Error(absl::StrCat(field, ": duplicate key ", key));
  }
  return absl::OkStatus();
}

std::string_view ByteReader::Rest() {
  std::string_view rest = data_.substr(pos_);
  pos_ = data_.size();
  return rest;
}

// ---------------------------------------------------------------------------

absl::StatusOr<Header> ParseHeader(std::string_view content, uint64_t offset) {
  ByteReader r(content, offset);
  Header h;
  AVS_RETURN_IF_ERROR(r.String("Header.profile", &h.profile));
  AVS_RETURN_IF_ERROR(r.String("Header.library", &h.library));
  return h;
}

absl::StatusOr<Footer> ParseFooter(std::string_view content, uint64_t offset) {
  ByteReader r(content, offset);
  Footer f;
  AVS_RETURN_IF_ERROR(r.U64("Footer.summary_start", &f.summary_start));
  AVS_RETURN_IF_ERROR(r.U64("Footer.summary_offset_start", &f.summary_offset_start));
  AVS_RETURN_IF_ERROR(r.U32("Footer.summary_crc", &f.summary_crc));
  return f;
}

absl::StatusOr<Schema> ParseSchema(std::string_view content, uint64_t offset) {
  ByteReader r(content, offset);
  Schema s;
  AVS_RETURN_IF_ERROR(r.U16("Schema.id", &s.id));
  AVS_RETURN_IF_ERROR(r.String("Schema.name", &s.name));
  AVS_RETURN_IF_ERROR(r.String("Schema.encoding", &s.encoding));
  AVS_RETURN_IF_ERROR(r.String("Schema.data", &s.data));
  return s;
}

absl::StatusOr<Channel> ParseChannel(std::string_view content, uint64_t offset) {
  ByteReader r(content, offset);
  Channel c;
  AVS_RETURN_IF_ERROR(r.U16("Channel.id", &c.id));
  AVS_RETURN_IF_ERROR(r.U16("Channel.schema_id", &c.schema_id));
  AVS_RETURN_IF_ERROR(r.String("Channel.topic", &c.topic));
  AVS_RETURN_IF_ERROR(r.String("Channel.message_encoding", &c.message_encoding));
  AVS_RETURN_IF_ERROR(r.StringMap("Channel.metadata", &c.metadata));
  return c;
}

absl::StatusOr<MessageRecord> ParseMessage(std::string_view content, uint64_t offset) {
  ByteReader r(content, offset);
  MessageRecord m;
  AVS_RETURN_IF_ERROR(r.U16("Message.channel_id", &m.channel_id));
  AVS_RETURN_IF_ERROR(r.U32("Message.sequence", &m.sequence));
  AVS_RETURN_IF_ERROR(r.U64("Message.log_time", &m.log_time));
  AVS_RETURN_IF_ERROR(r.U64("Message.publish_time", &m.publish_time));
  m.data = r.Rest();
  return m;
}

absl::StatusOr<ChunkRecord> ParseChunk(std::string_view content, uint64_t offset) {
  ByteReader r(content, offset);
  ChunkRecord c;
  AVS_RETURN_IF_ERROR(r.U64("Chunk.message_start_time", &c.message_start_time));
  AVS_RETURN_IF_ERROR(r.U64("Chunk.message_end_time", &c.message_end_time));
  AVS_RETURN_IF_ERROR(r.U64("Chunk.uncompressed_size", &c.uncompressed_size));
  AVS_RETURN_IF_ERROR(r.U32("Chunk.uncompressed_crc", &c.uncompressed_crc));
  AVS_RETURN_IF_ERROR(r.String("Chunk.compression", &c.compression));
  AVS_RETURN_IF_ERROR(r.Bytes64("Chunk.records", &c.records));
  return c;
}

absl::StatusOr<MessageIndex> ParseMessageIndex(std::string_view content, uint64_t offset) {
  ByteReader r(content, offset);
  MessageIndex m;
  AVS_RETURN_IF_ERROR(r.U16("MessageIndex.channel_id", &m.channel_id));
  const uint64_t at = r.offset() + 4;
  std::string_view bytes;
  AVS_RETURN_IF_ERROR(r.StringView("MessageIndex.records", &bytes));
  if (bytes.size() % 16 != 0) {
    return absl::DataLossError(absl::StrCat("offset ", at, ": MessageIndex.records: array of ", bytes.size(),
                                            " bytes is not a whole number of (log_time, offset) entries"));
  }
  ByteReader entries(bytes, at);
  m.entries.resize(bytes.size() / 16);
  for (auto& [t, o] : m.entries) {
    AVS_RETURN_IF_ERROR(entries.U64("MessageIndex.log_time", &t));
    AVS_RETURN_IF_ERROR(entries.U64("MessageIndex.offset", &o));
  }
  return m;
}

absl::StatusOr<ChunkIndex> ParseChunkIndex(std::string_view content, uint64_t offset) {
  ByteReader r(content, offset);
  ChunkIndex c;
  AVS_RETURN_IF_ERROR(r.U64("ChunkIndex.message_start_time", &c.message_start_time));
  AVS_RETURN_IF_ERROR(r.U64("ChunkIndex.message_end_time", &c.message_end_time));
  AVS_RETURN_IF_ERROR(r.U64("ChunkIndex.chunk_start_offset", &c.chunk_start_offset));
  AVS_RETURN_IF_ERROR(r.U64("ChunkIndex.chunk_length", &c.chunk_length));
  AVS_RETURN_IF_ERROR(r.U16U64Map("ChunkIndex.message_index_offsets", &c.message_index_offsets));
  AVS_RETURN_IF_ERROR(r.U64("ChunkIndex.message_index_length", &c.message_index_length));
  AVS_RETURN_IF_ERROR(r.String("ChunkIndex.compression", &c.compression));
  AVS_RETURN_IF_ERROR(r.U64("ChunkIndex.compressed_size", &c.compressed_size));
  AVS_RETURN_IF_ERROR(r.U64("ChunkIndex.uncompressed_size", &c.uncompressed_size));
  return c;
}

absl::StatusOr<AttachmentIndex> ParseAttachmentIndex(std::string_view content, uint64_t offset) {
  ByteReader r(content, offset);
  AttachmentIndex a;
  AVS_RETURN_IF_ERROR(r.U64("AttachmentIndex.offset", &a.offset));
  AVS_RETURN_IF_ERROR(r.U64("AttachmentIndex.length", &a.length));
  AVS_RETURN_IF_ERROR(r.U64("AttachmentIndex.log_time", &a.log_time));
  AVS_RETURN_IF_ERROR(r.U64("AttachmentIndex.create_time", &a.create_time));
  AVS_RETURN_IF_ERROR(r.U64("AttachmentIndex.data_size", &a.data_size));
  AVS_RETURN_IF_ERROR(r.String("AttachmentIndex.name", &a.name));
  AVS_RETURN_IF_ERROR(r.String("AttachmentIndex.content_type", &a.content_type));
  return a;
}

absl::StatusOr<Statistics> ParseStatistics(std::string_view content, uint64_t offset) {
  ByteReader r(content, offset);
  Statistics s;
  AVS_RETURN_IF_ERROR(r.U64("Statistics.message_count", &s.message_count));
  AVS_RETURN_IF_ERROR(r.U16("Statistics.schema_count", &s.schema_count));
  AVS_RETURN_IF_ERROR(r.U32("Statistics.channel_count", &s.channel_count));
  AVS_RETURN_IF_ERROR(r.U32("Statistics.attachment_count", &s.attachment_count));
  AVS_RETURN_IF_ERROR(r.U32("Statistics.metadata_count", &s.metadata_count));
  AVS_RETURN_IF_ERROR(r.U32("Statistics.chunk_count", &s.chunk_count));
  AVS_RETURN_IF_ERROR(r.U64("Statistics.message_start_time", &s.message_start_time));
  AVS_RETURN_IF_ERROR(r.U64("Statistics.message_end_time", &s.message_end_time));
  AVS_RETURN_IF_ERROR(r.U16U64Map("Statistics.channel_message_counts", &s.channel_message_counts));
  return s;
}

absl::StatusOr<Metadata> ParseMetadata(std::string_view content, uint64_t offset) {
  ByteReader r(content, offset);
  Metadata m;
  AVS_RETURN_IF_ERROR(r.String("Metadata.name", &m.name));
  AVS_RETURN_IF_ERROR(r.StringMap("Metadata.metadata", &m.metadata));
  return m;
}

absl::StatusOr<MetadataIndex> ParseMetadataIndex(std::string_view content, uint64_t offset) {
  ByteReader r(content, offset);
  MetadataIndex m;
  AVS_RETURN_IF_ERROR(r.U64("MetadataIndex.offset", &m.offset));
  AVS_RETURN_IF_ERROR(r.U64("MetadataIndex.length", &m.length));
  AVS_RETURN_IF_ERROR(r.String("MetadataIndex.name", &m.name));
  return m;
}

absl::StatusOr<SummaryOffset> ParseSummaryOffset(std::string_view content, uint64_t offset) {
  ByteReader r(content, offset);
  SummaryOffset s;
  AVS_RETURN_IF_ERROR(r.U8("SummaryOffset.group_opcode", &s.group_opcode));
  AVS_RETURN_IF_ERROR(r.U64("SummaryOffset.group_start", &s.group_start));
  AVS_RETURN_IF_ERROR(r.U64("SummaryOffset.group_length", &s.group_length));
  return s;
}

absl::StatusOr<uint32_t> ParseDataEnd(std::string_view content, uint64_t offset) {
  ByteReader r(content, offset);
  uint32_t crc = 0;
  AVS_RETURN_IF_ERROR(r.U32("DataEnd.data_section_crc", &crc));
  return crc;
}

absl::StatusOr<bool> RecordWalker::Next(RecordView* out) {
  if (pos_ == data_.size()) return false;
  const size_t left = data_.size() - pos_;
  if (left < kRecordPrefixBytes) {
    return absl::DataLossError(absl::StrCat("offset ", offset(), ": truncated record prefix (", left, " of 9 bytes)"));
  }
  ByteReader prefix(data_.substr(pos_, kRecordPrefixBytes), offset());
  uint8_t opcode = 0;
  uint64_t length = 0;
  (void)prefix.U8("opcode", &opcode);
  (void)prefix.U64("length", &length);
  if (length > left - kRecordPrefixBytes) {
    return absl::DataLossError(absl::StrCat("offset ", offset(), ": ", OpcodeName(opcode), " record of ", length,
                                            " bytes runs past the end (", left - kRecordPrefixBytes, " left)"));
  }
  out->opcode = opcode;
  out->offset = offset();
  out->content = data_.substr(pos_ + kRecordPrefixBytes, length);
  pos_ += kRecordPrefixBytes + length;
  return true;
}

}  // namespace avs::onboard::recorder::mcap
