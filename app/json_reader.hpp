#pragma once
// Validating reader over a JSON object: every value is read with its type
// and range, defaults fill what is absent, unknown keys are errors, and every
// error names the file, the JSON path and what was expected.
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "engine/input_error.hpp"

namespace granbend {

class JsonObject {
 public:
  JsonObject(const nlohmann::json& value, std::string file, std::string path);

  double number(const std::string& key, double fallback, double min, double max, bool min_inclusive = true);
  std::int64_t integer(const std::string& key, std::int64_t fallback, std::int64_t min, std::int64_t max);
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key, const std::string& fallback);
  std::string choice(const std::string& key, const std::string& fallback, const std::vector<std::string>& choices);
  std::vector<double> numbers(const std::string& key, const std::vector<double>& fallback, double min, double max);
  bool has(const std::string& key) const;
  // Checks that key (if present) is an array of strings from `choices`.
  void string_array_check(const std::string& key, const std::vector<std::string>& choices);
  // The nested object at key (an empty one when absent).
  JsonObject object(const std::string& key);
  // Throws for keys that were never read.
  void finish() const;

  [[noreturn]] void fail(const std::string& key, const std::string& expected) const;
  const std::string& path() const { return path_; }

 private:
  const nlohmann::json* find(const std::string& key);
  std::string describe(const nlohmann::json& v) const;
  nlohmann::json value_;
  std::string file_, path_;
  std::set<std::string> used_;
};

}  // namespace granbend
