#pragma once
// One ensemble member of a preset, end to end (assembly, initial biaxial
// loading, probes on every saved state), and the ensemble statistics.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "preset.hpp"

namespace granbend {

using ProgressFn = std::function<void(const std::string&)>;

// A request for a picture of the current state (the headless frames); the
// pointers are null where the stage has no boundary, RVE or reference.
struct FrameRequest {
  const World& world;
  const FlexibleBoundary* boundary = nullptr;
  const Rve* rve = nullptr;
  const Configuration* reference = nullptr;  // for the rotation field of a probe
  std::uint64_t seed = 0;
  std::string stage;   // e.g. "packed", "biaxial", "flexible", "bending"
  double strain = -1;  // the saved state's strain, < 0 when none
};
using FrameSink = std::function<void(const FrameRequest&)>;

// Runs member `seed`; files (states, curves, CSV) go under out_dir. Returns
// the member's record (see docs/presets.md, "results.json"). Throws on
// numerical blow-up or bad input.
nlohmann::json run_member(const Preset& preset, std::uint64_t seed, const std::string& out_dir,
                          const ProgressFn& progress, const FrameSink& frames = {});

// Ensemble statistics over member records (sorted by seed): the moduli as
// {mean, stderr, n} per strain state, the largest sum mismatch, run times.
nlohmann::json aggregate_members(const nlohmann::json& members);

// Tables in the layout of the paper's Tables 1 and 3 (CSV text).
std::string table_keps_csv(const nlohmann::json& results);
std::string table_kpsi_csv(const nlohmann::json& results);

}  // namespace granbend
