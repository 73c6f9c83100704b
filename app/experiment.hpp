#pragma once
// One ensemble member of a preset, end to end (assembly, initial biaxial
// loading, probes on every saved state), and the ensemble statistics.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "preset.hpp"

namespace granbend {

using ProgressFn = std::function<void(const std::string&)>;

// Runs member `seed`; files (states, curves, CSV) go under out_dir. Returns
// the member's record (see docs/presets.md, "results.json"). Throws on
// numerical blow-up or bad input.
nlohmann::json run_member(const Preset& preset, std::uint64_t seed, const std::string& out_dir,
                          const ProgressFn& progress);

// Ensemble statistics over member records (sorted by seed): the moduli as
// {mean, stderr, n} per strain state, the largest sum mismatch, run times.
nlohmann::json aggregate_members(const nlohmann::json& members);

// Tables in the layout of the paper's Tables 1 and 3 (CSV text).
std::string table_keps_csv(const nlohmann::json& results);
std::string table_kpsi_csv(const nlohmann::json& results);

}  // namespace granbend
