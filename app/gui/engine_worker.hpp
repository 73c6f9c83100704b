#pragma once
// The engine thread of the workbench: runs the preset's ensemble members one after another
// through run_member (app/experiment.hpp) with live hooks, and hands the GUI
//   - immutable render::Snapshot objects (made on the engine thread, at most one every
//     `snapshot_interval` and only when the GUI has taken the previous one),
//   - events (stage starts, curve points, residuals, finished probes and members, errors),
//   - a status (stage, step, strain, residual, progress),
// all behind one mutex; the GUI polls them from a timer, so nothing here blocks the GUI and no
// engine data is shared. Pause, single-step (to the next observer point: one check of a
// relaxation, one curve record of the biaxial stage), run to the end of the current stage and
// reset are requests that the engine thread honours at its next observer point; reset unwinds
// the member by an exception.
#include <chrono>
#include <condition_variable>
#include <ctime>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "app/experiment.hpp"
#include "app/preset.hpp"
#include "render/snapshot.hpp"

namespace granbend::gui {

struct EngineEvent {
  enum class Kind {
    MemberBegin,  // seed
    Stage,        // stage
    Curve,        // curve
    Residual,     // residual
    Probe,        // probe
    MemberDone,   // seed, member (its record), results (the ensemble so far, results.json layout)
    MemberFailed, // seed, message, member (record with "error"); blow-ups: step, particle
    Message,      // message (the progress lines of the headless run)
    Finished,     // results (all members)
    Cancelled,    // reset
    Error,        // message (bad input: the run stops)
  };
  Kind kind = Kind::Message;
  std::uint64_t seed = 0;
  LiveStage stage;
  LiveCurvePoint curve;
  LiveResidual residual;
  LiveProbe probe;
  nlohmann::json member, results;
  std::string message;
  bool blowup = false;
  std::uint64_t step = 0;
  std::int64_t particle = -1;
};

struct EngineStatus {
  bool active = false;  // a run exists (running or paused)
  bool paused = false;  // the engine thread is waiting at an observer point
  bool finished = false;
  std::uint64_t seed = 0;
  int member_index = 0, member_count = 0;  // members begun so far (1-based while running), of
  LiveStage stage;
  double stage_progress = -1;  // [0, 1], < 0 unknown
  std::uint64_t step = 0;      // World::step_count
  std::uint64_t member_steps = 0;
  double strain = -1;          // biaxial: current eps_11; probes: the saved state's strain
  double residual = -1;        // last force ratio
  double elapsed_seconds = 0;  // while not paused
  /// Fraction of the ensemble done, from the stages done (each member's stages weigh equally).
  double ensemble_fraction() const;
};

class EngineWorker {
 public:
  EngineWorker();
  ~EngineWorker();
  EngineWorker(const EngineWorker&) = delete;
  EngineWorker& operator=(const EngineWorker&) = delete;

  /// Starts a run of `preset` (any previous run is reset first); member files go to out_dir.
  void start(const Preset& preset, const std::string& out_dir, bool paused = false);
  void pause();
  void resume();
  /// Runs to the next observer point, then pauses.
  void step_once();
  /// Runs until the next stage begins, then pauses on its first state.
  void run_to_stage_end();
  /// Abandons the run (the engine thread unwinds at its next observer point) and joins it.
  void reset();

  bool active() const;
  EngineStatus status() const;
  std::vector<EngineEvent> take_events();
  /// The newest snapshot not yet taken, or null.
  std::shared_ptr<const render::Snapshot> take_snapshot();
  /// The view's smaller side in pixels (outline sampling of the snapshots).
  void set_view_pixels(int pixels);
  /// The incremental field the snapshots carry for the view's increment-field overlay: during a
  /// probe its increment since the probe began (always, it costs a copy), or, while the overlay
  /// is `shown`, the smallest stability mode of the state (flexible boundaries only; one sparse
  /// factorisation and an inverse iteration on the engine thread, so at most once per
  /// kModeInterval while running, and for the very state when paused). A change while paused
  /// publishes the paused state again with the new field.
  enum class IncrementSource { Probe, StabilityMode };
  static constexpr std::chrono::milliseconds kModeInterval{1000};
  void set_increment_field(bool shown, IncrementSource source);
  /// The shortest time between two snapshots (the view asks for fewer when its updates are slow).
  void set_snapshot_interval(std::chrono::milliseconds interval);
  /// Snapshots made so far and the engine thread's time in make_snapshot (milliseconds).
  struct SnapshotTimes {
    int made = 0;
    double ms = 0.0;
  };
  SnapshotTimes snapshot_times() const;
  /// Stability modes computed so far and the engine thread's time in them (milliseconds).
  SnapshotTimes mode_times() const;
  /// The engine thread's scheduling niceness (0-19, applied when a run starts). Above the GUI's
  /// 0 by default: on a machine with few cores the engine thread would otherwise hold a core
  /// that the view's rasteriser (llvmpipe's threads) and the GUI thread need for a fluid frame
  /// rate; niced, it still steps on all the CPU time the view leaves (docs/gui.md, "Frame rate").
  static constexpr int kDefaultEngineNice = 10;
  void set_engine_nice(int nice);
  /// The niceness the engine thread has (read back after setting it; the requested one before
  /// the first run).
  int engine_nice() const;
  /// CPU time the engine thread has used in the current (or last) run, seconds.
  double engine_cpu_seconds() const;

 private:
  struct Cancelled {};
  void thread_main(Preset preset, std::string out_dir);
  void on_check(const LiveCheck& c);
  /// `paused`: the state the GUI will stay on, so a stability mode is computed for it afresh.
  void publish_snapshot(const LiveCheck& c, bool paused = false);
  /// The field to attach for `c` under the current settings (null when none).
  std::optional<render::IncrementField> increment_field(const LiveCheck& c, bool paused);
  void push(EngineEvent e);

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::thread thread_;
  bool cancel_ = false, paused_ = false, pause_at_stage_ = false;
  int step_budget_ = 0;
  std::uint64_t stages_begun_ = 0, stage_mark_ = 0;  // stage hooks seen in this run; at "to stage end"
  int view_pixels_ = 800;
  bool field_shown_ = false;
  IncrementSource field_source_ = IncrementSource::Probe;
  bool refresh_snapshot_ = false;  // the field changed while paused
  // The last stability mode (engine thread only) and when it was made.
  std::optional<render::IncrementField> mode_;
  std::uint64_t mode_seed_ = 0, mode_member_steps_ = 0;  // the state it belongs to
  std::chrono::steady_clock::time_point mode_made_{};
  SnapshotTimes mode_times_;
  EngineStatus status_;
  std::vector<EngineEvent> events_;
  std::shared_ptr<const render::Snapshot> snapshot_;
  bool snapshot_waiting_ = false;  // made and not yet taken
  std::chrono::steady_clock::time_point last_snapshot_{};
  std::chrono::milliseconds snapshot_interval_{30};
  SnapshotTimes snapshot_times_;
  std::chrono::steady_clock::time_point run_clock_{};
  double elapsed_before_ = 0;  // seconds of earlier running stretches
  std::string preset_name_;
  /// Called as the engine thread ends: keeps its CPU time (its clock dies with it).
  void stop_engine_clock();
  int engine_nice_ = kDefaultEngineNice;
  int applied_nice_ = kDefaultEngineNice;
  bool engine_clock_valid_ = false;  // engine_clock_ belongs to a live engine thread
  clockid_t engine_clock_{};
  double engine_cpu_final_ = 0.0;    // seconds, when the thread has ended
};

}  // namespace granbend::gui
