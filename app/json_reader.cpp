#include "json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace granbend {

namespace {

// Counts levels as nlohmann's lexer reports them; stops (returns false) at the first container
// one level too deep, keeping where it is as a JSON pointer.
class DepthScan final : public nlohmann::json_sax<nlohmann::json> {
 public:
  explicit DepthScan(std::size_t max_depth) : max_depth_(max_depth) {}
  std::optional<std::string> too_deep;

  bool null() override { return element(); }
  bool boolean(bool) override { return element(); }
  bool number_integer(number_integer_t) override { return element(); }
  bool number_unsigned(number_unsigned_t) override { return element(); }
  bool number_float(number_float_t, const string_t&) override { return element(); }
  bool string(string_t&) override { return element(); }
  bool binary(binary_t&) override { return element(); }
  bool start_object(std::size_t) override { return open(false); }
  bool key(string_t& k) override {
    levels_.back().key = k;
    return true;
  }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override { return open(true); }
  bool end_array() override { return close(); }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override { return false; }

 private:
  struct Level {
    bool array = false;
    std::size_t elements = 0;  // arrays: elements begun so far
    std::string key;           // objects: the current key
  };
  bool element() {
    if (!levels_.empty() && levels_.back().array) ++levels_.back().elements;
    return true;
  }
  bool open(bool array) {
    element();
    if (levels_.size() >= max_depth_) {
      too_deep = pointer();
      return false;
    }
    levels_.push_back({array, 0, {}});
    return true;
  }
  bool close() {
    levels_.pop_back();
    return true;
  }
  std::string pointer() const {
    std::string out;
    for (const Level& l : levels_) {
      out += '/';
      if (l.array) {
        out += std::to_string(l.elements - 1);
        continue;
      }
      for (char c : l.key) out += c == '~' ? std::string("~0") : c == '/' ? std::string("~1") : std::string(1, c);
    }
    return out;
  }
  std::size_t max_depth_;
  std::vector<Level> levels_;
};

}  // namespace

std::optional<std::string> json_nested_too_deep(const std::string& text, std::size_t max_depth) {
  DepthScan scan(max_depth);
  nlohmann::json::sax_parse(text, &scan);
  return scan.too_deep;
}

nlohmann::json parse_json_text(const std::string& text, const std::string& source) {
  if (const auto where = json_nested_too_deep(text)) {
    // The pointer of a deep file is as long as the file is deep: its start says where.
    std::string at = *where;
    if (at.size() > 80) at = at.substr(0, 60) + "/...";
    throw InputError(source + ": " + at + ": expected at most " + std::to_string(kMaxJsonDepth) +
                     " levels of nested arrays and objects, got deeper");
  }
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for a number like 1e999
    throw InputError(source + ": not valid JSON: " + e.what());
  }
}

JsonObject::JsonObject(const nlohmann::json& value, std::string file, std::string path)
    : value_(value), file_(std::move(file)), path_(std::move(path)) {
  if (!value_.is_object())
    throw InputError(file_ + ": " + (path_.empty() ? "/" : path_) + ": expected an object, got " + describe(value_));
}

std::string JsonObject::describe(const nlohmann::json& v) const {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

void JsonObject::fail(const std::string& key, const std::string& expected) const {
  std::string got;
  if (value_.contains(key)) got = ", got " + describe(value_.at(key));
  throw InputError(file_ + ": " + path_ + "/" + key + ": expected " + expected + got);
}

bool JsonObject::has(const std::string& key) const { return value_.contains(key); }

const nlohmann::json* JsonObject::find(const std::string& key) {
  used_.insert(key);
  auto it = value_.find(key);
  return it == value_.end() ? nullptr : &*it;
}

double JsonObject::number(const std::string& key, double fallback, double min, double max, bool min_inclusive) {
  const nlohmann::json* v = find(key);
  std::ostringstream range;
  range << "a number " << (min_inclusive ? ">= " : "> ") << min << " and <= " << max;
  if (!v) return fallback;
  if (!v->is_number()) fail(key, range.str());
  const double x = v->get<double>();
  if (!std::isfinite(x) || x > max || (min_inclusive ? x < min : x <= min)) fail(key, range.str());
  return x;
}

std::int64_t JsonObject::integer(const std::string& key, std::int64_t fallback, std::int64_t min, std::int64_t max) {
  const nlohmann::json* v = find(key);
  const std::string expected = "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (!v) return fallback;
  if (!v->is_number_integer()) fail(key, expected);
  const auto x = v->get<std::int64_t>();
  if (x < min || x > max) fail(key, expected);
  return x;
}

bool JsonObject::boolean(const std::string& key, bool fallback) {
  const nlohmann::json* v = find(key);
  if (!v) return fallback;
  if (!v->is_boolean()) fail(key, "true or false");
  return v->get<bool>();
}

std::string JsonObject::string(const std::string& key, const std::string& fallback) {
  const nlohmann::json* v = find(key);
  if (!v) return fallback;
  if (!v->is_string()) fail(key, "a string");
  return v->get<std::string>();
}

std::string JsonObject::choice(const std::string& key, const std::string& fallback,
                               const std::vector<std::string>& choices) {
  const nlohmann::json* v = find(key);
  std::string expected = "one of";
  for (const auto& c : choices) expected += " \"" + c + "\"";
  if (!v) return fallback;
  if (!v->is_string()) fail(key, expected);
  const auto s = v->get<std::string>();
  for (const auto& c : choices)
    if (c == s) return s;
  fail(key, expected);
}

std::vector<double> JsonObject::numbers(const std::string& key, const std::vector<double>& fallback, double min,
                                        double max) {
  const nlohmann::json* v = find(key);
  std::ostringstream expected;
  expected << "an array of numbers in [" << min << ", " << max << "]";
  if (!v) return fallback;
  if (!v->is_array()) fail(key, expected.str());
  std::vector<double> out;
  for (std::size_t k = 0; k < v->size(); ++k) {
    const auto& e = (*v)[k];
    if (!e.is_number() || e.get<double>() < min || e.get<double>() > max || !std::isfinite(e.get<double>()))
      throw InputError(file_ + ": " + path_ + "/" + key + "/" + std::to_string(k) + ": expected a number in [" +
                       std::to_string(min) + ", " + std::to_string(max) + "], got " + describe(e));
    out.push_back(e.get<double>());
  }
  return out;
}

void JsonObject::string_array_check(const std::string& key, const std::vector<std::string>& choices, bool allow_empty) {
  const nlohmann::json* v = find(key);
  std::string listed;  // ' "a" "b"'
  for (const auto& c : choices) listed += " \"" + c + "\"";
  if (!v) return;
  if (!v->is_array() || (v->empty() && !allow_empty))
    fail(key, std::string(allow_empty ? "an array of strings (possibly empty)" : "an array of strings") + ", each one of" + listed);
  for (std::size_t k = 0; k < v->size(); ++k) {
    const auto& e = (*v)[k];
    const bool ok = e.is_string() && std::find(choices.begin(), choices.end(), e.get<std::string>()) != choices.end();
    if (!ok)
      throw InputError(file_ + ": " + path_ + "/" + key + "/" + std::to_string(k) + ": expected one of the strings" +
                       listed + ", got " +
                       describe(e));
  }
}

JsonObject JsonObject::object(const std::string& key) {
  const nlohmann::json* v = find(key);
  if (!v) return JsonObject(nlohmann::json::object(), file_, path_ + "/" + key);
  if (!v->is_object()) fail(key, "an object");
  return JsonObject(*v, file_, path_ + "/" + key);
}

void JsonObject::finish() const {
  for (auto it = value_.begin(); it != value_.end(); ++it) {
    if (used_.count(it.key())) continue;
    std::string known;
    for (const auto& k : used_) known += (known.empty() ? "" : ", ") + k;
    throw InputError(file_ + ": " + path_ + "/" + it.key() + ": unknown key (expected one of: " + known + ")");
  }
}

}  // namespace granbend
