// Recordings read by an independent MCAP implementation: Foxglove's @mcap/core,
// through mcap/mcap_verify.mjs, which checks the summary and index, iterates every
// message and decodes each with the protobuf schema embedded in the file. What
// it decoded is compared, message by message, with what was recorded.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "google/protobuf/util/json_util.h"
#include "google/protobuf/util/message_differencer.h"
#include "onboard/recorder/mcap/test_messages.h"
#include "onboard/recorder/recorder.h"

namespace avs::onboard::recorder {
namespace {

using testing::ScopedTempDir;

constexpr char kScript[] = "onboard/recorder/mcap/mcap_verify.mjs";
constexpr uint64_t kT0 = 1'700'000'000'123'456'789ull;

struct Sent {
  std::string topic;
  uint64_t log_time;
  std::unique_ptr<google::protobuf::Message> message;
};

bool HaveNode() { return std::system("command -v node >/dev/null 2>&1") == 0; }

// Runs the script on `files`; returns its exit code, stdout lines and stderr.
int RunVerify(const std::vector<std::string>& files, const ScopedTempDir& dir, std::vector<std::string>* lines,
              std::string* errors) {
  std::string command = absl::StrCat("node ", kScript);
  for (const std::string& f : files) absl::StrAppend(&command, " '", f, "'");
  const std::string out = dir.File("verify.out"), err = dir.File("verify.err");
  absl::StrAppend(&command, " >'", out, "' 2>'", err, "'");
  const int status = std::system(command.c_str());
  std::ifstream o(out), e(err);
  std::stringstream es;
  es << e.rdbuf();
  *errors = es.str();
  for (std::string line; std::getline(o, line);) lines->push_back(line);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Each output line against the message recorded at that position.
void ExpectDecodedAsSent(const std::vector<std::string>& lines, const std::vector<Sent>& sent) {
  ASSERT_EQ(lines.size(), sent.size());
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::vector<std::string> f = absl::StrSplit(lines[i], absl::MaxSplits('\t', 5));
    ASSERT_EQ(f.size(), 6u) << lines[i];
    EXPECT_EQ(f[0], sent[i].topic) << i;
    EXPECT_EQ(f[1], absl::StrCat(sent[i].log_time)) << i;
    EXPECT_EQ(f[2], absl::StrCat(sent[i].log_time)) << "publish time " << i;
    EXPECT_EQ(f[4], sent[i].message->GetDescriptor()->full_name()) << i;
    std::unique_ptr<google::protobuf::Message> decoded(sent[i].message->New());
    const auto parsed = google::protobuf::util::JsonStringToMessage(f[5], decoded.get());
    ASSERT_TRUE(parsed.ok()) << parsed.ToString() << "\n" << f[5];
    EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(*decoded, *sent[i].message))
        << "message " << i << " on " << f[0] << " decoded as\n"
        << decoded->DebugString() << "but was recorded as\n"
        << sent[i].message->DebugString();
  }
}

void RecordEveryKind(Recorder* recorder, int rounds, std::vector<Sent>* sent) {
  for (int i = 0; i < rounds; ++i) {
    for (auto& [topic, message] : testing::EveryKind(static_cast<uint64_t>(i), kT0 + sent->size() * 1000)) {
      const uint64_t t = kT0 + sent->size() * 1000;  // strictly increasing: one order for both readers
      ASSERT_TRUE(recorder->Record(topic, *message, t));
      sent->push_back({topic, t, std::move(message)});
    }
  }
}

TEST(McapInteropTest, FoxgloveReaderDecodesEveryRecordedMessageAcrossRotatedFiles) {
  if (!HaveNode()) GTEST_SKIP() << "node is not on PATH: the independent reader (@mcap/core) cannot run";
  ScopedTempDir dir;
  RecorderOptions o;
  o.directory = dir.File("rec");
  o.max_bytes = 48 * 1024;
  o.chunk_bytes = 8 * 1024;
  o.sync = false;
  auto recorder = Recorder::Create(o);
  ASSERT_TRUE(recorder.ok()) << recorder.status();
  std::vector<Sent> sent;
  RecordEveryKind(recorder->get(), 40, &sent);
  ASSERT_TRUE((*recorder)->Close().ok());
  ASSERT_GE((*recorder)->files().size(), 3u);

  std::vector<std::string> lines;
  std::string errors;
  const int rc = RunVerify((*recorder)->files(), dir, &lines, &errors);
  ASSERT_EQ(rc, 0) << errors;
  EXPECT_NE(errors.find("all decoded"), std::string::npos) << errors;
  ExpectDecodedAsSent(lines, sent);
}

TEST(McapInteropTest, FlushedFileOpensInFoxgloveReaderWhileRecording) {
  if (!HaveNode()) GTEST_SKIP() << "node is not on PATH: the independent reader (@mcap/core) cannot run";
  ScopedTempDir dir;
  RecorderOptions o;
  o.directory = dir.File("rec");
  o.sync = false;
  auto recorder = Recorder::Create(o);
  ASSERT_TRUE(recorder.ok());
  std::vector<Sent> sent;
  RecordEveryKind(recorder->get(), 3, &sent);
  ASSERT_TRUE((*recorder)->Flush().ok());

  std::vector<std::string> lines;
  std::string errors;
  ASSERT_EQ(RunVerify((*recorder)->files(), dir, &lines, &errors), 0) << errors;
  ExpectDecodedAsSent(lines, sent);

  RecordEveryKind(recorder->get(), 2, &sent);
  ASSERT_TRUE((*recorder)->Close().ok());
  lines.clear();
  ASSERT_EQ(RunVerify((*recorder)->files(), dir, &lines, &errors), 0) << errors;
  ExpectDecodedAsSent(lines, sent);
}

}  // namespace
}  // namespace avs::onboard::recorder
