#include "preview.hpp"

#include "app/experiment.hpp"
#include "engine/assembly_csv.hpp"
#include "engine/packing.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <utility>

namespace granbend::gui {

namespace {
struct FirstState {};  // thrown from the packing's observer: the preview has what it needs
}  // namespace

PreviewMaker::PreviewMaker() : thread_(&PreviewMaker::loop, this) {}

PreviewMaker::~PreviewMaker() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void PreviewMaker::request(const Preset& preset, int pixels) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    wanted_ = preset;
    pixels_ = pixels;
    ++generation_;
    done_.reset();
  }
  wake_.notify_all();
}

void PreviewMaker::cancel() {
  const std::lock_guard<std::mutex> lock(mutex_);
  wanted_.reset();
  ++generation_;
  done_.reset();
}

std::optional<PreviewMaker::Result> PreviewMaker::take() {
  const std::lock_guard<std::mutex> lock(mutex_);
  return std::exchange(done_, std::nullopt);
}

bool PreviewMaker::busy() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return wanted_.has_value() || working_;
}

void PreviewMaker::loop() {
  // Below the GUI, as the engine thread (EngineWorker::kDefaultEngineNice): the view and the form
  // stay fluid while a large packing is previewed.
  (void)setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 10);
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return quit_ || wanted_.has_value(); });
    if (quit_) return;
    const Preset preset = std::move(*wanted_);
    wanted_.reset();
    const std::uint64_t generation = generation_;
    const int pixels = pixels_;
    working_ = true;
    lock.unlock();
    Result result;
    const std::uint64_t seed = preset.seeds.empty() ? 1 : preset.seeds.front();
    const render::SnapshotText text{preset.name + ", seed " + std::to_string(seed),
                                    preset.import_csv.empty() ? "packing, first state (preview: Run starts here)"
                                                              : "imported assembly (preview: Run starts here)",
                                    std::nullopt, std::nullopt};
    auto snapshot_of = [&](const World& w) {
      result.snapshot = std::make_shared<const render::Snapshot>(render::make_snapshot(
          w, nullptr, nullptr, nullptr, text, render::outline_points_per_radian_for(w, pixels)));
    };
    try {
      if (preset.import_csv.empty() && preset.packing.count > kMaxParticles) {
        result.error = "more than " + std::to_string(kMaxParticles) + " particles; Step (F7) stops at the first state";
      } else if (!preset.import_csv.empty()) {
        snapshot_of(import_assembly_csv(preset.import_csv, preset.world, preset.shapes));
      } else {
        PackingParams pp = preset.packing;
        pp.seed = seed;
        const StepObserver first = [&](const World& w) -> bool {
          snapshot_of(w);
          throw FirstState{};
        };
        snapshot_of(make_isotropic_packing(pp, preset.world, nullptr, first));  // no observer point reached
      }
    } catch (const FirstState&) {
    } catch (const std::invalid_argument& e) {
      result.snapshot.reset();
      const auto input = input_error_of(preset, seed, e);
      result.error = input ? input->what() : e.what();
    } catch (const std::exception& e) {
      result.snapshot.reset();
      result.error = e.what();
    }
    lock.lock();
    working_ = false;
    if (generation == generation_) done_ = std::move(result);  // else a newer request is waiting
  }
}

}  // namespace granbend::gui
