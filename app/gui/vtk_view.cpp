#include "vtk_view.hpp"

#include "app/cpu_time.hpp"

#include <QCoreApplication>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QTimer>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>

#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkOpenGLState.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

namespace granbend::gui {

namespace {

// GL enums used here; no GL header, because <GL/glew.h> (VTK) and Qt's qopengl.h do not mix.
constexpr unsigned kGlDrawFramebuffer = 0x8CA9;  // GL_DRAW_FRAMEBUFFER
constexpr unsigned kGlReadFramebuffer = 0x8CA8;  // GL_READ_FRAMEBUFFER
constexpr unsigned kGlLequal = 0x0203;           // GL_LEQUAL
constexpr int kGlColorBufferBit = 0x4000;        // GL_COLOR_BUFFER_BIT
constexpr int kGlNearest = 0x2600;               // GL_NEAREST

// VTK asks for its context to be current: trap 1 of the notes, make it current only when it is
// not, or Qt rebinds its framebuffer while VTK builds its own (a black view).
void make_current(vtkObject*, unsigned long, void* client, void*) {
  auto* view = static_cast<QOpenGLWindow*>(client);
  if (QOpenGLContext::currentContext() != view->context()) view->makeCurrent();
}

void is_current(vtkObject*, unsigned long, void* client, void* call) {
  auto* view = static_cast<QOpenGLWindow*>(client);
  *static_cast<bool*>(call) = QOpenGLContext::currentContext() == view->context();
}

}  // namespace

VtkView::VtkView() : QOpenGLWindow(QOpenGLWindow::NoPartialUpdate) {
  window_ = vtkGenericOpenGLRenderWindow::New();
  window_->SetOwnContext(false);
  window_->SetFrameBlitModeToNoBlit();  // paintGL blits into the window's back buffer itself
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
  hint_actor_ = vtkTextActor::New();
  hint_actor_->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  hint_actor_->SetPosition(0.5, 0.5);
  vtkTextProperty* tp = hint_actor_->GetTextProperty();
  tp->SetJustificationToCentered();
  tp->SetVerticalJustificationToCentered();
  tp->SetColor(0.25, 0.27, 0.32);
  tp->SetLineSpacing(1.3);
  hint_actor_->SetVisibility(false);
  scene_.renderer().AddActor2D(hint_actor_);
  setMinimumSize(QSize(200, 200));
  clock_.start();
  due_timer_ = new QTimer(this);
  due_timer_->setSingleShot(true);
  connect(due_timer_, &QTimer::timeout, this, [this] { update(); });
  connect(this, &QOpenGLWindow::frameSwapped, this, [this] {
    swapped_ns_ = clock_.nsecsElapsed();
    if (paint_end_ns_ >= 0) times_.swap_ms += static_cast<double>(swapped_ns_ - paint_end_ns_) * 1e-6;
    paint_end_ns_ = -1;
  });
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
  scene_.renderer().RemoveActor2D(hint_actor_);
  hint_actor_->Delete();
  window_->Delete();
}

void VtkView::set_hint(const QString& text) {
  hint_ = text;
  hint_actor_->SetInput(text.toUtf8().constData());
  update();
}

int VtkView::device_width() const { return std::max(1, static_cast<int>(std::lround(width() * devicePixelRatio()))); }
int VtkView::device_height() const {
  return std::max(1, static_cast<int>(std::lround(height() * devicePixelRatio())));
}

void VtkView::show_snapshot(std::shared_ptr<const render::Snapshot> snapshot) {
  if (!snapshot) return;
  pending_ = std::move(snapshot);
  if (!snapshot_) {  // the first one is shown at once
    scene_dirty_ = true;
    update();
  } else {
    schedule_update();
  }
}

int VtkView::update_interval_ms() const {
  return std::clamp(static_cast<int>(std::ceil(2.0 * update_cost_ms_)), kMinUpdateIntervalMs, 2000);
}

void VtkView::schedule_update() {
  if (!(pending_ || refresh_wanted_) || due_timer_->isActive()) return;
  const qint64 due_ns = updated_once_ ? last_update_ns_ + qint64{update_interval_ms()} * 1000000 : 0;
  const qint64 wait_ms = std::max<qint64>(0, (due_ns - clock_.nsecsElapsed() + 999999) / 1000000);
  due_timer_->start(static_cast<int>(wait_ms));
}

void VtkView::set_options(const render::SceneOptions& options) {
  const bool fit = options_.fit_camera;
  options_ = options;
  options_.fit_camera = fit && options.fit_camera;
  scene_dirty_ = true;
  update();
}

int VtkView::outline_pixels() const {
  return static_cast<int>(std::clamp(std::min(width(), height()) * zoom_, 64.0, 16384.0));
}

void VtkView::fit() {
  options_.fit_camera = true;
  zoom_ = 1.0;
  scene_dirty_ = true;
  update();
}

QImage VtkView::grab_frame() {
  grab_wanted_ = true;
  repaint();
  grab_wanted_ = false;
  return std::move(grabbed_);
}

void VtkView::repaint() {
  // QPaintDeviceWindow paints the dirty region when it handles an UpdateRequest; update()
  // marks it dirty and the event sent here paints at once (the posted one then finds nothing).
  update();
  QEvent request(QEvent::UpdateRequest);
  QCoreApplication::sendEvent(this, &request);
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
  if (swapped_ns_ >= 0) times_.between_ms += static_cast<double>(clock_.nsecsElapsed() - swapped_ns_) * 1e-6;
  swapped_ns_ = -1;
  const double cpu0 = thread_cpu_ms();
  const int w = device_width(), h = device_height();
  if (window_->GetSize()[0] != w || window_->GetSize()[1] != h) window_->SetSize(w, h);
  // A waiting snapshot (or a refresh after a zoom) goes into the scene when it is due, or with
  // an update that happens anyway.
  const bool due = !updated_once_ || clock_.nsecsElapsed() >= last_update_ns_ + qint64{update_interval_ms()} * 1000000;
  if (pending_ && (due || scene_dirty_ || !snapshot_)) {
    snapshot_ = std::move(pending_);
    scene_dirty_ = true;
  }
  if (refresh_wanted_ && due) scene_dirty_ = true;
  bool updated = false;
  if (scene_dirty_ && snapshot_) {
    refresh_wanted_ = false;
    last_update_ns_ = clock_.nsecsElapsed();
    updated_once_ = true;
    scene_.set_viewport_size(w, h);
    scene_.update(*snapshot_, options_);
    scene_dirty_ = false;
    updated = true;
  }
  hint_actor_->SetVisibility(!snapshot_ && !hint_.isEmpty());
  hint_actor_->GetTextProperty()->SetFontSize(std::clamp(h / 40, 12, 28));
  const qint64 t_update = timer.nsecsElapsed();
  const double cpu1 = thread_cpu_ms();
  vtkOpenGLState* state = window_->GetState();
  state->Reset();
  state->Push();
  state->vtkglDepthFunc(kGlLequal);  // Qt leaves GL_LESS; VTK expects GL_LEQUAL
  window_->SetReadyForRendering(true);
  window_->Render();
  window_->SetReadyForRendering(false);
  state->Pop();
  const qint64 t_render = timer.nsecsElapsed();
  const double cpu2 = thread_cpu_ms();
  // Rendering may have made another context current (progress widgets); blit with ours.
  makeCurrent();
  state->PushFramebufferBindings();
  state->vtkglBindFramebuffer(kGlDrawFramebuffer, defaultFramebufferObject());
  window_->BlitDisplayFramebuffer(0, 0, 0, w, h, 0, 0, w, h, kGlColorBufferBit, kGlNearest);
  state->PopFramebufferBindings();
  if (grab_wanted_) {  // the back buffer holds this frame until the swap
    state->PushFramebufferBindings();
    state->vtkglBindFramebuffer(kGlReadFramebuffer, defaultFramebufferObject());
    grabbed_ = grabFramebuffer();
    state->PopFramebufferBindings();
  }
  const qint64 t_blit = timer.nsecsElapsed();
  const double ms = static_cast<double>(t_blit) * 1e-6;
  mean_paint_ms_ = times_.frames == 0 ? ms : 0.9 * mean_paint_ms_ + 0.1 * ms;
  ++times_.frames;
  times_.paint_ms += ms;
  times_.blit_ms += static_cast<double>(t_blit - t_render) * 1e-6;
  const double update_ms = static_cast<double>(t_update) * 1e-6, render_ms = static_cast<double>(t_render - t_update) * 1e-6;
  if (updated) {
    ++times_.updates;
    times_.update_ms += update_ms;
    times_.render_updated_ms += render_ms;
    times_.update_cpu_ms += cpu1 - cpu0;
    times_.render_updated_cpu_ms += cpu2 - cpu1;
    // The update's cost: Scene::update plus what the render took beyond a plain render (VTK
    // uploads the changed buffers then). Before any plain render, the whole render counts.
    const double cost = update_ms + std::max(0.0, render_ms - std::max(0.0, render_ms_));
    update_cost_ms_ = update_cost_ms_ <= 0.0 ? cost : 0.7 * update_cost_ms_ + 0.3 * cost;
  } else {
    times_.render_ms += render_ms;
    times_.render_cpu_ms += cpu2 - cpu1;
    render_ms_ = render_ms_ < 0.0 ? render_ms : 0.8 * render_ms_ + 0.2 * render_ms;
  }
  paint_end_ns_ = clock_.nsecsElapsed();
  schedule_update();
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
  zoom_ *= factor;
  options_.fit_camera = false;
  // Render now with the camera moved; the force bands' pixel widths (thinnest, widest) follow at
  // the next due scene update, so that a zoom never waits for one.
  refresh_wanted_ = true;
  schedule_update();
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
  const double dpr = devicePixelRatio();
  pan_pixels((now.x() - last_mouse_.x()) * dpr, (now.y() - last_mouse_.y()) * dpr);
  last_mouse_ = now;
}

void VtkView::pan_pixels(double px, double py) {
  if (!snapshot_) return;
  vtkCamera* camera = scene_.renderer().GetActiveCamera();
  const double per_pixel = 2.0 * camera->GetParallelScale() / device_height();
  const double dx = -px * per_pixel, dy = py * per_pixel;
  const double* f = camera->GetFocalPoint();
  camera->SetFocalPoint(f[0] + dx, f[1] + dy, 0.0);
  const double* p = camera->GetPosition();
  camera->SetPosition(p[0] + dx, p[1] + dy, p[2]);
  options_.fit_camera = false;
  update();  // a pan changes no geometry: render only
}

void VtkView::mouseReleaseEvent(QMouseEvent*) { dragging_ = false; }

void VtkView::mouseDoubleClickEvent(QMouseEvent*) { fit(); }

void VtkView::wheelEvent(QWheelEvent* event) {
  const double steps = event->angleDelta().y() / 120.0;
  const double dpr = devicePixelRatio();
  zoom_at(std::pow(1.15, steps), event->position().x() * dpr, event->position().y() * dpr);
  event->accept();
}

}  // namespace granbend::gui
