// granbend-gui: the workbench. Without --headless it opens the Qt6 GUI (app/gui/, when the build
// has Qt6); `--headless` runs a preset without any display.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>

#include "engine/allocator.hpp"
#include "headless.hpp"
#ifdef GRANBEND_HAVE_RENDER
#include "frame_writer.hpp"
#endif
#ifdef GRANBEND_HAVE_GUI
#include "gui/gui_app.hpp"
#endif

int main(int argc, char** argv) {
  granbend::retain_freed_memory();  // engine/allocator.hpp: the stiffness probes' factorisations reuse memory
  CLI::App app{"granbend: 2D DEM workbench for higher-order stress-strain experiments (Kuhn & Chang)",
               "granbend-gui"};
  granbend::HeadlessOptions options;
  bool headless = false;
  std::string shard;
  std::vector<std::string> merge;
  app.add_flag("--headless", headless, "Run the preset without a display and exit");
  app.add_option("--preset", options.preset_path, "Experiment preset (JSON, see docs/presets.md)")
      ->check(CLI::ExistingFile);
  app.add_option("--out", options.out_dir, "Output directory for results.json, tables, members, states")
      ->capture_default_str();
  app.add_option("--seed", options.seed_override, "Run only this seed instead of the preset's ensemble");
  app.add_flag("--resume", options.resume, "Skip members already finished in --out");
  app.add_option("--shard", shard, "Run shard i of n (every n-th member, from 0), e.g. 3/10");
  app.add_option("--threads", options.threads, "Members in parallel (0 = all cores; default: the preset's)");
  app.add_option("--threads-per-member", options.threads_per_member,
                 "Threads stepping each member (default: the preset's threads_per_member; results are the same bit for bit)")
      ->check(CLI::Range(1, 256));
  app.add_option("--merge", merge, "Merge the member results of these output directories into --out (needs --preset)")
      ->check(CLI::ExistingDirectory);
  app.add_flag("-q,--quiet", options.quiet, "No progress on stderr");
  std::uint64_t frames_every = 0;
  std::string size;
  auto* frames_opt = app.add_option("--frames", frames_every,
                                    "Render PNG frames to OUT/frames at the end of every stage, and every N steps "
                                    "within stages (0 = stage ends only); headless, through OSMesa");
  frames_opt->expected(0, 1);
  app.add_option("--size", size, "Frame size WxH (default: the preset's, 1024x1024)");
  bool vtk = false;
  app.add_flag("--vtk", vtk, "Write VTK XML (.vtp per stage end, .pvd series per member) to OUT/vtk for ParaView");
  // The GUI's own options (ignored with --headless).
  bool gui_run = false;
  std::string screenshot, window_size;
  double screenshot_after = 5.0, bench_view = 0.0, bench_warmup = 10.0;
  app.add_flag("--run", gui_run, "GUI: start running the preset at once");
  app.add_option("--screenshot", screenshot, "GUI: save a PNG of the window after --screenshot-after seconds, then quit");
  app.add_option("--screenshot-after", screenshot_after, "GUI: seconds before --screenshot (sooner when the run ends)")
      ->capture_default_str();
  app.add_option("--window", window_size, "GUI: window size WxH (default 1600x1000)");
  std::vector<std::string> overlays;
  std::string increment_source;
  app.add_option("--overlay", overlays,
                 "GUI: switch an overlay toggle at start, NAME on or -NAME off (particles, force_chains, rotation, "
                 "orientation, increment_field, flexible_chain, rve_through_centres, rve_encompassing, periodic_cell, "
                 "text, keys); repeatable")
      ->allow_extra_args(false);
  app.add_option("--increment-source", increment_source, "GUI: the increment field's field at start")
      ->check(CLI::IsMember({"probe", "stability_mode"}));
  int engine_nice = 10;
  app.add_option("--engine-nice", engine_nice,
                 "GUI: scheduling niceness of the engine thread (0 = the GUI's; higher leaves more CPU to the view)")
      ->check(CLI::Range(0, 19))
      ->capture_default_str();
  app.add_option("--bench-view", bench_view,
                 "GUI: measure the view's frame rate for this many seconds while the engine runs, print it, quit");
  app.add_option("--bench-warmup", bench_warmup, "GUI: seconds of running before --bench-view measures")
      ->capture_default_str();
  app.footer(
      "Without --headless (and without --merge) granbend-gui opens the workbench window; it needs a display\n"
      "(DISPLAY), e.g. xvfb-run -s '-screen 0 1600x1000x24' granbend-gui --preset P.\n"
      "Exit codes: 0 success, 1 bad command line (or no display for the GUI), 2 bad preset or input file,\n"
      "3 numerical blow-up (step and particle reported), 4 other runtime error.");
  int window_w = 1600, window_h = 1000;
  try {
    app.parse(argc, argv);
    if (!shard.empty()) {
      const auto slash = shard.find('/');
      if (slash == std::string::npos) throw CLI::ValidationError("--shard", "expected i/n, e.g. 0/4");
      options.shard_index = std::stoi(shard.substr(0, slash));
      options.shard_count = std::stoi(shard.substr(slash + 1));
      if (options.shard_count < 1 || options.shard_index < 0 || options.shard_index >= options.shard_count)
        throw CLI::ValidationError("--shard", "expected 0 <= i < n");
    }
    options.frames_on = frames_opt->count() > 0;
    options.vtk_on = vtk;
    options.frames_every = frames_every;
    if (!size.empty()) {
      const auto x = size.find('x');
      if (x == std::string::npos) throw CLI::ValidationError("--size", "expected WxH, e.g. 800x600");
      options.frame_width = std::stoi(size.substr(0, x));
      options.frame_height = std::stoi(size.substr(x + 1));
      if (options.frame_width < 16 || options.frame_height < 16 || options.frame_width > 8192 ||
          options.frame_height > 8192)
        throw CLI::ValidationError("--size", "expected 16..8192 pixels each way");
    }
    if (!window_size.empty()) {
      const auto x = window_size.find('x');
      if (x == std::string::npos) throw CLI::ValidationError("--window", "expected WxH, e.g. 1280x800");
      window_w = std::stoi(window_size.substr(0, x));
      window_h = std::stoi(window_size.substr(x + 1));
      if (window_w < 320 || window_h < 240 || window_w > 8192 || window_h > 8192)
        throw CLI::ValidationError("--window", "expected 320..8192 x 240..8192 pixels");
    }
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : granbend::kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "granbend-gui: --shard/--size/--window: bad value (%s)\n", e.what());
    return granbend::kExitUsage;
  }
#ifdef GRANBEND_HAVE_GUI
  if (!headless && merge.empty()) {
    granbend::gui::GuiOptions gui;
    gui.preset_path = options.preset_path;
    gui.run = gui_run;
    gui.screenshot = screenshot;
    gui.screenshot_after = screenshot_after;
    gui.bench_view = bench_view;
    gui.bench_warmup = bench_warmup;
    gui.engine_nice = engine_nice;
    gui.overlays = overlays;
    gui.increment_source = increment_source;
    gui.width = window_w;
    gui.height = window_h;
    return granbend::gui::run_gui(argc, argv, gui);
  }
#endif
  if (options.preset_path.empty()) {
    std::fprintf(stderr, "granbend-gui: --preset is required (see --help)\n");
    return granbend::kExitUsage;
  }
  if (!merge.empty()) return granbend::merge_results(merge, options.out_dir, options.preset_path);
#ifdef GRANBEND_HAVE_RENDER
  options.make_frame_sink = granbend::make_png_frame_sink;
#endif
  if (!headless) std::fprintf(stderr, "granbend-gui: this build has no GUI yet; running headless.\n");
  return granbend::run_headless(options);
}
