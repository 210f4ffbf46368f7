#include "onboard/common/flags.h"

#include <cctype>
#include <cmath>
#include <iostream>
#include <sstream>

#include "absl/strings/numbers.h"

namespace avs::common {

FlagParser::FlagParser(std::string program, std::string usage, std::string description)
    : program_(std::move(program)), usage_(std::move(usage)), description_(std::move(description)) {}

void FlagParser::AddString(const std::string& name, std::string* value, const std::string& help) {
  flags_.push_back({name, help, value->empty() ? "" : "\"" + *value + "\"", false,
                    [value](const std::string& v) { return (*value = v), true; }});
}

void FlagParser::AddDouble(const std::string& name, double* value, const std::string& help) {
  std::ostringstream def;
  def << *value;
  flags_.push_back({name, help, def.str(), false, [value](const std::string& v) {
                      double d = 0;
                      if (!absl::SimpleAtod(v, &d) || !std::isfinite(d)) return false;
                      *value = d;
                      return true;
                    }});
}

void FlagParser::AddInt(const std::string& name, int64_t* value, const std::string& help) {
  flags_.push_back({name, help, std::to_string(*value), false, [value](const std::string& v) {
                      return absl::SimpleAtoi(v, value);
                    }});
}

void FlagParser::AddBool(const std::string& name, bool* value, const std::string& help) {
  flags_.push_back({name, help, *value ? "true" : "false", true, [value](const std::string& v) {
                      if (v == "true" || v == "1") return (*value = true), true;
                      if (v == "false" || v == "0") return (*value = false), true;
                      return false;
                    }});
}

FlagParser::Flag* FlagParser::Find(const std::string& name) {
  for (Flag& f : flags_) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

bool FlagParser::WasSet(const std::string& name) const {
  for (const Flag& f : flags_) {
    if (f.name == name) return f.was_set;
  }
  return false;
}

std::string FlagParser::Help() const {
  std::ostringstream out;
  out << "usage: " << usage_ << "\n\n" << description_ << "\n\nflags:\n";
  for (const Flag& f : flags_) {
    out << "  --" << f.name << (f.is_bool ? "" : "=VALUE") << "\n      " << f.help;
    if (!f.default_text.empty()) out << " (default: " << f.default_text << ")";
    out << "\n";
  }
  out << "  --help\n      print this help and exit\n\n"
      << "exit codes: 0 ok, 1 runtime failure, 2 bad usage or config, 3 peer unreachable\n";
  return out.str();
}

bool FlagParser::Parse(int argc, char** argv, int* exit_code) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return Parse(args, exit_code);
}

bool FlagParser::ParseFlagsOnly(int argc, char** argv, int* exit_code) {
  if (!Parse(argc, argv, exit_code)) return false;
  if (positional_.empty()) return true;
  std::cerr << program_ << ": unexpected argument '" << positional_[0] << "'\n(run '" << program_
            << " --help' for usage)\n";
  *exit_code = 2;
  return false;
}

bool FlagParser::Parse(const std::vector<std::string>& args, int* exit_code) {
  auto usage_error = [&](const std::string& message) {
    std::cerr << program_ << ": " << message << "\n(run '" << program_ << " --help' for usage)\n";
    *exit_code = 2;
    return false;
  };
  bool only_positional = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (only_positional || arg.size() < 3 || arg.rfind("--", 0) != 0) {
      if (arg == "--") {
        only_positional = true;
        continue;
      }
      // A negative number ("-2.5") is a positional argument, not a flag.
      const bool negative_number = arg.size() > 1 && arg[0] == '-' && (std::isdigit(static_cast<unsigned char>(arg[1])) ||
                                                                        arg[1] == '.');
      if (!only_positional && arg.size() > 1 && arg[0] == '-' && !negative_number) {
        return usage_error("unknown flag '" + arg + "'");
      }
      positional_.push_back(arg);
      continue;
    }
    std::string name = arg.substr(2);
    std::string value;
    bool has_value = false;
    if (size_t eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      has_value = true;
    }
    if (name == "help") {
      std::cout << Help();
      *exit_code = 0;
      return false;
    }
    Flag* flag = Find(name);
    if (flag == nullptr && !has_value && name.rfind("no-", 0) == 0) {
      Flag* negated = Find(name.substr(3));
      if (negated != nullptr && negated->is_bool) {
        negated->set("false");
        negated->was_set = true;
        continue;
      }
    }
    if (flag == nullptr) return usage_error("unknown flag '--" + name + "'");
    if (!has_value) {
      if (flag->is_bool) {
        value = "true";
      } else if (i + 1 < args.size()) {
        value = args[++i];
      } else {
        return usage_error("flag '--" + name + "' needs a value");
      }
    }
    if (!flag->set(value)) return usage_error("bad value '" + value + "' for '--" + name + "'");
    flag->was_set = true;
  }
  return true;
}

}  // namespace avs::common
