// libFuzzer target: member files as --resume and --merge read them (parse_member_record, with
// the default preset), then the results and tables made from the record. Every input is either
// a member record all of that reads or an InputError naming the file; anything else (another
// exception, a crash, UB, a hang) is a bug.
#include <cstdint>
#include <string>

#include "app/experiment.hpp"
#include "app/headless.hpp"
#include "app/preset.hpp"
#include "engine/input_error.hpp"
#include "tests/fuzz/json_mutator.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const granbend::Preset preset = granbend::parse_preset(R"({"probes": {"enabled": true}})", "fuzz.json");
  const std::string text(reinterpret_cast<const char*>(data), size);
  nlohmann::json member;
  try {
    member = granbend::parse_member_record(text, "members/seed1.json", preset);
  } catch (const granbend::InputError&) {
    return 0;  // rejected with a message: fine
  }
  const nlohmann::json results = granbend::assemble_results(preset, nlohmann::json::array({member}));
  (void)results.dump();
  (void)granbend::table_keps_csv(results);
  (void)granbend::table_kpsi_csv(results);
  return 0;
}
