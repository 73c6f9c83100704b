#pragma once
// The VTK view of the workbench: render::Scene (the same scene code as the headless frames) in a
// vtkGenericOpenGLRenderWindow hosted by a QOpenGLWidget. Debian's VTK Qt module is built for
// Qt5, so this does what VTK's QVTKOpenGLNativeWidget does (see
// /work/shared/notes/rendering-stack.md, "VTK inside a Qt6 widget"): VTK renders into its own
// framebuffer over Qt's context, and paintGL blits it into the widget's framebuffer object.
//
// Snapshots come in as shared immutable objects (the engine thread made them); the scene copies
// them into VTK on the GUI thread at the next paint, so the engine never waits for drawing.
// Mouse: left or middle drag pans, the wheel zooms about the cursor, double-click fits.
#include <QElapsedTimer>
#include <QOpenGLWidget>
#include <memory>

#include "render/scene.hpp"
#include "render/snapshot.hpp"

class vtkGenericOpenGLRenderWindow;

namespace granbend::gui {

class VtkView : public QOpenGLWidget {
  Q_OBJECT

 public:
  explicit VtkView(QWidget* parent = nullptr);
  ~VtkView() override;

  /// Shows `snapshot` from the next paint on (schedules one).
  void show_snapshot(std::shared_ptr<const render::Snapshot> snapshot);
  std::shared_ptr<const render::Snapshot> snapshot() const { return snapshot_; }

  void set_options(const render::SceneOptions& options);
  /// The options as the scene uses them (fit_camera off after a pan or zoom, until fit()).
  const render::SceneOptions& options() const { return options_; }
  /// Refits the camera to the assembly (and keeps refitting as snapshots arrive).
  void fit();
  /// Zooms by `factor` (> 1: closer) about the view's centre.
  void zoom(double factor);

  render::Scene& scene() { return scene_; }
  int frames_drawn() const { return frames_; }
  /// Paints that copied a new snapshot (or new options) into the scene.
  int scene_updates() const { return scene_updates_; }
  /// Mean time of the last paints (scene update + VTK render + blit), milliseconds.
  double mean_paint_ms() const { return mean_paint_ms_; }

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
  int device_width() const;
  int device_height() const;

  render::Scene scene_;
  vtkGenericOpenGLRenderWindow* window_ = nullptr;  // owned (VTK reference count)
  std::shared_ptr<const render::Snapshot> snapshot_;
  render::SceneOptions options_;
  bool scene_dirty_ = true;
  bool gl_ready_ = false;
  bool dragging_ = false;
  QPoint last_mouse_;
  int frames_ = 0;
  int scene_updates_ = 0;
  double mean_paint_ms_ = 0.0;
};

}  // namespace granbend::gui
