// Test support: start the project's real programs as child processes, capture
// their output to files, signal and reap them with timeouts (never hang a test).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace avs::testing {

// Path of a program built into build/bin (from $AVS_BIN_DIR, set by ctest).
std::string BinPath(const std::string& name);
// A fresh temporary directory for one test.
std::string MakeTempDir();
// A TCP port on 127.0.0.1 that was free a moment ago.
int FreePort();
std::string ReadFile(const std::string& path);
// The first executable called `name` in the directories of $PATH, if any (for
// system tools such as OctoMap's convert_octree).
std::optional<std::string> FindOnPath(const std::string& name);

class Process {
 public:
  // Starts `argv[0]` with arguments; stdout and stderr go to files in `log_dir`.
  Process(std::vector<std::string> argv, const std::string& log_dir, const std::string& name);
  ~Process();  // SIGKILLs if still running
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  void Signal(int signal);
  // Waits up to `timeout` for exit; the exit code (128+signal if killed), or nullopt.
  std::optional<int> Wait(std::chrono::milliseconds timeout);
  bool Running();
  std::string Stdout() const;
  std::string Stderr() const;

 private:
  pid_t pid_ = -1;
  std::optional<int> exit_code_;
  std::string stdout_path_, stderr_path_;
};

// Runs a program to completion (killed after `timeout`); returns its exit code
// and fills `output` with stdout+stderr.
int RunToExit(std::vector<std::string> argv, std::string* output,
              std::chrono::milliseconds timeout = std::chrono::seconds(20));

// Polls `condition` every 20 ms until it holds or `timeout` passes.
template <typename F>
bool WaitFor(F condition, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return condition();
}

}  // namespace avs::testing
