// Writes one MCAP file (https://mcap.dev/spec) with chunked, indexed data:
//
//   magic, Header, { Chunk(Schema*, Channel*, Message*), MessageIndex* per chunk,
//   Metadata* }, DataEnd(data CRC), summary { Schema*, Channel*, ChunkIndex*,
//   MetadataIndex*, Statistics }, SummaryOffset per group, Footer(summary CRC), magic
//
// Chunks are uncompressed (compression "") and carry the CRC32 of their records.
// A chunk is written when it reaches `chunk_bytes` or on FlushChunk(); until then
// its records live in memory. Everything before the open chunk can be recovered
// from a file whose writer died (McapReader::Open with kRecover), so FlushChunk()
// bounds what a crash can lose. Checkpoint() additionally writes a complete summary
// and footer, making the file on disk a valid, indexed MCAP at that instant; the
// next chunk written truncates that tail away and carries on, so a long recording
// stays a single file that tools can open at any checkpoint.
//
// Not thread-safe: one thread owns a writer (the Recorder's writer thread).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "onboard/recorder/mcap/crc32.h"
#include "onboard/recorder/mcap/mcap_records.h"

namespace avs::onboard::recorder::mcap {

struct McapWriterOptions {
  // Target uncompressed size of a chunk's records, bytes. A message larger than
  // this gets a chunk of its own.
  uint64_t chunk_bytes = 1 << 20;
  // Header fields. The profile is empty: protobuf has no well-known MCAP profile.
  std::string profile;
  std::string library = "avs-mcap 1";
  // fdatasync() the file on Checkpoint() and Close().
  bool sync = true;
};

class McapWriter {
 public:
  // Creates `path` (which must not exist yet) and writes magic and Header.
  static absl::StatusOr<std::unique_ptr<McapWriter>> Create(const std::string& path, McapWriterOptions options);
  // Closes the file if Close() was not called (errors are lost then).
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Registers a schema; returns its id (1, 2, ...). The record goes into the open chunk.
  absl::StatusOr<uint16_t> AddSchema(std::string name, std::string encoding, std::string data);
  // Registers a channel on a registered schema (or 0 for none); returns its id (1, 2, ...).
  absl::StatusOr<uint16_t> AddChannel(std::string topic, std::string message_encoding, uint16_t schema_id,
                                      std::map<std::string, std::string> metadata = {});
  // Appends a message to the open chunk; times are nanoseconds.
  absl::Status WriteMessage(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
                            std::string_view data);
  // Writes a Metadata record (outside chunks; closes the open chunk first).
  absl::Status AddMetadata(std::string name, std::map<std::string, std::string> metadata);

  // Writes the open chunk and its message indexes, and hands everything to the OS.
  absl::Status FlushChunk();
  // FlushChunk(), then DataEnd, summary and footer: the file is complete on disk.
  absl::Status Checkpoint();
  // Checkpoint() and close. Idempotent; later calls to other methods fail.
  absl::Status Close();

  // Bytes the file would have if the open chunk were written now (no summary).
  uint64_t data_bytes() const;
  uint64_t message_count() const { return statistics_.message_count; }
  const std::string& path() const { return path_; }

 private:
  class Sink;
  McapWriter(std::string path, McapWriterOptions options, std::unique_ptr<Sink> sink);

  absl::Status CheckOpen() const;
  // Appends bytes to the data section (and its CRC), first dropping any checkpoint tail.
  absl::Status WriteData(std::string_view bytes);
  std::string BuildSummaryAndFooter(uint64_t summary_start) const;

  const std::string path_;
  const McapWriterOptions options_;
  std::unique_ptr<Sink> sink_;
  bool closed_ = false;
  absl::Status error_;  // sticky: once an I/O error happened, every call returns it

  Crc32 data_crc_;
  uint64_t data_offset_ = 0;   // file size of the data section written so far
  bool tail_on_disk_ = false;  // a checkpoint's DataEnd+summary+footer follows data_offset_

  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::vector<MetadataIndex> metadata_indexes_;
  Statistics statistics_;

  // The open chunk.
  std::string chunk_records_;
  Crc32 chunk_crc_;
  uint64_t chunk_start_time_ = 0;
  uint64_t chunk_end_time_ = 0;
  bool chunk_has_messages_ = false;
  std::map<uint16_t, MessageIndex> chunk_message_indexes_;
};

}  // namespace avs::onboard::recorder::mcap
