#include "gui_app.hpp"

#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QDir>
#include <QElapsedTimer>
#include <QFileInfo>
#include <QSurfaceFormat>
#include <QTimer>
#include <algorithm>
#include <array>
#include <vector>
#include <cstdio>
#include <string>
#include <cstdlib>

#include "app/cpu_time.hpp"
#include "engine_worker.hpp"
#include "main_window.hpp"
#include "plots_panel.hpp"
#include "vtk_view.hpp"

namespace granbend::gui {

bool display_available(std::string* why) {
  const char* platform = std::getenv("QT_QPA_PLATFORM");
  if (platform != nullptr && *platform != '\0') return true;  // the user chose a platform
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((display != nullptr && *display != '\0') || (wayland != nullptr && *wayland != '\0')) return true;
  if (why)
    *why = "no display: DISPLAY is not set. Use --headless --preset P for the command-line run, or start the GUI "
           "under a display server (e.g. xvfb-run -s '-screen 0 1600x1000x24' granbend-gui).";
  return false;
}

namespace {

// What VTK's QVTKOpenGLNativeWidget asks for: OpenGL 3.2 core, no multisampling in the context
// (VTK renders into its own framebuffer), set before the application exists.
void set_default_surface_format() {
  QSurfaceFormat f;
  f.setRenderableType(QSurfaceFormat::OpenGL);
  f.setVersion(3, 2);
  f.setProfile(QSurfaceFormat::CoreProfile);
  f.setSwapBehavior(QSurfaceFormat::DoubleBuffer);
  f.setRedBufferSize(8);
  f.setGreenBufferSize(8);
  f.setBlueBufferSize(8);
  f.setAlphaBufferSize(8);
  f.setDepthBufferSize(24);
  f.setStencilBufferSize(0);
  f.setSamples(0);
  QSurfaceFormat::setDefaultFormat(f);
}

struct BenchState {
  int frames0 = -1;
  int updates0 = 0;
  double t0 = 0;
  ViewTimes view0;
  render::SceneUpdateTimes scene0;
  std::array<render::LayerStats, render::kLayerCount> layers0{};
  EngineWorker::SnapshotTimes snaps0;
  double last_frame = -1, max_interval = 0;
  bool done = false;  // the measurement is over (the layer costs repaint synchronously)
  double cpu0 = 0;    // the GUI thread's CPU time at the start, ms
  double engine_cpu0 = 0;           // the engine thread's CPU time at the start, s
  std::uint64_t engine_steps0 = 0;  // the member's steps at the start
};

// The per-frame breakdown of the measurement window (differences of the running sums).
void print_breakdown(const BenchState& b, VtkView& view, EngineWorker& worker, double seconds) {
  const ViewTimes& v = view.times();
  const int frames = v.frames - b.view0.frames, updates = v.updates - b.view0.updates;
  const int plain = frames - updates;
  auto per = [](double sum, int n) { return n > 0 ? sum / n : 0.0; };
  const double paint = v.paint_ms - b.view0.paint_ms;
  std::printf("bench-view breakdown (ms): paint %.1f per frame = %.1f %% of wall time (the rest: the swap, "
              "the event loop; longest frame interval %.0f ms)\n",
              per(paint, frames), 100.0 * paint / (1000.0 * seconds), b.max_interval);
  std::printf("  GUI thread CPU time per frame, all of it (paint, swap, event loop; with LP_NUM_THREADS=0 "
              "also llvmpipe's rasterisation): %.1f ms\n",
              per(thread_cpu_ms() - b.cpu0, frames));
  std::printf("  after the paint: the swap %.1f, then the event loop until the next paint %.1f\n",
              per(v.swap_ms - b.view0.swap_ms, frames), per(v.between_ms - b.view0.between_ms, frames));
  std::printf("  frames without a scene update (%d): render %.1f, blit %.1f\n", plain,
              per(v.render_ms - b.view0.render_ms, plain), per(v.blit_ms - b.view0.blit_ms, frames));
  std::printf("  frames with a scene update (%d): Scene::update %.1f + render (with buffer uploads) %.1f\n", updates,
              per(v.update_ms - b.view0.update_ms, updates), per(v.render_updated_ms - b.view0.render_updated_ms, updates));
  std::printf("  GUI thread CPU time: render %.1f without a scene update, Scene::update %.1f + render %.1f with one\n",
              per(v.render_cpu_ms - b.view0.render_cpu_ms, plain), per(v.update_cpu_ms - b.view0.update_cpu_ms, updates),
              per(v.render_updated_cpu_ms - b.view0.render_updated_cpu_ms, updates));
  const render::SceneUpdateTimes st = view.scene().update_times();
  const int su = st.updates - b.scene0.updates;
  std::printf("  Scene::update by part, per update: prepare (colours, layout, camera) %.2f, keys %.2f",
              per(st.prepare_ms - b.scene0.prepare_ms, su), per(st.keys_ms - b.scene0.keys_ms, su));
  for (int k = 0; k < render::kLayerCount; ++k) {
    const render::LayerStats l = view.scene().stats(static_cast<render::Layer>(k));
    const int n = (l.builds + l.updates) - (b.layers0[k].builds + b.layers0[k].updates);
    if (n <= 0) continue;
    std::printf(", %s %.2f (%d builds)", std::string(render::to_string(static_cast<render::Layer>(k))).c_str(),
                per(l.milliseconds - b.layers0[k].milliseconds, su), l.builds - b.layers0[k].builds);
  }
  std::printf("\n");
  const EngineStatus es = worker.status();
  std::printf("  engine thread: %.0f %% of a core (niceness %d), %.0f steps/s\n",
              100.0 * (worker.engine_cpu_seconds() - b.engine_cpu0) / seconds, worker.engine_nice(),
              static_cast<double>(es.member_steps - b.engine_steps0) / seconds);
  const EngineWorker::SnapshotTimes sn = worker.snapshot_times();
  std::printf("  engine thread: %d snapshots, make_snapshot %.1f ms each (%.1f %% of the engine thread's time)\n",
              sn.made - b.snaps0.made, per(sn.ms - b.snaps0.ms, sn.made - b.snaps0.made),
              100.0 * (sn.ms - b.snaps0.ms) / (1000.0 * seconds));
}

// The render time of the scene as it is with one part left out at a time (the snapshot of the
// last paint, the engine still stepping): which layer the rasteriser spends its time on.
void print_layer_costs(VtkView& view) {
  const render::SceneOptions all = view.options();
  struct Variant {
    const char* name;
    render::SceneOptions options;
  };
  std::vector<Variant> variants{{"everything", all}};
  auto add = [&](const char* name, auto change) {
    render::SceneOptions o = all;
    change(o);
    variants.push_back({name, o});
  };
  add("no particle edges", [](render::SceneOptions& o) { o.particle_edges = false; });
  add("no particles", [](render::SceneOptions& o) { o.particles = false; });
  add("no force chains", [](render::SceneOptions& o) { o.force_chains = false; });
  add("no text, no keys", [](render::SceneOptions& o) { o.text = o.keys = false; });
  add("nothing", [](render::SceneOptions& o) {
    o.particles = o.force_chains = o.text = o.keys = o.rotation = o.orientation = false;
    o.flexible_chain = o.periodic_cell = o.rve_encompassing = o.rve_through_centres = false;
  });
  std::printf("  render alone (ms, median of 5, same snapshot; GUI thread CPU):");
  for (const Variant& v : variants) {
    view.set_options(v.options);
    view.repaint();  // applies the options
    std::vector<double> ms, cpu;
    for (int k = 0; k < 5; ++k) {
      const double before = view.times().render_ms, before_cpu = view.times().render_cpu_ms;
      const int updates = view.times().updates;
      view.repaint();
      if (view.times().updates == updates) {
        ms.push_back(view.times().render_ms - before);
        cpu.push_back(view.times().render_cpu_ms - before_cpu);
      }
    }
    std::vector<double> up;  // the same snapshot copied in again: render with the buffer uploads
    for (int k = 0; k < 5; ++k) {
      const double before = view.times().render_updated_ms;
      view.set_options(v.options);
      view.repaint();
      up.push_back(view.times().render_updated_ms - before);
    }
    std::sort(ms.begin(), ms.end());
    std::sort(up.begin(), up.end());
    std::sort(cpu.begin(), cpu.end());
    if (!ms.empty()) std::printf("\n    %s %.1f (after an update %.1f; CPU %.1f)", v.name, ms[ms.size() / 2], up[up.size() / 2], cpu[cpu.size() / 2]);
  }
  std::printf("\n");
  view.set_options(all);
}

std::string load_average() {
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  if (f == nullptr) return "?\n";
  char buf[128] = {0};
  const bool ok = std::fgets(buf, sizeof buf, f) != nullptr;
  std::fclose(f);
  return ok ? std::string(buf) : std::string("?\n");
}

QString default_preset() {
  const QString p = QDir(QStringLiteral(GRANBEND_PRESETS_DIR)).filePath("bend.json");
  return QFileInfo::exists(p) ? p : QString();
}

}  // namespace

int run_gui(int argc, char** argv, const GuiOptions& options) {
  std::string why;
  if (!display_available(&why)) {
    std::fprintf(stderr, "granbend-gui: %s\n", why.c_str());
    return 1;
  }
  set_default_surface_format();
  // Qt's xcb plugin delivers QWindow::requestUpdate (the view's update()) after an idle timer
  // of 5 ms by default; that was 5 of the 7-8 ms between a swap and the next paint of the view
  // (docs/gui.md, "Frame rate"). A user's own setting wins.
  if (qEnvironmentVariableIsEmpty("QT_QPA_UPDATE_IDLE_TIME")) qputenv("QT_QPA_UPDATE_IDLE_TIME", "0");
  // Qt sees only the program name: every option is CLI11's (main.cpp).
  int qt_argc = 1;
  char* qt_argv[] = {argv[0], nullptr};
  (void)argc;
  QApplication app(qt_argc, qt_argv);
  QApplication::setApplicationName("granbend-gui");
  QApplication::setOrganizationName("granbend");
  MainWindow window;
  window.worker().set_engine_nice(options.engine_nice);
  window.resize(options.width, options.height);
  const QString preset = options.preset_path.empty() ? default_preset() : QString::fromStdString(options.preset_path);
  if (!preset.isEmpty()) window.open_preset(preset);
  for (const std::string& name : options.overlays) {
    const bool off = !name.empty() && name.front() == '-';
    QAction* toggle = window.overlay_action(QString::fromStdString(off ? name.substr(1) : name));
    if (toggle == nullptr) {
      std::fprintf(stderr, "granbend-gui: --overlay %s: no such overlay\n", name.c_str());
      return 1;
    }
    toggle->setChecked(!off);
  }
  if (options.increment_source == "stability_mode") window.increment_source()->setCurrentIndex(1);
  window.show();
  if (options.run) QTimer::singleShot(0, &window, [&] { window.run(); });

  int exit_code = 0;
  if (!options.screenshot.empty()) {
    // Screenshot of the whole window after `screenshot_after` seconds (or when the run ends).
    auto* clock = new QElapsedTimer;
    clock->start();
    auto* timer = new QTimer(&window);
    QObject::connect(timer, &QTimer::timeout, &window, [&, clock, timer] {
      if (static_cast<double>(clock->elapsed()) < 1000.0 * options.screenshot_after && !window.run_finished()) return;
      timer->stop();
      window.poll();
      QTimer::singleShot(300, &window, [&] {
        const QImage image = window.grab_window();
        if (image.isNull() || !image.save(QString::fromStdString(options.screenshot))) {
          std::fprintf(stderr, "granbend-gui: could not write %s\n", options.screenshot.c_str());
          exit_code = 4;
        } else {
          std::printf("screenshot: %s (%dx%d)\n", options.screenshot.c_str(), image.width(), image.height());
        }
        QApplication::quit();
      });
    });
    timer->start(100);
  }
  if (options.bench_view > 0) {
    // Frame rate of the view while the engine steps: after the warm-up, the view repaints as
    // fast as it can (each paint takes the newest snapshot when there is one) for bench_view s.
    // The view alone (no preset dock, no plots; the window grown so that the view itself has
    // the --window size), or with GRANBEND_BENCH_FULL_WINDOW=1 the whole window at that size.
    // Every frame pans the picture by a pixel, as a drag does (render only).
    const char* full = std::getenv("GRANBEND_BENCH_FULL_WINDOW");
    const bool view_only = full == nullptr || std::string(full) != "1";
    if (view_only) {
      window.show_view_only();
      QTimer::singleShot(50, &window, [&window, &options] {
        VtkView* v = window.view();
        window.resize(options.width + window.width() - v->width(), options.height + window.height() - v->height());
      });
    }
    auto* clock = new QElapsedTimer;
    clock->start();
    auto* state = new BenchState;
    VtkView* view = window.view();
    QObject::connect(view, &VtkView::frame_drawn, &window, [&, clock, state, view](double) {
      if (state->done) return;
      const double now = static_cast<double>(clock->elapsed());
      if (now >= 1000.0 * options.bench_warmup && state->frames0 < 0) {
        state->frames0 = view->frames_drawn();
        state->updates0 = view->scene_updates();
        state->t0 = now;
        state->view0 = view->times();
        state->scene0 = view->scene().update_times();
        for (int k = 0; k < render::kLayerCount; ++k) state->layers0[k] = view->scene().stats(static_cast<render::Layer>(k));
        state->snaps0 = window.worker().snapshot_times();
        state->last_frame = now;
        state->cpu0 = thread_cpu_ms();
        state->engine_cpu0 = window.worker().engine_cpu_seconds();
        state->engine_steps0 = window.worker().status().member_steps;
      } else if (state->frames0 >= 0) {
        state->max_interval = std::max(state->max_interval, now - state->last_frame);
        state->last_frame = now;
      }
      if (state->frames0 >= 0 && now - state->t0 >= 1000.0 * options.bench_view) {
        const double seconds = (now - state->t0) * 1e-3;
        const int frames = view->frames_drawn() - state->frames0;
        const auto snap = view->snapshot();
        std::printf("bench-view: %d frames in %.2f s = %.1f frames/s (%d with a new snapshot = %.1f/s); view %dx%d; "
                    "mean paint %.1f ms; %zu particles (%.1f outline points each), %zu contacts in the last snapshot; stage %s\n",
                    frames, seconds, frames / seconds, view->scene_updates() - state->updates0,
                    (view->scene_updates() - state->updates0) / seconds, view->width(), view->height(),
                    view->mean_paint_ms(),
                    snap ? snap->count() : 0,
                    snap && snap->count() > 0 ? static_cast<double>(snap->outline_points.size()) / static_cast<double>(snap->count()) : 0.0,
                    snap ? snap->contacts.size() : 0,
                    window.worker().status().stage.name.c_str());
        print_breakdown(*state, *view, window.worker(), seconds);
        state->done = true;
        print_layer_costs(*view);
        std::printf("  load average at the end: %s", load_average().c_str());
        std::fflush(stdout);
        // Leave at once: quitting the event loop in the middle of this repaint storm crashed in
        // Qt's xcb flush (QXcbWindow::needsSync) under Xvfb; the measurement is complete.
        window.worker().reset();
        std::_Exit(0);
      }
      const int frame = view->frames_drawn();
      const bool measuring = state->frames0 >= 0;
      QTimer::singleShot(0, view, [view, frame, measuring] {
        if (measuring) view->pan_pixels((frame / 20) % 2 == 0 ? 1.0 : -1.0, 0.0);
        view->update();
      });
    });
    QTimer::singleShot(100, view, [view] { view->update(); });
  }
  const int code = app.exec();
  return exit_code != 0 ? exit_code : code;
}

}  // namespace granbend::gui
