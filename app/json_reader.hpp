#pragma once
// Validating reader over a JSON object: every value is read with its type
// and range, defaults fill what is absent, unknown keys are errors, and every
// error names the file, the JSON path and what was expected.
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "engine/input_error.hpp"

namespace granbend {

// The deepest nesting of arrays and objects granbend reads (presets, member and results files,
// the GUI's raw JSON). nlohmann's parser itself is iterative, but copying, comparing and dumping
// a value recurse once per level, so a valid file nested a few hundred thousand levels deep
// overflowed the stack (SIGSEGV, issue 14). The files granbend writes nest at most 13 levels
// (results.json of a preset with probes).
inline constexpr std::size_t kMaxJsonDepth = 64;

// The JSON pointer of the first array or object nested deeper than max_depth levels, or nothing
// (also for text that is not JSON: parsing it says why). A SAX pass of nlohmann's lexer: no
// value is built and nothing recurses.
std::optional<std::string> json_nested_too_deep(const std::string& text, std::size_t max_depth = kMaxJsonDepth);

// The text of the file `source` as JSON. Throws InputError naming the file for text that is not
// JSON (with line and column), a number beyond double range, or nesting deeper than
// kMaxJsonDepth (with the JSON pointer where it goes deeper).
nlohmann::json parse_json_text(const std::string& text, const std::string& source);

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
  void string_array_check(const std::string& key, const std::vector<std::string>& choices, bool allow_empty = false);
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
