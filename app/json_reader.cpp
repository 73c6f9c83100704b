#include "json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace granbend {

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

void JsonObject::string_array_check(const std::string& key, const std::vector<std::string>& choices) {
  const nlohmann::json* v = find(key);
  std::string expected = "an array of strings, each one of";
  for (const auto& c : choices) expected += " \"" + c + "\"";
  if (!v) return;
  if (!v->is_array() || v->empty()) fail(key, expected);
  for (std::size_t k = 0; k < v->size(); ++k) {
    const auto& e = (*v)[k];
    const bool ok = e.is_string() && std::find(choices.begin(), choices.end(), e.get<std::string>()) != choices.end();
    if (!ok)
      throw InputError(file_ + ": " + path_ + "/" + key + "/" + std::to_string(k) + ": expected one of the strings" +
                       expected.substr(std::string("an array of strings, each one of").size()) + ", got " +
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
