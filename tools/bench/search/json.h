// A minimal JSON writer for the benchmark's outputs (RFC 8259): objects built
// key by key, strings escaped, non-finite numbers written as null (JSON has no
// NaN or infinity). Numbers keep 9 significant digits.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace avs::bench {

// `text` as a quoted JSON string.
std::string JsonString(const std::string& text);
std::string JsonNumber(double value);

class JsonObject {
 public:
  JsonObject& Str(const std::string& key, const std::string& value);
  JsonObject& Num(const std::string& key, double value);
  JsonObject& Int(const std::string& key, int64_t value);
  JsonObject& Bool(const std::string& key, bool value);
  JsonObject& Null(const std::string& key);
  // `json` must already be valid JSON (an object, an array...).
  JsonObject& Raw(const std::string& key, const std::string& json);
  std::string str() const { return "{" + body_ + "}"; }

 private:
  void Key(const std::string& key);
  std::string body_;
};

// A JSON array of already-encoded values.
std::string JsonArray(const std::vector<std::string>& values);

}  // namespace avs::bench
