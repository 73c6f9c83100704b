// libFuzzer target: the preset parser (app/preset.cpp) on arbitrary bytes.
// Every input must either parse into a preset the engine accepts or be
// rejected with an InputError; anything else (another exception, a crash,
// UB, a hang) is a bug.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "app/preset.hpp"
#include "engine/input_error.hpp"
#include "tests/fuzz/json_mutator.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  granbend::Preset preset;
  try {
    preset = granbend::parse_preset(text, "fuzz.json");
  } catch (const granbend::InputError&) {
    return 0;  // rejected with a message: fine
  }
  // A preset that parses must be one the engine takes: the parser is the only
  // gate between a user's file and check_params' invalid_argument (exit 4).
  try {
    granbend::check_params(preset.world);
    granbend::make_shape(preset.packing.shape);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "preset parsed but the engine rejects it: %s\n", e.what());
    std::abort();
  }
  if (preset.seeds.empty()) std::abort();
  return 0;
}
