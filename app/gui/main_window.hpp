#pragma once
// The workbench window: the VTK view and the live plots side by side, the preset editor in a
// dock, the run controls and overlay toggles in tool bars, progress and status at the bottom, a
// non-modal error banner above the view and a log dock. The engine runs in EngineWorker's thread;
// a 30 ms timer takes its snapshots, events and status (nothing here waits for the engine).
#include <QMainWindow>
#include <QPointer>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/preset.hpp"
#include "engine_worker.hpp"
#include "preview.hpp"

class QAction;
class QLabel;
class QMenu;
class QPlainTextEdit;
class QProgressBar;
class QTimer;
class QComboBox;
class QFrame;
class QToolButton;

namespace granbend::gui {

class VtkView;
class PlotsPanel;
class PresetForm;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  /// Opens a preset file into the editor (errors go to the banner; the editor keeps the text).
  bool open_preset(const QString& path);

  // The controls (also the actions' slots).
  void run();
  void pause();
  void step();
  void run_to_stage_end();
  void reset();
  void fit();

  bool export_png(const QString& path);
  bool export_results(const QString& directory);
  bool export_vtk(const QString& directory);

  VtkView* view() const { return view_; }
  /// The widget that holds the view in the window (a window container).
  QWidget* view_widget() const { return view_box_; }
  /// A picture of the whole window with the view's frame in its place (QWidget::grab alone
  /// leaves a window container's native window out).
  QImage grab_window();
  PlotsPanel* plots() const { return plots_; }
  PresetForm* preset_form() const { return form_; }
  EngineWorker& worker() { return worker_; }
  const nlohmann::json& results() const { return results_; }
  /// The banner's text ("" when hidden).
  QString banner_text() const;
  /// The overlay toggles by name (force_chains, rotation, orientation, increment_field,
  /// flexible_chain, periodic_cell, rve_through_centres, rve_encompassing, particles, text, keys).
  QAction* overlay_action(const QString& name) const;
  QComboBox* colour_by() const { return colour_by_; }
  /// The increment-field overlay's field: "probe increment" or "stability mode".
  QComboBox* increment_source() const { return increment_source_; }
  /// Takes the engine's output now (the timer does this every 30 ms).
  void poll();
  bool run_finished() const { return finished_; }
  /// The folder of the current (or last) run's files ("" before the first run).
  const QString& run_dir() const { return run_dir_; }
  /// Where the GUI keeps its runs: one folder per run, named by its start time and preset
  /// (docs/gui.md, "Where runs go").
  static QString runs_root();
  /// The view shows the preset's preview (before Run), not a run.
  bool showing_preview() const;
  /// A preview is being made.
  bool preview_busy() const { return preview_.busy(); }
  /// Previews handed to the view so far.
  int previews_shown() const { return previews_shown_; }
  /// Hides the docks and the plots (the view takes the window; --bench-view).
  void show_view_only();

 protected:
  void closeEvent(QCloseEvent* event) override;

 private:
  void build_actions();
  void build_menus();
  void build_docks();
  void update_options();
  void update_controls();
  void update_title();
  void request_preview();
  void show_banner(const QString& text);
  void log(const QString& line);
  void handle(const EngineEvent& e);
  bool start(bool paused);
  void add_recent(const QString& path);
  void fill_recent_menu();
  void fill_presets_menu();
  bool save_to(const QString& path);
  bool confirm_discard();

  EngineWorker worker_;
  PreviewMaker preview_;
  bool run_shown_ = false;  // the view shows a run (not the preview of the preset)
  int previews_shown_ = 0;
  VtkView* view_ = nullptr;   // owned by view_box_
  QWidget* view_box_ = nullptr;
  PlotsPanel* plots_ = nullptr;
  PresetForm* form_ = nullptr;
  QPlainTextEdit* log_ = nullptr;
  QFrame* banner_ = nullptr;
  QLabel* banner_label_ = nullptr;
  QLabel* status_label_ = nullptr;
  QLabel* eta_label_ = nullptr;
  QProgressBar* stage_bar_ = nullptr;
  QProgressBar* ensemble_bar_ = nullptr;
  QComboBox* colour_by_ = nullptr;
  QComboBox* increment_source_ = nullptr;
  QTimer* poll_timer_ = nullptr;
  QMenu* recent_menu_ = nullptr;
  QMenu* presets_menu_ = nullptr;
  std::map<QString, QAction*> actions_;   // controls by name
  std::map<QString, QAction*> overlays_;  // overlay toggles by name
  QString file_path_;                     // the preset file being edited ("" = untitled)
  QString run_dir_;
  std::optional<Preset> running_preset_;
  nlohmann::json results_;
  bool finished_ = false;
};

}  // namespace granbend::gui
