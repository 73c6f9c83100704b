#pragma once
// One ensemble member of a preset, end to end (assembly, initial biaxial
// loading, probes on every saved state), and the ensemble statistics.
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "engine/input_error.hpp"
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

// Live control of run_member (the GUI's engine thread). Every callback runs on
// the thread that runs the member, at the engine's observer points (every
// check of a relaxation, every curve record of the biaxial stage, every 500
// steps of the packing's free compression, every `dynamics_chunk` steps of
// plain dynamics). `check` may block (pause, single-step) and may throw to
// abandon the member (reset); nothing else in the member's numbers depends on
// whether hooks are given (same preset and seed, same results).
struct LiveStage {
  std::string name;    // packing, biaxial, flexible, compression, extension, bending, dynamics
  double strain = -1;  // the saved state's strain, < 0 when none
  int index = 0;       // 0-based position among the member's stages
  int count = 1;       // stages of this member (known from the preset)
};
struct LiveCheck {
  const World& world;
  const FlexibleBoundary* boundary = nullptr;
  const Rve* rve = nullptr;
  const Configuration* reference = nullptr;  // the probe's start (rotation field)
  std::uint64_t seed = 0;
  const LiveStage& stage;
  std::uint64_t member_steps = 0;  // steps of this member so far, over all stages (monotone)
  double stage_progress = -1;      // in [0, 1]; < 0 when unknown
};
struct LiveCurvePoint {  // one record of the initial-loading curve (BiaxialRecord)
  std::uint64_t seed = 0;
  double strain_11 = 0, stress_ratio = 0, volumetric_strain = 0;
  bool final_curve = false;  // true: from the stage's recorded curve after it ended (replaces the live points)
};
struct LiveResidual {  // equilibrium measure (equilibrium.hpp) at a check
  std::uint64_t seed = 0;
  std::uint64_t member_steps = 0;
  std::string stage;
  double force_ratio = 0, moment_ratio = 0;
};
struct LiveProbe {  // a finished probe, its record as in results.json (members[].states[].flexible.probes)
  std::uint64_t seed = 0;
  double strain = 0;
  std::string kind;
  nlohmann::json record;
  bool primary = true;  // of the preset's style (false: a probes.compare_with style)
};
struct LiveHooks {
  std::function<void(const LiveStage&)> stage;  // a stage begins (then `check` runs once on its start state)
  std::function<void(const LiveCheck&)> check;
  std::function<void(const LiveCurvePoint&)> curve;
  std::function<void(const LiveResidual&)> residual;
  std::function<void(const LiveProbe&)> probe;
  double residual_interval_seconds = 0.02;  // at most one residual per interval (it costs a pass over the contacts)
  std::uint64_t dynamics_chunk = 100;
};

// Runs member `seed`; files (states, curves, CSV) go under out_dir. Returns
// the member's record (see docs/presets.md, "results.json"). Throws on
// numerical blow-up or bad input.
nlohmann::json run_member(const Preset& preset, std::uint64_t seed, const std::string& out_dir,
                          const ProgressFn& progress, const FrameSink& frames = {}, const LiveHooks* live = nullptr);

// The InputError an engine's invalid_argument stands for, if it is the input's doing: a
// periodic cell too small for its particles (at /assembly/count for a generated packing, or the
// imported CSV). run_member throws it instead; the GUI's preview says it before Run.
std::optional<InputError> input_error_of(const Preset& preset, std::uint64_t seed, const std::invalid_argument& e);

// The number of stages run_member runs for this preset (LiveStage::count); an imported assembly
// without a periodic cell (periodic_start false) has no biaxial stage and no probes.
int member_stage_count(const Preset& preset, bool periodic_start = true);

// Ensemble statistics over member records (sorted by seed): the moduli as
// {mean, stderr, n} per strain state, the largest sum mismatch, run times.
nlohmann::json aggregate_members(const nlohmann::json& members);

// results.json of a preset's finished members: aggregate_members() plus the preset's identity
// and the member records (the headless run and the GUI write the same file).
nlohmann::json assemble_results(const Preset& preset, const nlohmann::json& members);

// Tables in the layout of the paper's Tables 1 and 3 (CSV text).
std::string table_keps_csv(const nlohmann::json& results);
std::string table_kpsi_csv(const nlohmann::json& results);

}  // namespace granbend
