#pragma once
// A structure-aware mutator for the JSON targets (libFuzzer's LLVMFuzzerCustomMutator): byte-level
// mutation (libFuzzer's own) rarely builds what real files do to a parser, so half the time the
// input is parsed and one value in it is replaced by what broke granbend before (issue 14):
// the value nested thousands to a million levels deep, repeated thousands of times, a very long
// string, or a number or type the reader does not expect. The replacement is spliced in as text,
// so that the mutator itself never holds a deep value (copying or dumping one recurses per level).
// Only in the libFuzzer build (GRANBEND_LIBFUZZER): the corpus replay has no LLVMFuzzerMutate.
#ifdef GRANBEND_LIBFUZZER
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "app/json_reader.hpp"

extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t max_size);

namespace granbend::fuzz {

inline std::string structural_mutation(const std::string& in, std::size_t max_size, std::minstd_rand& rng) {
  if (json_nested_too_deep(in).has_value()) return {};
  nlohmann::json doc = nlohmann::json::parse(in, nullptr, false);
  if (doc.is_discarded()) return {};
  // Every value, without recursion (the depth is bounded above, but keep the mutator flat).
  std::vector<nlohmann::json*> nodes{&doc};
  for (std::size_t k = 0; k < nodes.size() && nodes.size() < 100000; ++k)
    if (nodes[k]->is_structured())
      for (auto& child : *nodes[k]) nodes.push_back(&child);
  nlohmann::json* target = nodes[rng() % nodes.size()];
  const std::string original = target->dump();
  const std::string marker = "\x01granbend-fuzz-marker\x01";
  *target = marker;
  std::string text = doc.dump();
  const std::string quoted = nlohmann::json(marker).dump();
  const std::size_t at = text.find(quoted);
  if (at == std::string::npos) return {};
  const std::size_t room = max_size > text.size() + original.size() ? max_size - text.size() - original.size() : 0;
  std::string replacement;
  switch (rng() % 6) {
    case 0: {  // nested deep
      const std::size_t levels = std::min<std::size_t>(room / 2, 1 + rng() % 300000);
      const bool objects = rng() % 2;
      replacement.reserve(2 * levels + original.size());
      for (std::size_t k = 0; k < levels; ++k) replacement += objects ? "{\"k\":" : "[";
      replacement += original;
      for (std::size_t k = 0; k < levels; ++k) replacement += objects ? '}' : ']';
      break;
    }
    case 1: {  // repeated
      const std::size_t copies = std::min<std::size_t>(room / (original.size() + 1), 1 + rng() % 100000);
      replacement = "[";
      for (std::size_t k = 0; k < copies; ++k) replacement += (k ? "," : "") + original;
      replacement += "]";
      break;
    }
    case 2:  // a long string
      replacement = nlohmann::json(std::string(std::min<std::size_t>(room, 1 + rng() % 1000000), 'x')).dump();
      break;
    default: {  // a value the reader does not expect there
      static const char* const odd[] = {"1e999", "-1e999", "18446744073709551616", "-9223372036854775809", "-0", "1e-400",
                                        "null", "true", "\"\"", "{}", "[]", "0.5", "-1", "9223372036854775807",
                                        "\"\\u0000\"", "\"\\ud800\""};
      replacement = odd[rng() % (sizeof odd / sizeof odd[0])];
    }
  }
  text.replace(at, quoted.size(), replacement);
  return text.size() <= max_size ? text : std::string();
}

}  // namespace granbend::fuzz

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size, std::size_t max_size,
                                               unsigned int seed) {
  std::minstd_rand rng(seed);
  if (rng() % 2) {
    const std::string out =
        granbend::fuzz::structural_mutation(std::string(reinterpret_cast<const char*>(data), size), max_size, rng);
    if (!out.empty()) {
      std::memcpy(data, out.data(), out.size());
      return out.size();
    }
  }
  return LLVMFuzzerMutate(data, size, max_size);
}
#endif
