#include "onboard/recorder/recorder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "avs/v1/command.pb.h"
#include "avs/v1/telemetry.pb.h"
#include "onboard/recorder/mcap/mcap_reader.h"
#include "onboard/recorder/mcap/protobuf_schema.h"
#include "onboard/recorder/mcap/test_messages.h"

namespace avs::onboard::recorder {
namespace {

using ::testing::HasSubstr;
using testing::MakeCommand;
using testing::MakeOdometry;
using testing::MakeScan;
using testing::ScopedTempDir;

constexpr uint64_t kT0 = 1'700'000'000'000'000'000ull;

RecorderOptions SmallFiles(const ScopedTempDir& dir) {
  RecorderOptions o;
  o.directory = dir.File("rec");
  o.prefix = "run";
  o.max_bytes = 96 * 1024;
  o.chunk_bytes = 16 * 1024;
  o.sync = false;
  return o;
}

struct Read {
  std::string topic;
  std::string type;
  uint32_t sequence;
  uint64_t log_time;
  std::string data;
};

// Every message of every file, file after file; each file must verify.
std::vector<Read> ReadFiles(const std::vector<std::string>& files) {
  std::vector<Read> out;
  for (const std::string& path : files) {
    auto reader = mcap::McapReader::Open(path);
    EXPECT_TRUE(reader.ok()) << reader.status();
    if (!reader.ok()) continue;
    EXPECT_TRUE((*reader)->Verify().ok()) << (*reader)->Verify();
    const absl::Status s = (*reader)->ForEachMessage([&](const mcap::MessageView& m) {
      out.push_back({m.channel->topic, m.schema->name, m.sequence, m.log_time, std::string(m.data)});
      return absl::OkStatus();
    });
    EXPECT_TRUE(s.ok()) << s;
  }
  return out;
}

TEST(RecorderOptionsTest, RejectsWhatCannotWork) {
  RecorderOptions o;
  EXPECT_THAT(ValidateRecorderOptions(o).message(), HasSubstr("recorder.directory"));
  o.directory = "/tmp/x";
  o.prefix = "a/b";
  EXPECT_THAT(ValidateRecorderOptions(o).message(), HasSubstr("recorder.prefix"));
  o.prefix = "avs";
  o.max_bytes = 10;
  EXPECT_THAT(ValidateRecorderOptions(o).message(), HasSubstr("recorder.max_bytes"));
  o.max_bytes = RecorderOptions().max_bytes;
  o.flush_period_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(ValidateRecorderOptions(o).message(), HasSubstr("recorder.flush_period_s"));
  o.flush_period_s = 1;
  o.queue_capacity = 0;
  EXPECT_THAT(ValidateRecorderOptions(o).message(), HasSubstr("recorder.queue_capacity"));
  o.queue_capacity = 1;
  EXPECT_TRUE(ValidateRecorderOptions(o).ok());

  ScopedTempDir dir;
  std::ofstream(dir.File("plain")) << "x";
  o.directory = dir.File("plain");
  EXPECT_EQ(Recorder::Create(o).status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST(RecorderTest, RecordsEveryKindWithSchemasAndChannels) {
  ScopedTempDir dir;
  RecorderOptions o = SmallFiles(dir);
  o.max_bytes = 64 << 20;  // one file
  auto recorder = Recorder::Create(o);
  ASSERT_TRUE(recorder.ok()) << recorder.status();
  (*recorder)->Start();
  std::vector<std::pair<std::string, std::string>> sent;  // topic, bytes
  for (auto& [topic, message] : testing::EveryKind(7, kT0)) {
    ASSERT_TRUE((*recorder)->Record(topic, *message, kT0 + sent.size()));
    sent.emplace_back(topic, message->SerializeAsString());
  }
  ASSERT_TRUE((*recorder)->Close().ok());
  const RecorderStats stats = (*recorder)->stats();
  EXPECT_EQ(stats.recorded, sent.size());
  EXPECT_EQ(stats.files, 1u);
  EXPECT_EQ(stats.dropped_queue_full + stats.dropped_write_error, 0u);

  ASSERT_EQ((*recorder)->files().size(), 1u);
  EXPECT_EQ((*recorder)->files()[0], dir.File("rec/run-0000.mcap"));
  auto reader = mcap::McapReader::Open((*recorder)->files()[0]);
  ASSERT_TRUE(reader.ok()) << reader.status();
  std::map<std::string, std::string> type_of_topic;
  for (const auto& [id, c] : (*reader)->channels()) {
    EXPECT_EQ(c.message_encoding, "protobuf");
    type_of_topic[c.topic] = (*reader)->schemas().at(c.schema_id).name;
  }
  EXPECT_EQ(type_of_topic, (std::map<std::string, std::string>{{"/telemetry", "avs.v1.Telemetry"},
                                                               {"/commands", "avs.v1.Command"},
                                                               {"/acks", "avs.v1.CommandAck"},
                                                               {"/results", "avs.v1.CommandResult"},
                                                               {"/map_to_odom", "avs.v1.Transform2D"}}));
  EXPECT_EQ((*reader)->schemas().size(), 5u);
  for (const auto& [id, schema] : (*reader)->schemas()) EXPECT_TRUE(mcap::ProtobufSchema::Parse(schema).ok());

  const std::vector<Read> got = ReadFiles((*recorder)->files());
  ASSERT_EQ(got.size(), sent.size());
  std::map<std::string, uint32_t> next_sequence;
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].topic, sent[i].first);
    EXPECT_TRUE(got[i].data == sent[i].second) << i;
    EXPECT_EQ(got[i].log_time, kT0 + i);
    EXPECT_EQ(got[i].sequence, next_sequence[got[i].topic]++) << "per-channel sequence";
  }

  auto metadata = (*reader)->ReadMetadata();
  ASSERT_TRUE(metadata.ok());
  ASSERT_EQ(metadata->size(), 1u);
  EXPECT_EQ((*metadata)[0].name, "avs.recorder");
  EXPECT_EQ((*metadata)[0].metadata.at("dropped_total"), "0");
  EXPECT_EQ((*metadata)[0].metadata.at("messages_in_file"), absl::StrCat(sent.size()));
}

TEST(RecorderTest, RotationKeepsEveryMessageInSelfContainedFiles) {
  ScopedTempDir dir;
  auto recorder = Recorder::Create(SmallFiles(dir));
  ASSERT_TRUE(recorder.ok());
  (*recorder)->Start();
  std::vector<std::string> sent;
  for (int i = 0; i < 300; ++i) {
    const uint64_t t = kT0 + static_cast<uint64_t>(i) * 1000;
    const v1::Telemetry scan = MakeScan(static_cast<uint64_t>(i), t);
    ASSERT_TRUE((*recorder)->Record(kTelemetryTopic, scan, t));
    sent.push_back(scan.SerializeAsString());
    if (i % 25 == 0) {
      const v1::Command c = MakeCommand(static_cast<uint64_t>(i) + 1, t + 1);
      ASSERT_TRUE((*recorder)->Record(kCommandTopic, c, t + 1));
      sent.push_back(c.SerializeAsString());
    }
  }
  ASSERT_TRUE((*recorder)->Close().ok());
  const std::vector<std::string> files = (*recorder)->files();
  ASSERT_GE(files.size(), 5u) << "~840 KB in 96 KiB files";
  EXPECT_EQ(files, ListRecordingFiles(dir.File("rec"), "run"));
  EXPECT_EQ((*recorder)->stats().files, files.size());

  uint64_t total_bytes = 0;
  for (const std::string& path : files) {
    total_bytes += std::filesystem::file_size(path);
    auto reader = mcap::McapReader::Open(path);
    ASSERT_TRUE(reader.ok()) << reader.status();
    EXPECT_GE((*reader)->schemas().size(), 1u) << path << " must carry its own schemas";
    EXPECT_GT((*reader)->statistics()->message_count, 0u);
    // Rotation happens once a file passes max_bytes: no file is much bigger.
    EXPECT_LT(std::filesystem::file_size(path), 96 * 1024 + 32 * 1024) << path;
  }
  EXPECT_EQ((*recorder)->stats().bytes, total_bytes);

  const std::vector<Read> got = ReadFiles(files);
  ASSERT_EQ(got.size(), sent.size());
  uint32_t scans = 0;
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_TRUE(got[i].data == sent[i]) << "message " << i << " lost or reordered";
    if (got[i].topic == "/telemetry") {
      EXPECT_EQ(got[i].sequence, scans++) << "sequence continues across files";
    }
  }
}

TEST(RecorderTest, NewRecorderNumbersOnWithoutOverwriting) {
  ScopedTempDir dir;
  for (int run = 0; run < 2; ++run) {
    auto recorder = Recorder::Create(SmallFiles(dir));
    ASSERT_TRUE(recorder.ok());
    ASSERT_TRUE((*recorder)->Record(kTelemetryTopic, MakeOdometry(1, kT0), kT0));
    ASSERT_TRUE((*recorder)->Close().ok());
  }
  const std::vector<std::string> files = ListRecordingFiles(dir.File("rec"), "run");
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(std::filesystem::path(files[1]).filename(), "run-0001.mcap");
  EXPECT_EQ(ReadFiles(files).size(), 2u);
}

TEST(RecorderTest, ThreadsRecordingConcurrentlyLoseNothing) {
  ScopedTempDir dir;
  auto recorder = Recorder::Create(SmallFiles(dir));  // default queue
  ASSERT_TRUE(recorder.ok());
  (*recorder)->Start();
  constexpr int kPerThread = 1500;
  // The laser thread records scans; the link thread odometry and commands.
  std::thread laser([&] {
    for (int i = 0; i < kPerThread; ++i) {
      EXPECT_TRUE((*recorder)->Record(kTelemetryTopic, MakeScan(static_cast<uint64_t>(i), kT0 + i), kT0 + i));
    }
  });
  std::thread link([&] {
    for (int i = 0; i < kPerThread; ++i) {
      EXPECT_TRUE((*recorder)->Record(kTelemetryTopic, MakeOdometry(static_cast<uint64_t>(i), kT0 + i), kT0 + i));
      EXPECT_TRUE((*recorder)->Record(kCommandTopic, MakeCommand(static_cast<uint64_t>(i) + 1, kT0 + i), kT0 + i));
    }
  });
  laser.join();
  link.join();
  ASSERT_TRUE((*recorder)->Close().ok());
  const RecorderStats stats = (*recorder)->stats();
  EXPECT_EQ(stats.recorded, 3u * kPerThread);
  EXPECT_EQ(stats.dropped_queue_full, 0u) << "the default queue absorbs this burst";

  // Per producer, order is kept: scans, odometry and commands each count up.
  int scans = 0, odometry = 0, commands = 0;
  for (const Read& r : ReadFiles((*recorder)->files())) {
    if (r.topic == "/commands") {
      v1::Command c;
      ASSERT_TRUE(c.ParseFromString(r.data));
      EXPECT_EQ(c.id(), static_cast<uint64_t>(++commands));
      continue;
    }
    v1::Telemetry t;
    ASSERT_TRUE(t.ParseFromString(r.data));
    int& counter = t.has_laser_scan() ? scans : odometry;
    EXPECT_EQ(t.sequence(), static_cast<uint64_t>(counter++));
  }
  EXPECT_EQ(scans, kPerThread);
  EXPECT_EQ(odometry, kPerThread);
  EXPECT_EQ(commands, kPerThread);
}

TEST(RecorderTest, OverflowIsCountedAndReportedInTheFile) {
  ScopedTempDir dir;
  RecorderOptions o = SmallFiles(dir);
  o.queue_capacity = 10;
  auto recorder = Recorder::Create(o);
  ASSERT_TRUE(recorder.ok());
  // Not started yet: the queue fills and then drops.
  int accepted = 0;
  for (int i = 0; i < 25; ++i) accepted += (*recorder)->Record(kTelemetryTopic, MakeOdometry(i, kT0 + i), kT0 + i);
  EXPECT_EQ(accepted, 10);
  EXPECT_EQ((*recorder)->stats().dropped_queue_full, 15u);
  EXPECT_EQ((*recorder)->stats().queue_high_water, 10u);
  ASSERT_TRUE((*recorder)->Close().ok());
  EXPECT_FALSE((*recorder)->Record(kTelemetryTopic, MakeOdometry(0, kT0), kT0));
  EXPECT_EQ((*recorder)->stats().dropped_closed, 1u);

  ASSERT_EQ((*recorder)->files().size(), 1u);
  auto reader = mcap::McapReader::Open((*recorder)->files()[0]);
  ASSERT_TRUE(reader.ok());
  EXPECT_EQ((*reader)->statistics()->message_count, 10u);
  auto metadata = (*reader)->ReadMetadata();
  ASSERT_TRUE(metadata.ok());
  ASSERT_EQ(metadata->size(), 1u);
  EXPECT_EQ((*metadata)[0].metadata.at("dropped_total"), "15");
}

TEST(RecorderTest, FlushLeavesACompleteFileAndRecordingGoesOn) {
  ScopedTempDir dir;
  RecorderOptions o = SmallFiles(dir);
  o.max_bytes = 64 << 20;
  auto recorder = Recorder::Create(o);
  ASSERT_TRUE(recorder.ok());
  for (int i = 0; i < 40; ++i) (*recorder)->Record(kTelemetryTopic, MakeScan(i, kT0 + i), kT0 + i);
  ASSERT_TRUE((*recorder)->Flush().ok());
  ASSERT_EQ((*recorder)->files().size(), 1u);
  const std::string path = (*recorder)->files()[0];
  EXPECT_EQ(ReadFiles({path}).size(), 40u) << "open file readable (and verified) after Flush";
  for (int i = 40; i < 80; ++i) (*recorder)->Record(kTelemetryTopic, MakeScan(i, kT0 + i), kT0 + i);
  ASSERT_TRUE((*recorder)->Close().ok());
  EXPECT_EQ((*recorder)->files().size(), 1u);
  EXPECT_EQ(ReadFiles({path}).size(), 80u);
}

// A recorder process that dies without closing its file: what it flushed (by
// Flush() and by the periodic chunk flush) is recovered.
TEST(RecorderTest, CrashedRecordingIsRecovered) {
  ScopedTempDir dir;
  RecorderOptions o = SmallFiles(dir);
  o.max_bytes = 64 << 20;
  o.flush_period_s = 0.02;
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto recorder = Recorder::Create(o);
    if (!recorder.ok()) _exit(3);
    for (int i = 0; i < 50; ++i) (*recorder)->Record(kTelemetryTopic, MakeScan(i, kT0 + i), kT0 + i);
    if (!(*recorder)->Flush().ok()) _exit(4);
    for (int i = 50; i < 100; ++i) (*recorder)->Record(kTelemetryTopic, MakeScan(i, kT0 + i), kT0 + i);
    // Fifty flush periods for the writer thread to write the open chunk, then die.
    std::this_thread::sleep_for(std::chrono::seconds(1));
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;

  const std::vector<std::string> files = ListRecordingFiles(o.directory, o.prefix);
  ASSERT_EQ(files.size(), 1u);
  EXPECT_FALSE(mcap::McapReader::Open(files[0]).ok()) << "no footer: the writer never finished";
  auto reader = mcap::McapReader::Open(files[0], mcap::OpenMode::kRecover);
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_THAT((*reader)->recovery().stop_reason.message(), HasSubstr("without a DataEnd"));
  uint64_t expected_time = kT0;
  const absl::Status s = (*reader)->ForEachMessage([&](const mcap::MessageView& m) {
    auto scan = mcap::ParseAs<v1::Telemetry>(m);
    EXPECT_TRUE(scan.ok());
    EXPECT_EQ(m.log_time, expected_time++);
    return absl::OkStatus();
  });
  EXPECT_TRUE(s.ok()) << s;
  EXPECT_EQ(expected_time - kT0, 100u);
}

}  // namespace
}  // namespace avs::onboard::recorder
