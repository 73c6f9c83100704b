#include "gui_app.hpp"

#include <QApplication>
#include <QDir>
#include <QElapsedTimer>
#include <QFileInfo>
#include <QSurfaceFormat>
#include <QTimer>
#include <cstdio>
#include <cstdlib>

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
};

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
  // Qt sees only the program name: every option is CLI11's (main.cpp).
  int qt_argc = 1;
  char* qt_argv[] = {argv[0], nullptr};
  (void)argc;
  QApplication app(qt_argc, qt_argv);
  QApplication::setApplicationName("granbend-gui");
  QApplication::setOrganizationName("granbend");
  MainWindow window;
  window.resize(options.width, options.height);
  const QString preset = options.preset_path.empty() ? default_preset() : QString::fromStdString(options.preset_path);
  if (!preset.isEmpty()) window.open_preset(preset);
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
        const QImage image = window.grab().toImage();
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
    // The view alone in the window (no preset dock, no plots), so that it has the window's size.
    window.show_view_only();
    auto* clock = new QElapsedTimer;
    clock->start();
    auto* state = new BenchState;
    VtkView* view = window.view();
    QObject::connect(view, &VtkView::frame_drawn, &window, [&, clock, state, view](double) {
      const double now = static_cast<double>(clock->elapsed());
      if (now >= 1000.0 * options.bench_warmup && state->frames0 < 0) {
        state->frames0 = view->frames_drawn();
        state->updates0 = view->scene_updates();
        state->t0 = now;
      }
      if (state->frames0 >= 0 && now - state->t0 >= 1000.0 * options.bench_view) {
        const double seconds = (now - state->t0) * 1e-3;
        const int frames = view->frames_drawn() - state->frames0;
        const auto snap = view->snapshot();
        std::printf("bench-view: %d frames in %.2f s = %.1f frames/s (%d with a new snapshot = %.1f/s); view %dx%d; "
                    "mean paint %.1f ms; %zu particles, %zu contacts in the last snapshot; stage %s\n",
                    frames, seconds, frames / seconds, view->scene_updates() - state->updates0,
                    (view->scene_updates() - state->updates0) / seconds, view->width(), view->height(),
                    view->mean_paint_ms(),
                    snap ? snap->count() : 0, snap ? snap->contacts.size() : 0,
                    window.worker().status().stage.name.c_str());
        std::fflush(stdout);
        // Leave at once: quitting the event loop in the middle of this repaint storm crashed in
        // Qt's xcb flush (QXcbWindow::needsSync) under Xvfb; the measurement is complete.
        window.worker().reset();
        std::_Exit(0);
      }
      QTimer::singleShot(0, view, [view] { view->update(); });
    });
    QTimer::singleShot(100, view, [view] { view->update(); });
  }
  const int code = app.exec();
  return exit_code != 0 ? exit_code : code;
}

}  // namespace granbend::gui
