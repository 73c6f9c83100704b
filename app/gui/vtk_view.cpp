#include "vtk_view.hpp"

#include <QMouseEvent>
#include <QOpenGLContext>
#include <QWheelEvent>
#include <cmath>

#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkOpenGLState.h>
#include <vtkRenderer.h>

namespace granbend::gui {

namespace {

// GL enums used here; no GL header, because <GL/glew.h> (VTK) and Qt's qopengl.h do not mix.
constexpr unsigned kGlDrawFramebuffer = 0x8CA9;  // GL_DRAW_FRAMEBUFFER
constexpr unsigned kGlLequal = 0x0203;           // GL_LEQUAL
constexpr int kGlColorBufferBit = 0x4000;        // GL_COLOR_BUFFER_BIT
constexpr int kGlNearest = 0x2600;               // GL_NEAREST

// VTK asks for its context to be current: trap 1 of the notes, make it current only when it is
// not, or Qt rebinds its framebuffer while VTK builds its own (a black widget).
void make_current(vtkObject*, unsigned long, void* client, void*) {
  auto* view = static_cast<QOpenGLWidget*>(client);
  if (QOpenGLContext::currentContext() != view->context()) view->makeCurrent();
}

void is_current(vtkObject*, unsigned long, void* client, void* call) {
  auto* view = static_cast<QOpenGLWidget*>(client);
  *static_cast<bool*>(call) = QOpenGLContext::currentContext() == view->context();
}

}  // namespace

VtkView::VtkView(QWidget* parent) : QOpenGLWidget(parent) {
  window_ = vtkGenericOpenGLRenderWindow::New();
  window_->SetOwnContext(false);
  window_->SetFrameBlitModeToNoBlit();  // paintGL blits into Qt's framebuffer object itself
  window_->SetReadyForRendering(false);
  window_->SetMultiSamples(0);
  // Trap 2: Qt's core-profile contexts are forward-compatible, so wide lines go through VTK's
  // geometry shader instead of glLineWidth.
  window_->SetForceMaximumHardwareLineWidth(1);
  window_->AddRenderer(&scene_.renderer());
  vtkNew<vtkCallbackCommand> mc;
  mc->SetCallback(make_current);
  mc->SetClientData(this);
  window_->AddObserver(vtkCommand::WindowMakeCurrentEvent, mc);
  vtkNew<vtkCallbackCommand> ic;
  ic->SetCallback(is_current);
  ic->SetClientData(this);
  window_->AddObserver(vtkCommand::WindowIsCurrentEvent, ic);
  setFocusPolicy(Qt::StrongFocus);
  setMinimumSize(200, 200);
}

VtkView::~VtkView() {
  if (gl_ready_) {
    makeCurrent();
    window_->RemoveRenderer(&scene_.renderer());
    window_->Finalize();  // releases VTK's GL resources while Qt's context is still current
    doneCurrent();
  } else {
    window_->RemoveRenderer(&scene_.renderer());
  }
  window_->Delete();
}

int VtkView::device_width() const { return std::max(1, static_cast<int>(std::lround(width() * devicePixelRatioF()))); }
int VtkView::device_height() const {
  return std::max(1, static_cast<int>(std::lround(height() * devicePixelRatioF())));
}

void VtkView::show_snapshot(std::shared_ptr<const render::Snapshot> snapshot) {
  snapshot_ = std::move(snapshot);
  scene_dirty_ = true;
  update();
}

void VtkView::set_options(const render::SceneOptions& options) {
  const bool fit = options_.fit_camera;
  options_ = options;
  options_.fit_camera = fit && options.fit_camera;
  scene_dirty_ = true;
  update();
}

void VtkView::fit() {
  options_.fit_camera = true;
  scene_dirty_ = true;
  update();
}

void VtkView::zoom(double factor) { zoom_at(factor, 0.5 * device_width(), 0.5 * device_height()); }

void VtkView::initializeGL() {
  // Trap 3: GLEW's pointers are NULL until VTK has initialised, so nothing here calls GL
  // directly; OpenGLInit runs GLEW over Qt's current context (GLX under Xvfb).
  window_->SetSize(device_width(), device_height());
  window_->SetPosition(0, 0);
  window_->OpenGLInit();
  gl_ready_ = true;
}

void VtkView::resizeGL(int, int) {
  window_->SetSize(device_width(), device_height());
  scene_dirty_ = true;  // keys, text and the camera fit depend on the size
}

void VtkView::paintGL() {
  if (!gl_ready_) return;
  QElapsedTimer timer;
  timer.start();
  const int w = device_width(), h = device_height();
  if (window_->GetSize()[0] != w || window_->GetSize()[1] != h) window_->SetSize(w, h);
  if (scene_dirty_ && snapshot_) {
    scene_.set_viewport_size(w, h);
    scene_.update(*snapshot_, options_);
    scene_dirty_ = false;
    ++scene_updates_;
  }
  vtkOpenGLState* state = window_->GetState();
  state->Reset();
  state->Push();
  state->vtkglDepthFunc(kGlLequal);  // Qt leaves GL_LESS; VTK expects GL_LEQUAL
  window_->SetReadyForRendering(true);
  window_->Render();
  window_->SetReadyForRendering(false);
  state->Pop();
  // Rendering may have made another context current (progress widgets); blit with ours.
  makeCurrent();
  state->PushFramebufferBindings();
  state->vtkglBindFramebuffer(kGlDrawFramebuffer, defaultFramebufferObject());
  window_->BlitDisplayFramebuffer(0, 0, 0, w, h, 0, 0, w, h, kGlColorBufferBit, kGlNearest);
  state->PopFramebufferBindings();
  const double ms = static_cast<double>(timer.nsecsElapsed()) * 1e-6;
  ++frames_;
  mean_paint_ms_ = frames_ == 1 ? ms : 0.9 * mean_paint_ms_ + 0.1 * ms;
  Q_EMIT frame_drawn(ms);
}

void VtkView::zoom_at(double factor, double px, double py) {
  if (!snapshot_ || factor <= 0.0) return;
  vtkCamera* camera = scene_.renderer().GetActiveCamera();
  // The world point under (px, py) stays there: c' = p + (c - p) / factor, scale' = scale / factor.
  const Vec2 p = scene_.pixel_to_world({px, py});
  const double* f = camera->GetFocalPoint();
  const double cx = p.x() + (f[0] - p.x()) / factor, cy = p.y() + (f[1] - p.y()) / factor;
  camera->SetFocalPoint(cx, cy, 0.0);
  camera->SetPosition(cx, cy, 10.0);
  camera->SetParallelScale(camera->GetParallelScale() / factor);
  options_.fit_camera = false;
  scene_dirty_ = true;  // band widths are in pixels
  update();
}

void VtkView::mousePressEvent(QMouseEvent* event) {
  if (event->button() == Qt::LeftButton || event->button() == Qt::MiddleButton) {
    dragging_ = true;
    last_mouse_ = event->position().toPoint();
  }
}

void VtkView::mouseMoveEvent(QMouseEvent* event) {
  if (!dragging_ || !snapshot_) return;
  const QPoint now = event->position().toPoint();
  const double dpr = devicePixelRatioF();
  vtkCamera* camera = scene_.renderer().GetActiveCamera();
  const double per_pixel = 2.0 * camera->GetParallelScale() / device_height();
  const double dx = -(now.x() - last_mouse_.x()) * dpr * per_pixel, dy = (now.y() - last_mouse_.y()) * dpr * per_pixel;
  const double* f = camera->GetFocalPoint();
  camera->SetFocalPoint(f[0] + dx, f[1] + dy, 0.0);
  const double* p = camera->GetPosition();
  camera->SetPosition(p[0] + dx, p[1] + dy, p[2]);
  last_mouse_ = now;
  options_.fit_camera = false;
  update();  // a pan changes no geometry: render only
}

void VtkView::mouseReleaseEvent(QMouseEvent*) { dragging_ = false; }

void VtkView::mouseDoubleClickEvent(QMouseEvent*) { fit(); }

void VtkView::wheelEvent(QWheelEvent* event) {
  const double steps = event->angleDelta().y() / 120.0;
  const double dpr = devicePixelRatioF();
  zoom_at(std::pow(1.15, steps), event->position().x() * dpr, event->position().y() * dpr);
  event->accept();
}

}  // namespace granbend::gui
