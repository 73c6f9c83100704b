#pragma once
// The VTK view of the workbench: render::Scene (the same scene code as the headless frames) in a
// vtkGenericOpenGLRenderWindow hosted by a QOpenGLWindow, which MainWindow embeds with
// QWidget::createWindowContainer. Debian's VTK Qt module is built for Qt5, so this does what
// VTK's QVTKOpenGLNativeWidget does (see /work/shared/notes/rendering-stack.md, "VTK inside a Qt6
// widget"): VTK renders into its own framebuffer over Qt's context, and paintGL blits it into the
// window's back buffer. A QOpenGLWindow rather than a QOpenGLWidget because the widget's frames
// go through Qt's composition of the whole window (a texture pass over the window and the swap),
// which took 24 ms of the 65 ms frame interval on llvmpipe at 1280x800 (docs/gui.md, "Frame
// rate"); the window is swapped on its own.
//
// Snapshots come in as shared immutable objects (the engine thread made them); the scene copies
// them into VTK on the GUI thread, so the engine never waits for drawing. Copying a snapshot into
// the scene (and VTK's upload of the new buffers in the next render) costs far more than a render
// of the scene as it is, so the two are decoupled: every paint renders, but a new snapshot is
// taken into the scene at most every update_interval_ms(), which adapts to the measured cost of
// an update so that updates take at most about half of the GUI thread's time. Pans and zooms
// only move the camera and render; they never wait for a snapshot. A change of the options (an
// overlay toggled, a new colouring) or of the size is applied at the next paint.
// Mouse: left or middle drag pans, the wheel zooms about the cursor, double-click fits.
#include <QElapsedTimer>
#include <QImage>
#include <QOpenGLWindow>
#include <memory>

#include "render/scene.hpp"
#include "render/snapshot.hpp"

class vtkGenericOpenGLRenderWindow;
class vtkTextActor;
class QTimer;

namespace granbend::gui {

/// Where the view's paints spent their time, summed since the view was made (milliseconds).
struct ViewTimes {
  int frames = 0;                 ///< paints
  int updates = 0;                ///< paints that copied a snapshot (or options) into the scene
  double paint_ms = 0;            ///< scene update + VTK render + blit
  double update_ms = 0;           ///< Scene::update
  double render_ms = 0;           ///< vtkRenderWindow::Render on paints without a scene update
  double render_updated_ms = 0;   ///< ... on paints with one (includes VTK's buffer uploads)
  double blit_ms = 0;             ///< VTK's framebuffer into Qt's
  /// From the end of a paint to Qt's frameSwapped (the swap), and from frameSwapped to the next
  /// paint (the event loop).
  double swap_ms = 0, between_ms = 0;
  /// The GUI thread's CPU time in the same parts (llvmpipe rasterises in its own threads unless
  /// LP_NUM_THREADS=0; with that, these are the work of a paint whatever the machine's load).
  double update_cpu_ms = 0, render_cpu_ms = 0, render_updated_cpu_ms = 0;
};

class VtkView : public QOpenGLWindow {
  Q_OBJECT

 public:
  VtkView();
  ~VtkView() override;

  /// Shows `snapshot` from the next due scene update on (schedules a paint then); a snapshot
  /// still waiting is replaced.
  void show_snapshot(std::shared_ptr<const render::Snapshot> snapshot);
  /// The snapshot the scene shows (the last one copied into it).
  std::shared_ptr<const render::Snapshot> snapshot() const { return snapshot_; }
  /// True while a snapshot waits for its scene update (the engine need not make another).
  bool snapshot_waiting() const { return pending_ != nullptr; }
  /// The shortest time between two scene updates from snapshots: at least kMinUpdateIntervalMs,
  /// and twice the measured cost of an update (Scene::update + the extra render time of the
  /// paint that uploads it), so that updates take at most half of the time.
  int update_interval_ms() const;
  static constexpr int kMinUpdateIntervalMs = 30;
  /// The frame size the snapshots' outlines should be sampled for: the view's smaller side times
  /// the zoom since the last fit (particles drawn larger need more outline points).
  int outline_pixels() const;

  /// Text shown centred in the view while it has no snapshot (before the first preview or run:
  /// what Run does, or why there is nothing to show).
  void set_hint(const QString& text);
  const QString& hint() const { return hint_; }

  void set_options(const render::SceneOptions& options);
  /// The options as the scene uses them (fit_camera off after a pan or zoom, until fit()).
  const render::SceneOptions& options() const { return options_; }
  /// Refits the camera to the assembly (and keeps refitting as snapshots arrive).
  void fit();
  /// Zooms by `factor` (> 1: closer) about the view's centre.
  void zoom(double factor);
  /// Moves the picture by (dx, dy) device pixels (a drag): the camera only, render only.
  void pan_pixels(double dx, double dy);

  render::Scene& scene() { return scene_; }
  int frames_drawn() const { return times_.frames; }
  /// Paints that copied a new snapshot (or new options) into the scene.
  int scene_updates() const { return times_.updates; }
  /// Mean time of the last paints (scene update + VTK render + blit), milliseconds.
  double mean_paint_ms() const { return mean_paint_ms_; }
  const ViewTimes& times() const { return times_; }
  /// Paints now (synchronously), as QWidget::repaint does.
  void repaint();
  /// The frame as shown: paints now and reads the back buffer inside that paint (after the
  /// swap a QOpenGLWindow's back buffer is undefined, so grabFramebuffer() outside paintGL is
  /// not the frame on every driver).
  QImage grab_frame();

 Q_SIGNALS:
  void frame_drawn(double milliseconds);

 protected:
  void initializeGL() override;
  void resizeGL(int w, int h) override;
  void paintGL() override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;

 private:
  void zoom_at(double factor, double px, double py);
  /// Starts the timer for the next due scene update, when one is wanted and not yet scheduled.
  void schedule_update();
  int device_width() const;
  int device_height() const;

  render::Scene scene_;
  vtkGenericOpenGLRenderWindow* window_ = nullptr;  // owned (VTK reference count)
  std::shared_ptr<const render::Snapshot> snapshot_;  // shown
  std::shared_ptr<const render::Snapshot> pending_;   // arrived, not yet due
  render::SceneOptions options_;
  bool scene_dirty_ = true;      // update the scene at the next paint (options, size, fit)
  bool refresh_wanted_ = false;
  double zoom_ = 1.0;            // magnification since the last fit  // update at the next due time (pixel widths after a zoom)
  QElapsedTimer clock_;
  qint64 last_update_ns_ = 0;
  qint64 paint_end_ns_ = -1, swapped_ns_ = -1;
  bool updated_once_ = false;
  double update_cost_ms_ = 0.0;  // smoothed extra cost of a paint with a scene update
  double render_ms_ = -1.0;      // smoothed render time of a paint without one (< 0: none yet)
  QTimer* due_timer_ = nullptr;
  vtkTextActor* hint_actor_ = nullptr;  // owned (VTK reference count)
  QString hint_;
  bool gl_ready_ = false;
  bool dragging_ = false;
  QPoint last_mouse_;
  bool grab_wanted_ = false;
  QImage grabbed_;
  double mean_paint_ms_ = 0.0;
  ViewTimes times_;
};

}  // namespace granbend::gui
