#include "main_window.hpp"

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QCloseEvent>
#include <QComboBox>
#include <QCoreApplication>
#include <QDateTime>
#include <QDir>
#include <QDockWidget>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QFrame>
#include <QHBoxLayout>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QPainter>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QRegularExpression>
#include <QSettings>
#include <QSplitter>
#include <QStandardPaths>
#include <QStatusBar>
#include <QStyle>
#include <QTimer>
#include <QToolBar>
#include <QToolButton>
#include <QVBoxLayout>
#include <filesystem>

#include "app/experiment.hpp"
#include "engine/text_file.hpp"
#include "plots_panel.hpp"
#include "preset_form.hpp"
#include "render/vtk_export.hpp"
#include "vtk_view.hpp"

namespace granbend::gui {

namespace {

constexpr int kMaxRecent = 8;

QString presets_dir() {
  // The source tree's presets/ (this build), else presets/ beside the working directory.
  const QString built_in = QStringLiteral(GRANBEND_PRESETS_DIR);
  if (QDir(built_in).exists()) return built_in;
  return QDir::current().absoluteFilePath("presets");
}

// The view's hint is a VTK text actor, which does not wrap: an error message of one long line
// ran off both sides of the view.
QString wrapped(const QString& text, int width = 64) {
  QStringList out;
  for (const QString& paragraph : text.split('\n')) {
    QString line;
    for (const QString& word : paragraph.split(' ', Qt::SkipEmptyParts)) {
      if (!line.isEmpty() && line.size() + 1 + word.size() > width) {
        out << line;
        line.clear();
      }
      line += (line.isEmpty() ? "" : " ") + word;
    }
    out << line;
  }
  return out.join('\n');
}

QString format_duration(double seconds) {
  if (!(seconds >= 0.0) || seconds > 1e7) return "?";
  const int s = static_cast<int>(seconds + 0.5);
  if (s < 60) return QString("%1 s").arg(s);
  if (s < 3600) return QString("%1 min %2 s").arg(s / 60).arg(s % 60, 2, 10, QChar('0'));
  return QString("%1 h %2 min").arg(s / 3600).arg((s / 60) % 60, 2, 10, QChar('0'));
}

}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setWindowTitle("granbend");
  // Centre: the error banner over the view and the plots.
  auto* centre = new QWidget;
  auto* box = new QVBoxLayout(centre);
  box->setContentsMargins(0, 0, 0, 0);
  box->setSpacing(0);
  banner_ = new QFrame;
  banner_->setStyleSheet("QFrame { background: #fde2e1; border-bottom: 1px solid #d62728; }");
  auto* banner_box = new QHBoxLayout(banner_);
  banner_box->setContentsMargins(8, 4, 4, 4);
  banner_label_ = new QLabel;
  banner_label_->setWordWrap(true);
  banner_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  banner_label_->setStyleSheet("color: #7a0000;");
  auto* close = new QToolButton;
  close->setText("✕");
  close->setToolTip("Dismiss (the message stays in the log)");
  connect(close, &QToolButton::clicked, banner_, &QWidget::hide);
  banner_box->addWidget(banner_label_, 1);
  banner_box->addWidget(close);
  banner_->hide();
  box->addWidget(banner_);
  auto* split = new QSplitter(Qt::Horizontal);
  view_ = new VtkView;
  view_box_ = QWidget::createWindowContainer(view_);
  view_box_->setMinimumSize(200, 200);
  view_box_->setFocusPolicy(Qt::StrongFocus);
  plots_ = new PlotsPanel;
  split->addWidget(view_box_);
  split->addWidget(plots_);
  split->setStretchFactor(0, 1);
  split->setStretchFactor(1, 1);
  box->addWidget(split, 1);
  setCentralWidget(centre);

  build_docks();
  build_actions();
  build_menus();

  // Status bar: the status line, the stage's and the ensemble's progress, the time left.
  status_label_ = new QLabel("idle");
  status_label_->setMinimumWidth(420);
  stage_bar_ = new QProgressBar;
  stage_bar_->setFormat("stage %p%");
  stage_bar_->setMinimumWidth(150);  // room for its text ("ensemble 1/8 12%" was cut)
  stage_bar_->setMaximumWidth(200);
  ensemble_bar_ = new QProgressBar;
  ensemble_bar_->setFormat("ensemble %p%");
  ensemble_bar_->setMinimumWidth(170);
  ensemble_bar_->setMaximumWidth(220);
  eta_label_ = new QLabel;
  statusBar()->addWidget(status_label_, 1);
  statusBar()->addPermanentWidget(stage_bar_);
  statusBar()->addPermanentWidget(ensemble_bar_);
  statusBar()->addPermanentWidget(eta_label_);

  poll_timer_ = new QTimer(this);
  poll_timer_->setInterval(30);  // at most ~33 snapshots a second reach the view
  connect(poll_timer_, &QTimer::timeout, this, &MainWindow::poll);
  poll_timer_->start();
  update_options();
  update_controls();
  update_title();
  view_->set_hint("Open a preset (File > Presets, or Open: Ctrl+O)\nto see its packing here; Run (F5) then runs it.");
}

MainWindow::~MainWindow() { worker_.reset(); }

void MainWindow::build_docks() {
  form_ = new PresetForm;
  auto* preset_dock = new QDockWidget("Preset", this);
  preset_dock->setObjectName("preset_dock");
  preset_dock->setWidget(form_);
  addDockWidget(Qt::LeftDockWidgetArea, preset_dock);
  resizeDocks({preset_dock}, {preset_dock->minimumSizeHint().width()}, Qt::Horizontal);
  connect(form_, &PresetForm::validated, this, [this](bool ok, const QString& message) {
    if (ok) {
      if (banner_label_->property("kind").toString() == "preset") banner_->hide();
      request_preview();
    } else {
      show_banner(message);
      banner_label_->setProperty("kind", "preset");
      if (!run_shown_) view_->set_hint("The preset has an error (see the red banner above):\nfix it to see its packing here.");
    }
  });
  connect(form_, &PresetForm::modified_changed, this, [this](bool) { update_title(); });

  log_ = new QPlainTextEdit;
  log_->setReadOnly(true);
  log_->setMaximumBlockCount(5000);
  auto* log_dock = new QDockWidget("Log", this);
  log_dock->setObjectName("log_dock");
  log_dock->setWidget(log_);
  addDockWidget(Qt::BottomDockWidgetArea, log_dock);
  resizeDocks({log_dock}, {110}, Qt::Vertical);
}

void MainWindow::build_actions() {
  auto add = [this](const QString& name, const QString& text, QStyle::StandardPixmap icon, const QKeySequence& key,
                    const QString& tip, auto slot) {
    auto* a = new QAction(style()->standardIcon(icon), text, this);
    a->setShortcut(key);
    a->setToolTip(tip + (key.isEmpty() ? QString() : " (" + key.toString() + ")"));
    connect(a, &QAction::triggered, this, slot);
    actions_[name] = a;
    return a;
  };
  add("new", "&New", QStyle::SP_FileIcon, QKeySequence::New, "New preset (all defaults)", [this] {
    if (!confirm_discard()) return;
    file_path_.clear();
    if (!worker_.active()) run_shown_ = false;
    form_->set_text("{\n  \"name\": \"untitled\"\n}\n", "untitled.json");
    update_title();
  });
  add("open", "&Open…", QStyle::SP_DialogOpenButton, QKeySequence::Open, "Open a preset", [this] {
    if (!confirm_discard()) return;
    const QString p = QFileDialog::getOpenFileName(this, "Open preset", presets_dir(), "Presets (*.json)");
    if (!p.isEmpty()) open_preset(p);
  });
  add("save", "&Save", QStyle::SP_DialogSaveButton, QKeySequence::Save, "Save the preset", [this] {
    if (file_path_.isEmpty()) {
      const QString p = QFileDialog::getSaveFileName(this, "Save preset", presets_dir(), "Presets (*.json)");
      if (!p.isEmpty()) save_to(p);
    } else {
      save_to(file_path_);
    }
  });
  add("save_as", "Save &as…", QStyle::SP_DialogSaveButton, QKeySequence::SaveAs, "Save the preset as", [this] {
    const QString p = QFileDialog::getSaveFileName(this, "Save preset as", file_path_.isEmpty() ? presets_dir() : file_path_,
                                                   "Presets (*.json)");
    if (!p.isEmpty()) save_to(p);
  });
  add("validate", "&Validate", QStyle::SP_DialogApplyButton, QKeySequence(Qt::CTRL | Qt::Key_T),
      "Check the preset (errors are marked at their field)", [this] {
        if (form_->validate()) log("preset is valid");
      });
  add("run", "&Run", QStyle::SP_MediaPlay, QKeySequence(Qt::Key_F5), "Run or continue", &MainWindow::run);
  add("pause", "&Pause", QStyle::SP_MediaPause, QKeySequence(Qt::Key_F6), "Pause at the next check", &MainWindow::pause);
  add("step", "S&tep", QStyle::SP_MediaSeekForward, QKeySequence(Qt::Key_F7),
      "Single step: run to the next check (a relaxation check or a curve record), then pause", &MainWindow::step);
  add("stage", "To stage &end", QStyle::SP_MediaSkipForward, QKeySequence(Qt::Key_F8),
      "Run to the end of the current stage, then pause", &MainWindow::run_to_stage_end);
  add("reset", "R&eset", QStyle::SP_MediaStop, QKeySequence(Qt::Key_F9), "Abandon the run", &MainWindow::reset);
  add("fit", "&Fit", QStyle::SP_TitleBarMaxButton, QKeySequence(Qt::Key_F), "Fit the assembly in the view (also: double-click)",
      &MainWindow::fit);
  add("zoom_in", "Zoom &in", QStyle::SP_ArrowUp, QKeySequence::ZoomIn, "Zoom in (also: mouse wheel)",
      [this] { view_->zoom(1.25); });
  add("zoom_out", "Zoom &out", QStyle::SP_ArrowDown, QKeySequence::ZoomOut, "Zoom out (also: mouse wheel)",
      [this] { view_->zoom(0.8); });
  add("export_png", "Frame as &PNG…", QStyle::SP_DesktopIcon, QKeySequence(Qt::CTRL | Qt::Key_P),
      "Save the view's current frame as PNG", [this] {
        const QString p = QFileDialog::getSaveFileName(this, "Save frame", "frame.png", "PNG (*.png)");
        if (!p.isEmpty()) export_png(p);
      });
  add("export_results", "&Results (JSON, CSV)…", QStyle::SP_DriveFDIcon, QKeySequence(),
      "Write results.json and the Table 1/3 CSV files of the run so far into a folder", [this] {
        const QString d = QFileDialog::getExistingDirectory(this, "Results folder");
        if (!d.isEmpty()) export_results(d);
      });
  add("export_vtk", "State as &VTK…", QStyle::SP_DriveNetIcon, QKeySequence(),
      "Write the shown state as VTK XML (.vtp particles, contacts, boundaries + .pvd) for ParaView", [this] {
        const QString d = QFileDialog::getExistingDirectory(this, "VTK folder");
        if (!d.isEmpty()) export_vtk(d);
      });
  add("quit", "&Quit", QStyle::SP_DialogCloseButton, QKeySequence::Quit, "Quit", [this] { close(); });

  auto* file_bar = addToolBar("File");
  file_bar->setObjectName("file_bar");
  for (const char* n : {"open", "save", "validate"}) file_bar->addAction(actions_[n]);
  auto* run_bar = addToolBar("Run");
  run_bar->setObjectName("run_bar");
  run_bar->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
  for (const char* n : {"run", "pause", "step", "stage", "reset"}) run_bar->addAction(actions_[n]);
  auto* view_bar = addToolBar("View");
  view_bar->setObjectName("view_bar");
  for (const char* n : {"fit", "zoom_in", "zoom_out", "export_png"}) view_bar->addAction(actions_[n]);

  // Overlays: one toggle per scene layer.
  addToolBarBreak();
  auto* overlay_bar = addToolBar("Overlays");
  overlay_bar->setObjectName("overlay_bar");
  overlay_bar->addWidget(new QLabel(" colour by "));
  colour_by_ = new QComboBox;
  colour_by_->addItems({"role", "shape", "size", "rotation", "displacement", "coordination", "friction"});
  colour_by_->setToolTip("What the particles' fill shows (rotation and displacement: since the probe began)");
  connect(colour_by_, &QComboBox::currentIndexChanged, this, [this] { update_options(); });
  overlay_bar->addWidget(colour_by_);
  const struct {
    const char* name;
    const char* text;
    bool on;
    const char* tip;
  } toggles[] = {
      {"particles", "particles", true, "Particle outlines, filled"},
      {"force_chains", "force chains", true, "One band per contact, width and colour by normal force"},
      {"rotation", "rotations", true, "Particle cores coloured by rotation since the probe began"},
      {"orientation", "orientation", false, "Marks along each particle's body x axis"},
      {"increment_field", "increment field", false,
       "During a probe: an arrow per particle along its displacement since the probe began (the largest one mean "
       "particle size long, scale in the key), over a disk coloured by its rotation"},
      {"flexible_chain", "flexible chain", true, "The flexible boundary's membrane and side chain"},
      {"rve_through_centres", "RVE through centres", true, "RVE boundary through the peripheral centres (Fig. 4d)"},
      {"rve_encompassing", "RVE encompassing", true, "RVE boundary through its contacts with outside particles (dashed)"},
      {"periodic_cell", "periodic cell", true, "The periodic cell of the packing and biaxial stages"},
      {"text", "text", true, "Preset, stage, strain and step over the frame"},
      {"keys", "keys", true, "Legends and colour bars"},
  };
  for (const auto& t : toggles) {
    auto* a = new QAction(t.text, this);
    a->setCheckable(true);
    a->setChecked(t.on);
    a->setToolTip(t.tip);
    connect(a, &QAction::toggled, this, [this] { update_options(); });
    overlay_bar->addAction(a);
    overlays_[t.name] = a;
  }
  overlay_bar->addWidget(new QLabel(" field "));
  increment_source_ = new QComboBox;
  increment_source_->addItems({"probe increment", "stability mode"});
  increment_source_->setToolTip(
      "What the increment field shows: the probe's increment since it began, or the smallest eigenmode of the "
      "symmetric tangent stiffness of the state (flexible boundaries; Kuhn and Chang's stability measure, its "
      "eigenvalue in the key; recomputed at most once a second while running)");
  connect(increment_source_, &QComboBox::currentIndexChanged, this, [this] { update_options(); });
  overlay_bar->addWidget(increment_source_);
}

void MainWindow::build_menus() {
  QMenu* file = menuBar()->addMenu("&File");
  file->addAction(actions_["new"]);
  file->addAction(actions_["open"]);
  recent_menu_ = file->addMenu("Open &recent");
  presets_menu_ = file->addMenu("&Presets");
  file->addAction(actions_["save"]);
  file->addAction(actions_["save_as"]);
  file->addAction(actions_["validate"]);
  file->addSeparator();
  QMenu* exp = file->addMenu("&Export");
  for (const char* n : {"export_png", "export_results", "export_vtk"}) exp->addAction(actions_[n]);
  file->addSeparator();
  file->addAction(actions_["quit"]);
  QMenu* run = menuBar()->addMenu("&Run");
  for (const char* n : {"run", "pause", "step", "stage", "reset"}) run->addAction(actions_[n]);
  QMenu* view = menuBar()->addMenu("&View");
  for (const char* n : {"fit", "zoom_in", "zoom_out"}) view->addAction(actions_[n]);
  view->addSeparator();
  for (auto& [name, a] : overlays_) view->addAction(a);
  view->addSeparator();
  for (QDockWidget* d : findChildren<QDockWidget*>()) view->addAction(d->toggleViewAction());
  fill_recent_menu();
  fill_presets_menu();
}

void MainWindow::fill_presets_menu() {
  presets_menu_->clear();
  const QDir dir(presets_dir());
  for (const QString& sub : {QString(), QString("paper")}) {
    const QDir d(dir.filePath(sub));
    const QStringList files = d.entryList({"*.json"}, QDir::Files, QDir::Name);
    if (files.isEmpty()) continue;
    if (!sub.isEmpty()) presets_menu_->addSection(sub);
    for (const QString& f : files) {
      if (f == "schema.json") continue;
      const QString path = d.filePath(f);
      presets_menu_->addAction((sub.isEmpty() ? "" : sub + "/") + f, this, [this, path] {
        if (confirm_discard()) open_preset(path);
      });
    }
  }
  if (presets_menu_->isEmpty()) presets_menu_->addAction("(no presets/ folder found)")->setEnabled(false);
}

void MainWindow::fill_recent_menu() {
  recent_menu_->clear();
  const QStringList recent = QSettings("granbend", "granbend-gui").value("recent").toStringList();
  for (const QString& p : recent)
    recent_menu_->addAction(p, this, [this, p] {
      if (confirm_discard()) open_preset(p);
    });
  if (recent.isEmpty()) recent_menu_->addAction("(none yet)")->setEnabled(false);
}

void MainWindow::add_recent(const QString& path) {
  QSettings settings("granbend", "granbend-gui");
  QStringList recent = settings.value("recent").toStringList();
  const QString abs = QFileInfo(path).absoluteFilePath();
  recent.removeAll(abs);
  recent.prepend(abs);
  while (recent.size() > kMaxRecent) recent.removeLast();
  settings.setValue("recent", recent);
  fill_recent_menu();
}

void MainWindow::request_preview() {
  if (run_shown_ || worker_.active()) return;
  Preset preset;
  try {
    preset = parse_preset(form_->text().toStdString(), form_->source().toStdString());
  } catch (const std::exception&) {
    return;  // the form shows why
  }
  plots_->reset(std::string(to_string(preset.packing.shape.kind)), preset.packing.count, preset.biaxial.save_strains);
  const QString what = preset.import_csv.empty()
                           ? QString("%1 %2 particles").arg(preset.packing.count).arg(QString::fromStdString(std::string(to_string(preset.packing.shape.kind))))
                           : QString("the assembly of %1").arg(QFileInfo(QString::fromStdString(preset.import_csv)).fileName());
  view_->set_hint(QString("%1: %2, %3 member(s)\n\nRun (F5) packs %4 and runs the preset's stages;\n"
                          "Step (F7) stops at the first state.\n\nMaking the preview of the packing...")
                      .arg(QString::fromStdString(preset.name), what)
                      .arg(preset.seeds.size())
                      .arg(preset.import_csv.empty() ? "them" : "it"));
  preview_.request(preset, view_->outline_pixels());
}

bool MainWindow::showing_preview() const { return !run_shown_ && view_->snapshot() != nullptr; }

QString MainWindow::runs_root() {
  return QDir(QStandardPaths::writableLocation(QStandardPaths::AppDataLocation)).filePath("runs");
}

bool MainWindow::open_preset(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) {
    show_banner(path + ": cannot be read (" + f.errorString() + ")");
    return false;
  }
  if (!worker_.active()) run_shown_ = false;  // the view turns to the new preset's preview
  file_path_ = path;
  form_->set_text(QString::fromUtf8(f.readAll()), path);
  add_recent(path);
  log("opened " + path);
  update_title();
  return true;
}

bool MainWindow::save_to(const QString& path) {
  try {
    write_file_atomically(path.toStdString(), form_->text().toStdString());
  } catch (const std::exception& e) {
    show_banner(path + ": cannot be written (" + QString::fromUtf8(e.what()) + ")");
    return false;
  }
  file_path_ = path;
  form_->set_source(path);
  form_->set_modified(false);
  add_recent(path);
  log("saved " + path);
  form_->validate();
  update_title();
  return true;
}

bool MainWindow::confirm_discard() {
  if (!form_->modified()) return true;
  const auto answer = QMessageBox::question(this, "Unsaved preset",
                                            "The preset has unsaved edits. Discard them?",
                                            QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Cancel);
  return answer == QMessageBox::Discard;
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (!confirm_discard()) {
    event->ignore();
    return;
  }
  worker_.reset();
  event->accept();
}

void MainWindow::update_title() {
  const QString name = file_path_.isEmpty() ? "untitled" : QFileInfo(file_path_).fileName();
  setWindowTitle(QString("%1%2 — granbend").arg(name, form_ && form_->modified() ? " *" : ""));
}

void MainWindow::update_options() {
  render::SceneOptions o = view_->options();
  auto on = [this](const char* n) { return overlays_.count(n) ? overlays_[n]->isChecked() : true; };
  o.particles = on("particles");
  o.force_chains = on("force_chains");
  o.rotation = on("rotation");
  o.orientation = on("orientation");
  o.increment_field = on("increment_field");
  worker_.set_increment_field(o.increment_field, increment_source_ != nullptr && increment_source_->currentIndex() == 1
                                                     ? EngineWorker::IncrementSource::StabilityMode
                                                     : EngineWorker::IncrementSource::Probe);
  o.flexible_chain = on("flexible_chain");
  o.rve_through_centres = on("rve_through_centres");
  o.rve_encompassing = on("rve_encompassing");
  o.periodic_cell = on("periodic_cell");
  o.text = on("text");
  o.keys = on("keys");
  using C = render::ParticleColouring;
  static const C by[] = {C::Role, C::Shape, C::Size, C::Rotation, C::Displacement, C::Coordination, C::MobilisedFriction};
  if (colour_by_) o.colour_by = by[std::clamp(colour_by_->currentIndex(), 0, 6)];
  view_->set_options(o);
}

QAction* MainWindow::overlay_action(const QString& name) const {
  const auto it = overlays_.find(name);
  return it == overlays_.end() ? nullptr : it->second;
}

void MainWindow::show_banner(const QString& text) {
  banner_label_->setText(text);
  banner_label_->setProperty("kind", "");
  banner_->setVisible(!text.isEmpty());
  if (!text.isEmpty()) log("error: " + text);
}

QString MainWindow::banner_text() const { return banner_->isVisible() ? banner_label_->text() : QString(); }

void MainWindow::log(const QString& line) {
  log_->appendPlainText(QDateTime::currentDateTime().toString("hh:mm:ss ") + line);
}

bool MainWindow::start(bool paused) {
  const bool was_shown = run_shown_;
  run_shown_ = true;  // no preview request from this validation
  std::optional<Preset> preset = form_->validate();
  if (!preset) {
    run_shown_ = was_shown;
    return false;  // the banner and the field say why
  }
  preview_.cancel();
  // A folder of the user's that outlives the session (the temp folder did not, and nothing
  // removed it): runs/<start time>_<preset>, a second counter when two start in one second.
  QString name = QDateTime::currentDateTime().toString("yyyy-MM-dd_hh-mm-ss") + "_" +
                 QString::fromStdString(preset->name).replace(QRegularExpression("[^A-Za-z0-9._-]"), "_");
  for (int k = 2; QDir(runs_root()).exists(name); ++k) name = name.section("~", 0, 0) + QString("~%1").arg(k);
  run_dir_ = QDir(runs_root()).filePath(name);
  try {
    std::filesystem::create_directories(run_dir_.toStdString());
  } catch (const std::exception& e) {
    show_banner("cannot create the run folder " + run_dir_ + ": " + e.what());
    return false;
  }
  plots_->reset(std::string(to_string(preset->packing.shape.kind)), preset->packing.count, preset->biaxial.save_strains);
  results_ = nlohmann::json();
  finished_ = false;
  running_preset_ = preset;
  view_->fit();
  worker_.set_view_pixels(view_->outline_pixels());
  worker_.start(*preset, run_dir_.toStdString(), paused);
  log(QString("run of '%1': %2 member(s), files in %3")
          .arg(QString::fromStdString(preset->name))
          .arg(preset->seeds.size())
          .arg(run_dir_));
  update_controls();
  return true;
}

void MainWindow::run() {
  if (worker_.active())
    worker_.resume();
  else
    start(false);
  update_controls();
}

void MainWindow::pause() {
  worker_.pause();
  update_controls();
}

void MainWindow::step() {
  if (!worker_.active()) {
    start(true);  // stops at the first check
  } else {
    worker_.step_once();
  }
  update_controls();
}

void MainWindow::run_to_stage_end() {
  if (!worker_.active() && !start(false)) return;
  worker_.run_to_stage_end();
  update_controls();
}

void MainWindow::reset() {
  worker_.reset();
  poll();
  log("run reset");
  update_controls();
}

void MainWindow::fit() { view_->fit(); }

void MainWindow::show_view_only() {
  for (QDockWidget* d : findChildren<QDockWidget*>()) d->hide();
  plots_->hide();
}

void MainWindow::update_controls() {
  const EngineStatus s = worker_.status();
  actions_["pause"]->setEnabled(s.active && !s.paused);
  actions_["reset"]->setEnabled(s.active);
  actions_["run"]->setText(s.active ? "&Continue" : "&Run");
}

void MainWindow::handle(const EngineEvent& e) {
  using K = EngineEvent::Kind;
  switch (e.kind) {
    case K::MemberBegin:
      plots_->member_begins(e.seed);
      log(QString("seed %1: member begins").arg(e.seed));
      break;
    case K::Stage:
      log(QString("seed %1: stage %2 of %3: %4%5")
              .arg(e.seed)
              .arg(e.stage.index + 1)
              .arg(e.stage.count)
              .arg(QString::fromStdString(e.stage.name))
              .arg(e.stage.strain >= 0 ? QString(" at %1 %").arg(100.0 * e.stage.strain) : QString()));
      break;
    case K::Curve: plots_->add_curve_point(e.curve); break;
    case K::Residual: plots_->add_residual(e.residual); break;
    case K::Probe: plots_->add_probe(e.probe); break;
    case K::MemberDone:
      results_ = e.results;
      plots_->set_results(e.results);
      log(QString("seed %1: member done (%2 s)").arg(e.seed).arg(e.member.value("wall_seconds", 0.0), 0, 'f', 1));
      break;
    case K::MemberFailed:
      results_ = e.results;
      plots_->set_results(e.results);
      if (e.blowup)
        show_banner(QString("seed %1: numerical blow-up at step %2, particle %3: %4 (the ensemble goes on; the "
                            "member's record says so)")
                        .arg(e.seed)
                        .arg(e.step)
                        .arg(e.particle)
                        .arg(QString::fromStdString(e.message)));
      else
        show_banner(QString("seed %1: error: %2").arg(e.seed).arg(QString::fromStdString(e.message)));
      break;
    case K::Message: log(QString::fromStdString(e.message)); break;
    case K::Finished:
      results_ = e.results;
      plots_->set_results(e.results);
      finished_ = true;
      log(QString("run finished: %1 member(s), %2 failed")
              .arg(e.results.value("members_finished", 0))
              .arg(e.results.value("members_failed", 0)));
      break;
    case K::Cancelled: log("run abandoned (reset)"); break;
    case K::Error: show_banner(QString::fromStdString(e.message)); break;
  }
}

void MainWindow::poll() {
  if (auto p = preview_.take(); p && !run_shown_) {
    if (p->snapshot) {
      view_->fit();
      view_->show_snapshot(p->snapshot);
      ++previews_shown_;
    } else
      view_->set_hint("No preview:\n" + wrapped(QString::fromStdString(p->error)) +
                      (p->error.rfind("more than ", 0) == 0 ? QString() : QString("\n\nRun (F5) would stop with this error.")));
  }
  worker_.set_view_pixels(view_->outline_pixels());
  // The engine makes snapshots no faster than the view takes them into its scene.
  worker_.set_snapshot_interval(std::chrono::milliseconds(view_->update_interval_ms()));
  if (!view_->snapshot_waiting() || worker_.status().paused) {
    if (auto snap = worker_.take_snapshot()) view_->show_snapshot(std::move(snap));
  }
  for (const EngineEvent& e : worker_.take_events()) handle(e);
  const EngineStatus s = worker_.status();
  if (s.active || s.finished) {
    QString line = QString("seed %1 (%2/%3)  %4  step %5")
                       .arg(s.seed)
                       .arg(s.member_index)
                       .arg(s.member_count)
                       .arg(QString::fromStdString(s.stage.name.empty() ? "starting" : s.stage.name))
                       .arg(s.step);
    if (s.strain >= 0) line += QString("  strain %1 %").arg(100.0 * s.strain, 0, 'f', 3);
    if (s.residual >= 0) line += QString("  residual %1").arg(s.residual, 0, 'e', 2);
    if (s.paused) line += "  — paused";
    if (s.finished) line = "finished — " + line;
    status_label_->setText(line);
    if (s.stage_progress < 0 && s.active && !s.paused) {
      stage_bar_->setRange(0, 0);  // busy: no measure of progress in this stage
    } else {
      stage_bar_->setRange(0, 1000);
      stage_bar_->setValue(static_cast<int>(1000 * std::clamp(s.finished ? 1.0 : s.stage_progress, 0.0, 1.0)));
    }
    const double f = s.ensemble_fraction();
    ensemble_bar_->setRange(0, 1000);
    ensemble_bar_->setValue(static_cast<int>(1000 * f));
    ensemble_bar_->setFormat(QString("ensemble %1/%2 %p%").arg(std::max(0, s.member_index - (s.finished ? 0 : 1))).arg(s.member_count));
    // Time left from the rate so far (stages weigh equally; a rough figure early on).
    eta_label_->setText(s.finished ? QString("done in %1").arg(format_duration(s.elapsed_seconds))
                        : f > 0.01 ? QString("%1 left").arg(format_duration(s.elapsed_seconds * (1.0 - f) / f))
                                   : QString("time left: ?"));
  }
  update_controls();
}

QImage MainWindow::grab_window() {
  QImage image = grab().toImage();
  if (image.isNull() || !view_box_->isVisible()) return image;
  const QImage frame = view_->grab_frame();
  if (frame.isNull()) return image;
  QPainter painter(&image);
  painter.drawImage(QRect(view_box_->mapTo(this, QPoint(0, 0)), view_box_->size()), frame);
  return image;
}

bool MainWindow::export_png(const QString& path) {
  const QImage image = view_->grab_frame();
  if (image.isNull() || !image.save(path, "PNG")) {
    show_banner(path + ": the frame could not be written");
    return false;
  }
  log("frame written to " + path);
  return true;
}

bool MainWindow::export_results(const QString& directory) {
  if (results_.is_null() || !running_preset_) {
    show_banner("no results yet: run the preset until at least one member has finished");
    return false;
  }
  const std::filesystem::path dir = directory.toStdString();
  try {
    std::filesystem::create_directories(dir);
    write_file_atomically((dir / "results.json").string(), results_.dump(2) + "\n");
    write_file_atomically((dir / "table_K_eps.csv").string(), table_keps_csv(results_));
    write_file_atomically((dir / "table_K_psi.csv").string(), table_kpsi_csv(results_));
  } catch (const std::exception& e) {
    show_banner(directory + ": results could not be written (" + QString::fromUtf8(e.what()) + ")");
    return false;
  }
  log("results written to " + directory + " (results.json, table_K_eps.csv, table_K_psi.csv; curves and states in " +
      run_dir_ + ")");
  return true;
}

bool MainWindow::export_vtk(const QString& directory) {
  const auto snap = view_->snapshot();
  if (!snap) {
    show_banner("nothing to export yet: run or step the preset first");
    return false;
  }
  try {
    render::VtkSeries series(directory.toStdString(), "state");
    series.add(*snap, snap->time);
  } catch (const std::exception& e) {
    show_banner(directory + ": VTK files could not be written (" + QString::fromUtf8(e.what()) + ")");
    return false;
  }
  log("VTK files (state_*.vtp, state_*.pvd) written to " + directory);
  return true;
}

}  // namespace granbend::gui
