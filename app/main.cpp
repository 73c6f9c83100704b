// granbend-gui: the workbench. `--headless` runs a preset without any display.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>

#include "headless.hpp"

int main(int argc, char** argv) {
  CLI::App app{"granbend: 2D DEM workbench for higher-order stress-strain experiments (Kuhn & Chang)",
               "granbend-gui"};
  granbend::HeadlessOptions options;
  bool headless = false;
  app.add_flag("--headless", headless, "Run the preset without a display and exit");
  app.add_option("--preset", options.preset_path, "Experiment preset (JSON, see docs/presets.md)")->check(CLI::ExistingFile);
  app.add_option("--out", options.out_dir, "Output directory for results.json, CSV tables and states")
      ->capture_default_str();
  app.add_option("--seed", options.seed_override, "Run only this seed instead of the preset's ensemble");
  app.add_flag("-q,--quiet", options.quiet, "No progress on stderr");
  app.footer(
      "Exit codes: 0 success, 1 bad command line, 2 bad preset or input file,\n"
      "3 numerical blow-up (step and particle reported), 4 other runtime error.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : granbend::kExitUsage;
  }
  if (!headless) {
    std::fprintf(stderr, "granbend-gui: this build has no GUI yet; running headless.\n");
  }
  if (options.preset_path.empty()) {
    std::fprintf(stderr, "granbend-gui: --preset is required with --headless\n");
    return granbend::kExitUsage;
  }
  return granbend::run_headless(options);
}
