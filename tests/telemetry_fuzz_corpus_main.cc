// telemetry_fuzz_corpus: seeds for tests/telemetry_fuzz.cc cut from a recording.
//
//   telemetry_fuzz_corpus RECORDING.mcap OUT_DIR [--messages N] [--inputs K]
//
// Writes K files (default 32) to OUT_DIR, each N consecutive /telemetry messages
// (default 40: two seconds of odometry and scans, with whatever depth, appearance and
// detections fall in them) as frames, starting at evenly spaced points of the
// recording. Exit codes: 0 ok, 1 the recording cannot be read or a file written, 2 bad
// usage.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "absl/strings/numbers.h"
#include "absl/strings/str_format.h"
#include "tests/support/telemetry_feed.h"

int main(int argc, char** argv) {
  std::vector<std::string> positional;
  int64_t messages = 40, inputs = 32;
  auto usage = [](const std::string& message) {
    std::cerr << "telemetry_fuzz_corpus: " << message
              << "\nusage: telemetry_fuzz_corpus RECORDING.mcap OUT_DIR [--messages N] [--inputs K]\n";
    return 2;
  };
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help") {
      std::cout << "usage: telemetry_fuzz_corpus RECORDING.mcap OUT_DIR [--messages N] [--inputs K]\n"
                   "Writes K fuzz seeds of N consecutive recorded telemetry messages each (frames).\n";
      return 0;
    }
    if (arg == "--messages" || arg == "--inputs") {
      int64_t* value = arg == "--messages" ? &messages : &inputs;
      if (i + 1 >= argc || !absl::SimpleAtoi(argv[i + 1], value) || *value < 1 || *value > 100000) {
        return usage(arg + " needs a whole number in [1, 100000]");
      }
      ++i;
      continue;
    }
    if (arg.rfind("--", 0) == 0) return usage("unknown flag '" + arg + "'");
    positional.push_back(arg);
  }
  if (positional.size() != 2) return usage("needs RECORDING.mcap and OUT_DIR");
  absl::StatusOr<avs::testing::RecordingContents> recording = avs::testing::ReadRecording(positional[0]);
  if (!recording.ok()) {
    std::cerr << "telemetry_fuzz_corpus: " << recording.status().message() << "\n";
    return 1;
  }
  const auto& t = recording->telemetry;
  std::error_code ec;
  std::filesystem::create_directories(positional[1], ec);
  if (ec) {
    std::cerr << "telemetry_fuzz_corpus: " << positional[1] << ": " << ec.message() << "\n";
    return 1;
  }
  const size_t n = std::min<size_t>(static_cast<size_t>(messages), t.size());
  const size_t k = std::min<size_t>(static_cast<size_t>(inputs), t.size() - n + 1);
  for (size_t j = 0; j < k; ++j) {
    const size_t begin = k == 1 ? 0 : j * (t.size() - n) / (k - 1);
    std::string frames;
    for (size_t i = begin; i < begin + n; ++i) avs::testing::AppendFrame(t[i].bytes, &frames);
    const std::string path = absl::StrFormat("%s/seed-%04d", positional[1], j);
    std::ofstream out(path, std::ios::binary);
    out.write(frames.data(), static_cast<std::streamsize>(frames.size()));
    if (!out) {
      std::cerr << "telemetry_fuzz_corpus: cannot write " << path << "\n";
      return 1;
    }
  }
  std::cout << "wrote " << k << " seeds of " << n << " messages to " << positional[1] << "\n";
  return 0;
}
