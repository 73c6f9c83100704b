#pragma once
// Entry point of the Qt6 workbench (granbend-gui without --headless), with the hidden helpers
// used for screenshots and for measuring the view's frame rate.
#include <string>
#include <vector>

namespace granbend::gui {

struct GuiOptions {
  std::string preset_path;       // opened at start (else the default presets/bend.json when found)
  bool run = false;              // start the run at once
  std::string screenshot;        // save a PNG of the window, then quit
  double screenshot_after = 5;   // seconds after start (sooner if the run ends)
  double bench_view = 0;         // > 0: measure the view's frame rate for this many seconds, print, quit
  double bench_warmup = 10;      // seconds of running before the measurement
  int width = 1600, height = 1000;  // window size
  int engine_nice = 10;          // the engine thread's niceness (EngineWorker::set_engine_nice)
  std::vector<std::string> overlays;  // overlay toggles to set at start: NAME on, -NAME off
  std::string increment_source;  // the increment field's field at start: probe or stability_mode
};

/// True when Qt can open a window here; otherwise `why` says what is missing.
bool display_available(std::string* why);

/// Runs the GUI; returns the process exit code.
int run_gui(int argc, char** argv, const GuiOptions& options);

}  // namespace granbend::gui
