#pragma once
// What the view shows before Run (issue 14: it was an empty white area): the packing's first
// state, the very state Step stops at (make_isotropic_packing up to its first observer point,
// same seed), or the imported assembly. Made in a thread of its own, newest request wins: a
// preset edited while a preview is being made gets a fresh one, the stale one is dropped.
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "app/preset.hpp"
#include "render/snapshot.hpp"

namespace granbend::gui {

class PreviewMaker {
 public:
  PreviewMaker();
  ~PreviewMaker();
  PreviewMaker(const PreviewMaker&) = delete;
  PreviewMaker& operator=(const PreviewMaker&) = delete;

  /// Makes the preview of `preset` for a view whose smaller side is `pixels`.
  void request(const Preset& preset, int pixels);
  /// Larger generated packings get no preview: placing and stepping millions of particles
  /// would hold the preview thread (and the window's close, which joins it) for minutes.
  static constexpr std::size_t kMaxParticles = 20000;
  /// Drops any pending or finished preview (a run took over the view).
  void cancel();

  struct Result {
    std::shared_ptr<const render::Snapshot> snapshot;  // null when it failed
    std::string error;                                 // why it failed
  };
  /// The newest finished preview not yet taken.
  std::optional<Result> take();
  /// A request is pending or being made.
  bool busy() const;

 private:
  void loop();
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<Preset> wanted_;
  int pixels_ = 800;
  std::uint64_t generation_ = 0;  // of the newest request
  bool working_ = false, quit_ = false;
  std::optional<Result> done_;
  std::thread thread_;
};

}  // namespace granbend::gui
