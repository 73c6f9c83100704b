// Headless frames of the workbench's scene: a Snapshot drawn by a Scene into an OffscreenFrame
// (OSMesa; the executable needs granbend_enable_osmesa(), see README.md). No GL context exists
// until the first frame is requested.
#pragma once

#include <filesystem>

#include "render/offscreen_frame.hpp"
#include "render/scene.hpp"
#include "render/snapshot.hpp"

namespace granbend::render {

/// One frame: a fresh Scene and OffscreenFrame (the first frame in a process pays for shader
/// compilation, about 0.3-0.7 s). For a sequence use FrameRenderer.
RgbaImage render_frame(const Snapshot& snapshot, const SceneOptions& options, int width, int height);

/// render_frame() written as an 8-bit RGBA PNG. Throws std::runtime_error if it cannot be written.
void write_frame_png(const Snapshot& snapshot, const SceneOptions& options, int width, int height,
                     const std::filesystem::path& path);

/// Frames of a sequence: one Scene (layers updated in place while the topology stays) and one
/// OffscreenFrame (context made on the first render()). Use from one thread at a time.
class FrameRenderer {
 public:
  FrameRenderer(int width, int height);
  ~FrameRenderer();
  FrameRenderer(const FrameRenderer&) = delete;
  FrameRenderer& operator=(const FrameRenderer&) = delete;

  void resize(int width, int height);
  int width() const noexcept { return frame_.width(); }
  int height() const noexcept { return frame_.height(); }

  /// Updates the scene from `snapshot` and draws it; the image is valid until the next call.
  const RgbaImage& render(const Snapshot& snapshot, const SceneOptions& options);
  /// render() written as a PNG.
  void write_png(const Snapshot& snapshot, const SceneOptions& options, const std::filesystem::path& path);

  Scene& scene() noexcept { return scene_; }
  OffscreenFrame& frame() noexcept { return frame_; }

 private:
  Scene scene_;          // destroyed after frame_: the frame lets go of the renderer first
  OffscreenFrame frame_;
  RgbaImage image_;
};

}  // namespace granbend::render
