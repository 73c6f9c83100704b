#pragma once
// The headless run: preset -> engine -> files, no display needed.
#include <string>

namespace granbend {

// Exit codes of granbend-gui (documented in the README and --help).
enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 1,          // bad command line
  kExitInputError = 2,     // bad preset or input file
  kExitNumericalBlowup = 3,
  kExitRuntimeError = 4,
};

struct HeadlessOptions {
  std::string preset_path;
  std::string out_dir = "granbend-out";
  bool quiet = false;
  long long seed_override = -1;  // >= 0 replaces the preset's seed (ensemble of one)
};

int run_headless(const HeadlessOptions& options);

}  // namespace granbend
