#include "engine_worker.hpp"

#include <algorithm>
#include <pthread.h>
#include <sys/resource.h>
#include <unistd.h>

#include "app/cpu_time.hpp"
#include "engine/input_error.hpp"
#include "engine/rve.hpp"
#include "engine/stiffness.hpp"
#include "engine/world.hpp"
#include "render/increment_field.hpp"

namespace granbend::gui {

using json = nlohmann::json;

double EngineStatus::ensemble_fraction() const {
  if (member_count <= 0) return 0.0;
  if (finished) return 1.0;
  const double stage_part =
      stage.count > 0 ? (stage.index + std::clamp(stage_progress, 0.0, 1.0)) / static_cast<double>(stage.count) : 0.0;
  const double done = std::max(0, member_index - 1) + (member_index > 0 ? stage_part : 0.0);
  return std::clamp(done / member_count, 0.0, 1.0);
}

EngineWorker::EngineWorker() = default;

EngineWorker::~EngineWorker() { reset(); }

void EngineWorker::start(const Preset& preset, const std::string& out_dir, bool paused) {
  reset();
  const std::lock_guard<std::mutex> lock(mutex_);
  cancel_ = false;
  paused_ = paused;
  pause_at_stage_ = false;
  step_budget_ = 0;
  stages_begun_ = stage_mark_ = 0;
  events_.clear();
  snapshot_.reset();
  snapshot_waiting_ = false;
  last_snapshot_ = {};
  mode_.reset();  // of another run's state
  status_ = EngineStatus{};
  status_.active = true;
  status_.member_count = static_cast<int>(preset.seeds.size());
  elapsed_before_ = 0;
  run_clock_ = std::chrono::steady_clock::now();
  preset_name_ = preset.name;
  Preset run = preset;
  // One member at a time: threads_per_member 0 steps it on every core (the same results).
  if (run.world.threads <= 0) run.world.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  thread_ = std::thread(&EngineWorker::thread_main, this, run, out_dir);
}

void EngineWorker::pause() {
  const std::lock_guard<std::mutex> lock(mutex_);
  paused_ = true;
}

void EngineWorker::resume() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    paused_ = false;
    pause_at_stage_ = false;
    step_budget_ = 0;
  }
  wake_.notify_all();
}

void EngineWorker::step_once() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    // Running: stop at the next check point. Paused: go on to the next one.
    if (paused_) ++step_budget_;
    paused_ = true;
  }
  wake_.notify_all();
}

void EngineWorker::run_to_stage_end() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    pause_at_stage_ = true;
    stage_mark_ = stages_begun_;  // pause when the next stage begins, whichever member it is in
    paused_ = false;
    step_budget_ = 0;
  }
  wake_.notify_all();
}

void EngineWorker::reset() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    cancel_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  const std::lock_guard<std::mutex> lock(mutex_);
  status_.active = false;
  status_.paused = false;
}

bool EngineWorker::active() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return status_.active;
}

EngineStatus EngineWorker::status() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  EngineStatus s = status_;
  if (s.active && !s.paused)
    s.elapsed_seconds = elapsed_before_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - run_clock_).count();
  else
    s.elapsed_seconds = elapsed_before_;
  return s;
}

std::vector<EngineEvent> EngineWorker::take_events() {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<EngineEvent> out;
  out.swap(events_);
  return out;
}

std::shared_ptr<const render::Snapshot> EngineWorker::take_snapshot() {
  const std::lock_guard<std::mutex> lock(mutex_);
  snapshot_waiting_ = false;
  return std::exchange(snapshot_, nullptr);
}

void EngineWorker::set_view_pixels(int pixels) {
  const std::lock_guard<std::mutex> lock(mutex_);
  view_pixels_ = std::max(64, pixels);
}

void EngineWorker::set_increment_field(bool shown, IncrementSource source) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (shown == field_shown_ && source == field_source_) return;
    field_shown_ = shown;
    field_source_ = source;
    refresh_snapshot_ = true;
  }
  wake_.notify_all();
}

EngineWorker::SnapshotTimes EngineWorker::mode_times() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return mode_times_;
}

std::optional<render::IncrementField> EngineWorker::increment_field(const LiveCheck& c, bool paused) {
  bool shown = false;
  IncrementSource source = IncrementSource::Probe;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    shown = field_shown_;
    source = field_source_;
  }
  if (source == IncrementSource::Probe) {
    if (c.reference == nullptr) return std::nullopt;
    return render::increment_between(*c.reference, snapshot_configuration(c.world), render::kProbeIncrementLabel, &c.world.cell);
  }
  if (!shown || c.boundary == nullptr) return std::nullopt;
  const auto now = std::chrono::steady_clock::now();
  const bool same_state = mode_ && mode_seed_ == c.seed && mode_member_steps_ == c.member_steps;
  const bool due = !mode_ || mode_->count() != c.world.particles.count() || (paused && !same_state) ||
                   (!same_state && now - mode_made_ >= kModeInterval);
  if (due) {
    mode_ = render::increment_of_mode(smallest_stability_mode(c.world, *c.boundary));
    mode_seed_ = c.seed;
    mode_member_steps_ = c.member_steps;
    mode_made_ = std::chrono::steady_clock::now();
    const std::lock_guard<std::mutex> lock(mutex_);
    ++mode_times_.made;
    mode_times_.ms += std::chrono::duration<double, std::milli>(mode_made_ - now).count();
  }
  return mode_;
}

void EngineWorker::set_snapshot_interval(std::chrono::milliseconds interval) {
  const std::lock_guard<std::mutex> lock(mutex_);
  snapshot_interval_ = std::max(interval, std::chrono::milliseconds(1));
}

EngineWorker::SnapshotTimes EngineWorker::snapshot_times() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return snapshot_times_;
}

void EngineWorker::set_engine_nice(int nice) {
  const std::lock_guard<std::mutex> lock(mutex_);
  engine_nice_ = std::clamp(nice, 0, 19);
}

int EngineWorker::engine_nice() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return applied_nice_;
}

double EngineWorker::engine_cpu_seconds() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return engine_clock_valid_ ? 1e-3 * cpu_clock_ms(engine_clock_, 1e3 * engine_cpu_final_) : engine_cpu_final_;
}

void EngineWorker::stop_engine_clock() {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (engine_clock_valid_) engine_cpu_final_ = 1e-3 * cpu_clock_ms(engine_clock_, 1e3 * engine_cpu_final_);
  engine_clock_valid_ = false;
}

void EngineWorker::push(EngineEvent e) {
  const std::lock_guard<std::mutex> lock(mutex_);
  events_.push_back(std::move(e));
}

void EngineWorker::publish_snapshot(const LiveCheck& c, bool paused) {
  int pixels = 800;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    pixels = view_pixels_;
  }
  render::SnapshotText text{preset_name_ + ", seed " + std::to_string(c.seed), c.stage.name, std::nullopt, std::nullopt};
  if (c.stage.strain >= 0.0) text.strain = c.stage.strain;
  std::optional<render::IncrementField> field = increment_field(c, paused);  // timed apart (a mode)
  // The copy is made here, on the engine thread, while the World cannot change.
  const auto t0 = std::chrono::steady_clock::now();
  render::Snapshot made =
      render::make_snapshot(c.world, c.boundary, c.rve, c.reference, text, render::outline_points_per_radian_for(c.world, pixels));
  made.increment = std::move(field);
  auto snap = std::make_shared<const render::Snapshot>(std::move(made));
  const auto t1 = std::chrono::steady_clock::now();
  const std::lock_guard<std::mutex> lock(mutex_);
  snapshot_ = std::move(snap);
  snapshot_waiting_ = true;
  last_snapshot_ = t1;
  ++snapshot_times_.made;
  snapshot_times_.ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
}

void EngineWorker::on_check(const LiveCheck& c) {
  bool want_snapshot = false;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (cancel_) throw Cancelled{};
    status_.seed = c.seed;
    status_.stage = c.stage;
    status_.stage_progress = c.stage_progress;
    status_.step = c.world.step_count;
    status_.member_steps = c.member_steps;
    if (c.stage.strain >= 0.0) status_.strain = c.stage.strain;
    const auto now = std::chrono::steady_clock::now();
    want_snapshot = !snapshot_waiting_ && now - last_snapshot_ >= snapshot_interval_;
  }
  if (want_snapshot) publish_snapshot(c);
  std::unique_lock<std::mutex> lock(mutex_);
  if (!paused_) return;
  if (step_budget_ > 0) {
    --step_budget_;
    return;
  }
  // Paused: the GUI gets this very state, then the thread waits.
  lock.unlock();
  publish_snapshot(c, true);
  lock.lock();
  status_.paused = true;
  elapsed_before_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - run_clock_).count();
  for (;;) {
    refresh_snapshot_ = false;
    wake_.wait(lock, [&] { return cancel_ || !paused_ || step_budget_ > 0 || refresh_snapshot_; });
    if (cancel_ || !paused_ || step_budget_ > 0) break;
    lock.unlock();  // the increment field changed: the same state with the new one
    publish_snapshot(c, true);
    lock.lock();
  }
  status_.paused = false;
  run_clock_ = std::chrono::steady_clock::now();
  if (cancel_) throw Cancelled{};
  if (step_budget_ > 0) --step_budget_;
}

void EngineWorker::thread_main(Preset preset, std::string out_dir) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    // Linux: a thread's niceness is per thread (setpriority on its thread id). It can fail (a
    // sandbox without the right, or a GUI started at a higher niceness); what the thread has is
    // read back, so the bench reports the truth.
    const auto tid = static_cast<id_t>(gettid());
    if (engine_nice_ > 0) (void)setpriority(PRIO_PROCESS, tid, engine_nice_);
    applied_nice_ = getpriority(PRIO_PROCESS, tid);
    engine_cpu_final_ = 0.0;
    engine_clock_valid_ = pthread_getcpuclockid(pthread_self(), &engine_clock_) == 0;
  }
  struct ClockStop {
    EngineWorker* worker;
    ~ClockStop() { worker->stop_engine_clock(); }
  } clock_stop{this};
  LiveHooks hooks;
  hooks.stage = [&](const LiveStage& s) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (cancel_) throw Cancelled{};
      ++stages_begun_;
      // The stage current at the request has ended (stage indices restart with each member, so
      // count them; before the first stage of a run there is no current one to end).
      if (pause_at_stage_ && stages_begun_ > std::max<std::uint64_t>(stage_mark_, 1)) {
        pause_at_stage_ = false;
        paused_ = true;
        step_budget_ = 0;
      }
    }
    EngineEvent e;
    e.kind = EngineEvent::Kind::Stage;
    e.seed = status().seed;
    e.stage = s;
    push(std::move(e));
  };
  hooks.check = [&](const LiveCheck& c) { on_check(c); };
  hooks.curve = [&](const LiveCurvePoint& p) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (!p.final_curve) status_.strain = p.strain_11;
    }
    EngineEvent e;
    e.kind = EngineEvent::Kind::Curve;
    e.seed = p.seed;
    e.curve = p;
    push(std::move(e));
  };
  hooks.residual = [&](const LiveResidual& r) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      status_.residual = r.force_ratio;
    }
    EngineEvent e;
    e.kind = EngineEvent::Kind::Residual;
    e.seed = r.seed;
    e.residual = r;
    push(std::move(e));
  };
  hooks.probe = [&](const LiveProbe& p) {
    EngineEvent e;
    e.kind = EngineEvent::Kind::Probe;
    e.seed = p.seed;
    e.probe = p;
    push(std::move(e));
  };
  json members = json::array();
  for (std::size_t k = 0; k < preset.seeds.size(); ++k) {
    const std::uint64_t seed = preset.seeds[k];
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (cancel_) break;
      status_.member_index = static_cast<int>(k) + 1;
      status_.seed = seed;
      status_.strain = -1;
      status_.stage = LiveStage{};
    }
    EngineEvent begin;
    begin.kind = EngineEvent::Kind::MemberBegin;
    begin.seed = seed;
    push(std::move(begin));
    const auto say = [&](const std::string& line) {
      EngineEvent e;
      e.kind = EngineEvent::Kind::Message;
      e.seed = seed;
      e.message = line;
      push(std::move(e));
    };
    EngineEvent done;
    done.seed = seed;
    try {
      done.member = run_member(preset, seed, out_dir, say, {}, &hooks);
      done.kind = EngineEvent::Kind::MemberDone;
    } catch (const Cancelled&) {
      EngineEvent e;
      e.kind = EngineEvent::Kind::Cancelled;
      push(std::move(e));
      const std::lock_guard<std::mutex> lock(mutex_);
      status_.active = false;
      return;
    } catch (const NumericalBlowup& e) {
      // As the headless run records it (app/headless.cpp); the ensemble goes on.
      done.kind = EngineEvent::Kind::MemberFailed;
      done.blowup = true;
      done.step = e.step;
      done.particle = e.particle;
      done.message = e.what();
      done.member = {{"seed", seed},
                     {"error", {{"kind", "numerical_blowup"}, {"step", e.step}, {"particle", e.particle}, {"message", e.what()}}}};
    } catch (const InputError& e) {
      EngineEvent err;
      err.kind = EngineEvent::Kind::Error;
      err.message = e.what();
      push(std::move(err));
      break;
    } catch (const std::exception& e) {
      done.kind = EngineEvent::Kind::MemberFailed;
      done.message = e.what();
      done.member = {{"seed", seed}, {"error", {{"kind", "runtime_error"}, {"message", e.what()}}}};
    }
    members.push_back(done.member);
    done.results = assemble_results(preset, members);
    push(std::move(done));
  }
  EngineEvent fin;
  fin.kind = EngineEvent::Kind::Finished;
  fin.results = assemble_results(preset, members);
  push(std::move(fin));
  const std::lock_guard<std::mutex> lock(mutex_);
  status_.finished = true;
  status_.paused = false;
  elapsed_before_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - run_clock_).count();
  run_clock_ = std::chrono::steady_clock::now();
  status_.active = false;
}

}  // namespace granbend::gui
