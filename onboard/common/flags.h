// A small command-line parser with the exit-code contract of DESIGN.md §7:
// `--help` prints usage and exits 0; an unknown flag, a missing value or a value of
// the wrong type prints a message and exits 2 (bad usage).
//
// Accepted forms: `--name=value`, `--name value`, and `--flag` / `--no-flag` for
// booleans. Positional arguments are collected in order.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace avs::common {

class FlagParser {
 public:
  // `usage` is the first line of --help, e.g. "avs-server [flags]".
  FlagParser(std::string program, std::string usage, std::string description);

  void AddString(const std::string& name, std::string* value, const std::string& help);
  void AddDouble(const std::string& name, double* value, const std::string& help);
  void AddInt(const std::string& name, int64_t* value, const std::string& help);
  void AddBool(const std::string& name, bool* value, const std::string& help);
  // True after Parse if the flag was given on the command line.
  bool WasSet(const std::string& name) const;

  // Parses argv[1..]. Returns false and sets `*exit_code` (0 after --help, 2 on bad
  // usage, having printed to stdout / stderr) when the program should exit.
  bool Parse(int argc, char** argv, int* exit_code);
  // Parse for programs that take no positional arguments: one is bad usage (exit 2).
  bool ParseFlagsOnly(int argc, char** argv, int* exit_code);
  // Parses a list of arguments (no program name); same contract.
  bool Parse(const std::vector<std::string>& args, int* exit_code);

  const std::vector<std::string>& positional() const { return positional_; }
  std::string Help() const;

 private:
  struct Flag {
    std::string name;
    std::string help;
    std::string default_text;
    bool is_bool = false;
    std::function<bool(const std::string&)> set;
    bool was_set = false;
  };
  Flag* Find(const std::string& name);

  std::string program_;
  std::string usage_;
  std::string description_;
  std::vector<Flag> flags_;
  std::vector<std::string> positional_;
};

}  // namespace avs::common
