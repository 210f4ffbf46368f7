#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "avs/v1/command.pb.h"
#include "avs/v1/telemetry.pb.h"
#include "google/protobuf/util/message_differencer.h"
#include "onboard/recorder/mcap/crc32.h"
#include "onboard/recorder/mcap/mcap_reader.h"
#include "onboard/recorder/mcap/mcap_records.h"
#include "onboard/recorder/mcap/mcap_writer.h"
#include "onboard/recorder/mcap/protobuf_schema.h"
#include "onboard/recorder/mcap/test_messages.h"

namespace avs::onboard::recorder::mcap {
namespace {

using ::testing::HasSubstr;
using testing::MakeCommand;
using testing::MakeOdometry;
using testing::MakeScan;

namespace fs = std::filesystem;

std::string TempPath(const std::string& name) {
  static const testing::ScopedTempDir dir;  // removed at exit
  fs::remove(dir.File(name));
  return dir.File(name);
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

struct Written {
  std::string topic;
  uint32_t sequence;
  uint64_t log_time;
  uint64_t publish_time;
  std::string data;
};

// A writer with the two schemas and channels used below.
struct TestFile {
  std::unique_ptr<McapWriter> writer;
  uint16_t telemetry = 0;
  uint16_t commands = 0;
  std::vector<Written> written;

  explicit TestFile(const std::string& path, uint64_t chunk_bytes = 16 * 1024) {
    McapWriterOptions options;
    options.chunk_bytes = chunk_bytes;
    options.sync = false;
    auto w = McapWriter::Create(path, options);
    EXPECT_TRUE(w.ok()) << w.status();
    writer = *std::move(w);
    const uint16_t ts =
        *writer->AddSchema("avs.v1.Telemetry", "protobuf", FileDescriptorSetFor(v1::Telemetry::descriptor()));
    const uint16_t cs =
        *writer->AddSchema("avs.v1.Command", "protobuf", FileDescriptorSetFor(v1::Command::descriptor()));
    telemetry = *writer->AddChannel("/telemetry", "protobuf", ts, {{"robot", "r1"}});
    commands = *writer->AddChannel("/commands", "protobuf", cs);
  }

  void Write(uint16_t channel, const google::protobuf::Message& m, uint64_t log_time) {
    const std::string data = m.SerializeAsString();
    const uint32_t seq = static_cast<uint32_t>(written.size());
    ASSERT_TRUE(writer->WriteMessage(channel, seq, log_time, log_time + 7, data).ok());
    written.push_back({channel == telemetry ? "/telemetry" : "/commands", seq, log_time, log_time + 7, data});
  }

  // Scans, odometry and commands; log times from two "threads" that interleave
  // slightly out of order, as the link and laser threads do.
  void WriteMix(int n) {
    for (int i = 0; i < n; ++i) {
      const uint64_t t = 1'700'000'000'000'000'000ull + static_cast<uint64_t>(i) * 10'000'000;
      Write(telemetry, MakeScan(static_cast<uint64_t>(i), t), t);
      Write(telemetry, MakeOdometry(static_cast<uint64_t>(i), t - 3'000'000), t - 3'000'000);
      if (i % 10 == 0) Write(commands, MakeCommand(static_cast<uint64_t>(i) + 1, t), t + 1);
    }
  }

  std::vector<Written> InLogTimeOrder() const {
    std::vector<Written> sorted = written;
    std::stable_sort(sorted.begin(), sorted.end(),
                     [](const Written& a, const Written& b) { return a.log_time < b.log_time; });
    return sorted;
  }
};

std::vector<Written> ReadAll(const McapReader& reader, absl::Status* status) {
  std::vector<Written> out;
  *status = reader.ForEachMessage([&](const MessageView& m) {
    out.push_back({m.channel->topic, m.sequence, m.log_time, m.publish_time, std::string(m.data)});
    return absl::OkStatus();
  });
  return out;
}

void ExpectSameMessages(const std::vector<Written>& got, const std::vector<Written>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].topic, want[i].topic) << i;
    EXPECT_EQ(got[i].sequence, want[i].sequence) << i;
    EXPECT_EQ(got[i].log_time, want[i].log_time) << i;
    EXPECT_EQ(got[i].publish_time, want[i].publish_time) << i;
    EXPECT_TRUE(got[i].data == want[i].data) << "payload " << i << " differs";
  }
}

TEST(Crc32Test, MatchesTheStandardCheckValueAndIsIncremental) {
  EXPECT_EQ(Crc32::Of("123456789"), 0xCBF43926u);
  EXPECT_EQ(Crc32::Of(""), 0u);
  std::mt19937 rng(7);
  std::string data(1000, '\0');
  for (char& c : data) c = static_cast<char>(rng());
  const uint32_t whole = Crc32::Of(data);
  for (size_t split : {0, 1, 3, 7, 8, 9, 500, 999, 1000}) {
    Crc32 crc;
    crc.Update(std::string_view(data).substr(0, split));
    crc.Update(std::string_view(data).substr(split));
    EXPECT_EQ(crc.value(), whole) << split;
  }
}

TEST(McapRoundTripTest, MessagesSchemasChannelsAndStatisticsSurvive) {
  const std::string path = TempPath("roundtrip.mcap");
  TestFile file(path);
  file.WriteMix(200);
  ASSERT_TRUE(file.writer->AddMetadata("avs.recorder", {{"dropped", "0"}}).ok());
  ASSERT_TRUE(file.writer->Close().ok());

  auto reader = McapReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status();
  const McapReader& r = **reader;
  EXPECT_TRUE(r.indexed());
  EXPECT_EQ(r.header().library, "avs-mcap 1");
  ASSERT_TRUE(r.Verify().ok()) << r.Verify();

  ASSERT_EQ(r.schemas().size(), 2u);
  const Schema& ts = r.schemas().at(1);
  EXPECT_EQ(ts.name, "avs.v1.Telemetry");
  EXPECT_EQ(ts.encoding, "protobuf");
  ASSERT_EQ(r.channels().size(), 2u);
  const Channel& tc = r.channels().at(file.telemetry);
  EXPECT_EQ(tc.topic, "/telemetry");
  EXPECT_EQ(tc.message_encoding, "protobuf");
  EXPECT_EQ(tc.schema_id, 1);
  EXPECT_EQ(tc.metadata.at("robot"), "r1");
  EXPECT_EQ(r.channels().at(file.commands).schema_id, 2);

  ASSERT_TRUE(r.statistics().has_value());
  EXPECT_EQ(r.statistics()->message_count, file.written.size());
  EXPECT_EQ(r.statistics()->channel_message_counts.at(file.commands), 20u);
  EXPECT_EQ(r.statistics()->chunk_count, r.chunk_indexes().size());
  EXPECT_GT(r.chunk_indexes().size(), 10u) << "16 KiB chunks should split ~650 KB of scans";
  const std::vector<Written> order = file.InLogTimeOrder();
  EXPECT_EQ(r.statistics()->message_start_time, order.front().log_time);
  EXPECT_EQ(r.statistics()->message_end_time, order.back().log_time);

  absl::Status status;
  ExpectSameMessages(ReadAll(r, &status), order);
  EXPECT_TRUE(status.ok()) << status;

  auto metadata = r.ReadMetadata();
  ASSERT_TRUE(metadata.ok()) << metadata.status();
  ASSERT_EQ(metadata->size(), 1u);
  EXPECT_EQ((*metadata)[0].name, "avs.recorder");
  EXPECT_EQ((*metadata)[0].metadata.at("dropped"), "0");
}

TEST(McapRoundTripTest, EmbeddedSchemaDecodesWithoutGeneratedCode) {
  const std::string path = TempPath("schema.mcap");
  TestFile file(path);
  file.WriteMix(3);
  ASSERT_TRUE(file.writer->Close().ok());
  auto reader = McapReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status();
  std::map<uint16_t, std::unique_ptr<ProtobufSchema>> decoders;
  for (const auto& [id, schema] : (*reader)->schemas()) {
    auto decoder = ProtobufSchema::Parse(schema);
    ASSERT_TRUE(decoder.ok()) << decoder.status();
    EXPECT_EQ((*decoder)->descriptor()->full_name(), schema.name);
    decoders[id] = *std::move(decoder);
  }
  int telemetry = 0;
  const absl::Status s = (*reader)->ForEachMessage([&](const MessageView& m) {
    auto dynamic = decoders.at(m.schema->id)->Decode(m.data);
    EXPECT_TRUE(dynamic.ok()) << dynamic.status();
    // The dynamic message, re-encoded, is the generated one: nothing was lost.
    if (m.schema->name == "avs.v1.Telemetry") {
      auto generated = ParseAs<v1::Telemetry>(m);
      EXPECT_TRUE(generated.ok()) << generated.status();
      v1::Telemetry roundtrip;
      EXPECT_TRUE(roundtrip.ParseFromString((*dynamic)->SerializeAsString()));
      EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(roundtrip, *generated));
      EXPECT_FALSE(ParseAs<v1::Command>(m).ok()) << "schema name must be checked";
      ++telemetry;
    }
    return absl::OkStatus();
  });
  EXPECT_TRUE(s.ok()) << s;
  EXPECT_EQ(telemetry, 6);
}

TEST(McapRoundTripTest, EmptyFileIsValid) {
  const std::string path = TempPath("empty.mcap");
  auto writer = McapWriter::Create(path, {});
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE((*writer)->Close().ok());
  auto reader = McapReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_TRUE((*reader)->Verify().ok());
  EXPECT_EQ((*reader)->statistics()->message_count, 0u);
  absl::Status status;
  EXPECT_TRUE(ReadAll(**reader, &status).empty());
  EXPECT_TRUE(status.ok());
}

TEST(McapWriterTest, RejectsUnknownIdsAndExistingFiles) {
  const std::string path = TempPath("ids.mcap");
  auto writer = McapWriter::Create(path, {});
  ASSERT_TRUE(writer.ok());
  EXPECT_EQ((*writer)->AddChannel("/x", "protobuf", 9).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ((*writer)->WriteMessage(3, 0, 0, 0, "x").code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(McapWriter::Create(path, {}).status().code(), absl::StatusCode::kAlreadyExists);
  ASSERT_TRUE((*writer)->Close().ok());
  EXPECT_EQ((*writer)->WriteMessage(1, 0, 0, 0, "x").code(), absl::StatusCode::kFailedPrecondition);
}

TEST(McapWriterTest, CheckpointLeavesAValidFileAndWritingContinues) {
  const std::string path = TempPath("checkpoint.mcap");
  TestFile file(path, 4096);
  file.WriteMix(20);
  ASSERT_TRUE(file.writer->Checkpoint().ok());
  {
    auto reader = McapReader::Open(path);
    ASSERT_TRUE(reader.ok()) << reader.status();
    EXPECT_TRUE((*reader)->Verify().ok()) << (*reader)->Verify();
    EXPECT_EQ((*reader)->statistics()->message_count, file.written.size());
  }
  const size_t at_checkpoint = file.written.size();
  file.WriteMix(20);
  ASSERT_TRUE(file.writer->FlushChunk().ok());
  {
    // The checkpoint's tail is gone; the file is now an unfinished one.
    EXPECT_THAT(McapReader::Open(path).status().message(), HasSubstr("no trailing magic"));
    auto reader = McapReader::Open(path, OpenMode::kRecover);
    ASSERT_TRUE(reader.ok()) << reader.status();
    EXPECT_EQ((*reader)->recovery().messages, file.written.size());
    EXPECT_GT(file.written.size(), at_checkpoint);
  }
  ASSERT_TRUE(file.writer->Close().ok());
  auto reader = McapReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status();
  ASSERT_TRUE((*reader)->Verify().ok()) << (*reader)->Verify();
  absl::Status status;
  ExpectSameMessages(ReadAll(**reader, &status), file.InLogTimeOrder());
  EXPECT_TRUE(status.ok()) << status;
}

// ---- Corruption and truncation ----

class McapCorruptionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = TempPath("good.mcap");
    TestFile file(path_, 8192);
    file.WriteMix(30);
    ASSERT_TRUE(file.writer->Close().ok());
    expected_ = file.InLogTimeOrder();
    written_ = file.written;
    good_ = ReadFile(path_);
    auto reader = McapReader::Open(path_);
    ASSERT_TRUE(reader.ok());
    chunks_ = (*reader)->chunk_indexes();
    ASSERT_GE(chunks_.size(), 4u);
    // The summary starts right after DataEnd.
    const uint64_t footer = good_.size() - kMagic.size() - kFooterRecordBytes;
    auto parsed = ParseFooter(std::string_view(good_).substr(footer + kRecordPrefixBytes, 20), footer);
    ASSERT_TRUE(parsed.ok());
    data_end_ = parsed->summary_start;
  }

  // Writes `bytes` to a scratch file and returns its path.
  std::string Scratch(const std::string& bytes) {
    const std::string path = TempPath("bad.mcap");
    WriteFile(path, bytes);
    return path;
  }

  // The first error of: opening (indexed), verifying, reading every message.
  absl::Status FirstError(const std::string& path) {
    auto reader = McapReader::Open(path);
    if (!reader.ok()) return reader.status();
    if (absl::Status s = (*reader)->Verify(); !s.ok()) return s;
    absl::Status s;
    ReadAll(**reader, &s);
    return s;
  }

  std::string path_;
  std::string good_;
  std::vector<Written> expected_;  // in log-time order
  std::vector<Written> written_;   // in write order
  std::vector<ChunkIndex> chunks_;
  uint64_t data_end_ = 0;  // end of the DataEnd record
};

TEST_F(McapCorruptionTest, ChunkCrcMismatchNamesTheChunkOffset) {
  std::string bad = good_;
  const ChunkIndex& c = chunks_[2];
  bad[c.chunk_start_offset + c.chunk_length - 5] ^= 0x40;  // inside the records
  const std::string path = Scratch(bad);

  auto reader = McapReader::Open(path);
  ASSERT_TRUE(reader.ok()) << "the summary is intact: " << reader.status();
  absl::Status status;
  const std::vector<Written> got = ReadAll(**reader, &status);
  EXPECT_EQ(status.code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(status.message(), HasSubstr(absl::StrCat("offset ", c.chunk_start_offset, ": chunk CRC mismatch")));
  EXPECT_THAT(status.message(), HasSubstr(path));
  EXPECT_LT(got.size(), expected_.size());

  const absl::Status verify = (*reader)->Verify();
  EXPECT_THAT(verify.message(), HasSubstr(absl::StrCat("offset ", c.chunk_start_offset, ": chunk CRC mismatch")));
}

TEST_F(McapCorruptionTest, SummaryCrcMismatchIsAnOpenError) {
  auto reader = McapReader::Open(path_);
  ASSERT_TRUE(reader.ok());
  std::string bad = good_;
  // A byte in the last chunk index's compressed_size.
  bad[good_.size() - 8 - kFooterRecordBytes - 200] ^= 0x01;
  const absl::Status s = McapReader::Open(Scratch(bad)).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(s.message(), HasSubstr("summary CRC mismatch"));
}

TEST_F(McapCorruptionTest, DataSectionCrcMismatchIsFoundByVerify) {
  std::string bad = good_;
  // The first byte of the Header's library string: covered only by the data CRC.
  bad[kMagic.size() + kRecordPrefixBytes + 4 + 4] ^= 0x20;
  const std::string path = Scratch(bad);
  auto reader = McapReader::Open(path);
  ASSERT_TRUE(reader.ok());
  const absl::Status s = (*reader)->Verify();
  EXPECT_EQ(s.code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(s.message(), HasSubstr("data section CRC mismatch"));
}

TEST_F(McapCorruptionTest, BadMagicAndHugeLengthsAreErrorsWithOffsets) {
  std::string bad = good_;
  bad[1] = 'X';
  EXPECT_THAT(McapReader::Open(Scratch(bad)).status().message(), HasSubstr("offset 0: not an MCAP file"));
  EXPECT_THAT(McapReader::Open(Scratch(bad), OpenMode::kRecover).status().message(),
              HasSubstr("offset 0: not an MCAP file"));

  // A chunk record whose length field claims far more than the file holds.
  bad = good_;
  const uint64_t at = chunks_[1].chunk_start_offset;
  for (int i = 1; i <= 8; ++i) bad[at + i] = static_cast<char>(0xFF);
  const std::string path = Scratch(bad);
  EXPECT_THAT(FirstError(path).message(), HasSubstr(absl::StrCat("offset ", at)));
  auto recovered = McapReader::Open(path, OpenMode::kRecover);
  ASSERT_TRUE(recovered.ok());
  EXPECT_EQ((*recovered)->recovery().valid_bytes, at);
  EXPECT_THAT((*recovered)->recovery().stop_reason.message(),
              HasSubstr(absl::StrCat("offset ", at, ": Chunk record of 18446744073709551615 bytes runs past")));
  EXPECT_EQ((*recovered)->recovery().chunks, 1u);
}

TEST_F(McapCorruptionTest, EverySingleByteFlipIsDetected) {
  std::mt19937 rng(1234);
  for (int trial = 0; trial < 400; ++trial) {
    std::string bad = good_;
    const size_t at = std::uniform_int_distribution<size_t>(0, bad.size() - 1)(rng);
    bad[at] ^= static_cast<char>(1 << std::uniform_int_distribution<int>(0, 7)(rng));
    const std::string path = Scratch(bad);
    EXPECT_FALSE(FirstError(path).ok()) << "flip at offset " << at << " went unnoticed";
    // Recovery never fails once the header is readable, and never invents messages.
    auto recovered = McapReader::Open(path, OpenMode::kRecover);
    if (recovered.ok()) {
      absl::Status s;
      EXPECT_LE(ReadAll(**recovered, &s).size(), expected_.size());
    }
  }
}

TEST_F(McapCorruptionTest, RandomGarbageNeverCrashesOrHangs) {
  std::mt19937 rng(99);
  for (int trial = 0; trial < 200; ++trial) {
    std::string junk = good_.substr(0, std::uniform_int_distribution<size_t>(0, good_.size())(rng));
    const int edits = std::uniform_int_distribution<int>(1, 40)(rng);
    for (int i = 0; i < edits && !junk.empty(); ++i) {
      junk[std::uniform_int_distribution<size_t>(0, junk.size() - 1)(rng)] = static_cast<char>(rng());
    }
    const std::string path = Scratch(junk);
    (void)FirstError(path);
    auto recovered = McapReader::Open(path, OpenMode::kRecover);
    if (recovered.ok()) {
      absl::Status s;
      ReadAll(**recovered, &s);
    }
  }
}

TEST_F(McapCorruptionTest, TruncatedFilesRecoverEveryCompleteChunk) {
  // Messages per chunk, counted from the Message Index records after each chunk.
  std::vector<size_t> per_chunk;
  for (const ChunkIndex& c : chunks_) {
    size_t n = 0;
    for (const auto& [channel, offset] : c.message_index_offsets) {
      RecordWalker walker(std::string_view(good_).substr(offset), offset);
      RecordView rec;
      ASSERT_TRUE(*walker.Next(&rec));
      auto index = ParseMessageIndex(rec.content, rec.content_offset());
      ASSERT_TRUE(index.ok()) << index.status();
      n += index->entries.size();
    }
    per_chunk.push_back(n);
  }
  const uint64_t header_end = kMagic.size() + kRecordPrefixBytes + 4 + 4 + std::string("avs-mcap 1").size();
  // Cut points all through the file, densely near the start and around chunk ends.
  std::set<size_t> cuts;
  for (size_t cut = 0; cut < good_.size(); cut += (cut < 200 ? 1 : 89)) cuts.insert(cut);
  for (const ChunkIndex& c : chunks_) {
    for (int d = -2; d <= 2; ++d) cuts.insert(c.chunk_start_offset + c.chunk_length + d);
  }
  for (const size_t cut : cuts) {
    if (cut >= good_.size()) continue;
    const std::string path = Scratch(good_.substr(0, cut));
    const absl::Status open = McapReader::Open(path).status();
    EXPECT_EQ(open.code(), absl::StatusCode::kDataLoss) << cut << ": " << open;
    EXPECT_THAT(open.message(), HasSubstr("offset ")) << cut;

    auto recovered = McapReader::Open(path, OpenMode::kRecover);
    if (cut < header_end) {
      EXPECT_FALSE(recovered.ok()) << cut;
      continue;
    }
    ASSERT_TRUE(recovered.ok()) << cut << ": " << recovered.status();
    if (cut >= data_end_) {
      // Only the summary is cut: the data section is whole.
      EXPECT_TRUE((*recovered)->recovery().stop_reason.ok()) << cut;
      EXPECT_EQ((*recovered)->recovery().messages, expected_.size()) << cut;
      continue;
    }
    size_t want = 0;
    uint64_t whole_end = header_end;
    for (size_t k = 0; k < chunks_.size(); ++k) {
      if (chunks_[k].chunk_start_offset + chunks_[k].chunk_length > cut) break;
      want += per_chunk[k];
      whole_end = chunks_[k].chunk_start_offset + chunks_[k].chunk_length;
    }
    const RecoveryReport& report = (*recovered)->recovery();
    EXPECT_FALSE(report.stop_reason.ok()) << cut;
    EXPECT_GE(report.valid_bytes, whole_end) << cut;
    EXPECT_LE(report.valid_bytes, cut) << cut;
    EXPECT_THAT(report.stop_reason.message(), HasSubstr(absl::StrCat("offset ", report.valid_bytes))) << cut;

    // Exactly the first `want` messages written (chunks hold them in write order).
    std::vector<Written> first(written_.begin(), written_.begin() + static_cast<std::ptrdiff_t>(want));
    std::stable_sort(first.begin(), first.end(),
                     [](const Written& a, const Written& b) { return a.log_time < b.log_time; });
    absl::Status s;
    const std::vector<Written> got = ReadAll(**recovered, &s);
    ASSERT_TRUE(s.ok()) << cut << ": " << s;
    EXPECT_EQ(report.messages, want) << cut;
    ExpectSameMessages(got, first);
  }
}

// Hand-built file: no chunks, no summary, messages out of order (all allowed by the spec).
TEST(McapReaderTest, ReadsUnchunkedFilesWithoutSummary) {
  std::string bytes(kMagic);
  AppendHeader({"", "hand"}, &bytes);
  AppendSchema({1, "avs.v1.Odometry", "protobuf", FileDescriptorSetFor(v1::Odometry::descriptor())}, &bytes);
  AppendChannel({5, 1, "/odom", "protobuf", {}}, &bytes);
  const std::vector<uint64_t> times = {30, 10, 20};
  for (size_t i = 0; i < times.size(); ++i) {
    AppendMessage({5, static_cast<uint32_t>(i), times[i], times[i], "abc"}, &bytes);
  }
  AppendDataEnd(Crc32::Of(bytes), &bytes);
  AppendFooter({0, 0, 0}, &bytes);
  bytes.append(kMagic);
  const std::string path = TempPath("unchunked.mcap");
  WriteFile(path, bytes);

  auto reader = McapReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_FALSE((*reader)->indexed());
  EXPECT_TRUE((*reader)->Verify().ok()) << (*reader)->Verify();
  absl::Status s;
  const std::vector<Written> got = ReadAll(**reader, &s);
  ASSERT_TRUE(s.ok()) << s;
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].log_time, 10u);
  EXPECT_EQ(got[0].sequence, 1u);
  EXPECT_EQ(got[2].log_time, 30u);
  EXPECT_EQ(got[1].topic, "/odom");
}

}  // namespace
}  // namespace avs::onboard::recorder::mcap
