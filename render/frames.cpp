#include "render/frames.hpp"

namespace granbend::render {

FrameRenderer::FrameRenderer(int width, int height) : frame_(width, height) {
  scene_.set_viewport_size(width, height);
}

FrameRenderer::~FrameRenderer() = default;

void FrameRenderer::resize(int width, int height) {
  frame_.resize(width, height);
  scene_.set_viewport_size(width, height);
}

const RgbaImage& FrameRenderer::render(const Snapshot& snapshot, const SceneOptions& options) {
  scene_.set_viewport_size(frame_.width(), frame_.height());
  scene_.update(snapshot, options);
  frame_.render(scene_.renderer(), image_);
  return image_;
}

void FrameRenderer::write_png(const Snapshot& snapshot, const SceneOptions& options, const std::filesystem::path& path) {
  render::write_png(render(snapshot, options), path);
}

RgbaImage render_frame(const Snapshot& snapshot, const SceneOptions& options, int width, int height) {
  FrameRenderer renderer(width, height);
  return renderer.render(snapshot, options);
}

void write_frame_png(const Snapshot& snapshot, const SceneOptions& options, int width, int height,
                     const std::filesystem::path& path) {
  write_png(render_frame(snapshot, options, width, height), path);
}

}  // namespace granbend::render
