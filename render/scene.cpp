#include "render/scene.hpp"

#include <vtkCamera.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

#include <algorithm>
#include <chrono>

#include "render/key_strip.hpp"
#include "render/layer.hpp"

namespace granbend::render {

std::string_view to_string(Layer layer) {
  switch (layer) {
    case Layer::Particles: return "particles";
    case Layer::Rotation: return "rotation";
    case Layer::Orientation: return "orientation";
    case Layer::ForceChains: return "force chains";
    case Layer::IncrementField: return "increment field";
    case Layer::FlexibleChain: return "flexible boundary";
    case Layer::PeriodicCell: return "periodic cell";
    case Layer::RveEncompassing: return "RVE encompassing";
    case Layer::RveThroughCentres: return "RVE through centres";
    case Layer::Text: return "text";
  }
  return "?";
}

std::string_view to_string(ParticleColouring c) {
  switch (c) {
    case ParticleColouring::Role: return "role";
    case ParticleColouring::Shape: return "shape";
    case ParticleColouring::Size: return "size";
    case ParticleColouring::Rotation: return "rotation";
    case ParticleColouring::Displacement: return "displacement";
    case ParticleColouring::Coordination: return "coordination";
    case ParticleColouring::MobilisedFriction: return "mobilised friction";
  }
  return "?";
}

double pixel_scale_for(int width, int height) { return std::max(1.0, std::min(width, height) / 512.0); }

namespace {

// Every layer of the scene, bottom to top: each is drawn over the ones before it (its depth is
// its place here). A new overlay is one more line.
std::vector<std::unique_ptr<SceneLayer>> make_layers(vtkRenderer& r) {
  std::vector<std::unique_ptr<SceneLayer>> layers;
  layers.push_back(make_particles_layer(r));
  layers.push_back(make_rotation_layer(r));
  layers.push_back(make_orientation_layer(r));
  layers.push_back(make_force_chains_layer(r));
  layers.push_back(make_increment_field_layer(r));
  layers.push_back(make_flexible_chain_layer(r));
  layers.push_back(make_periodic_cell_layer(r));
  layers.push_back(make_rve_encompassing_layer(r));
  layers.push_back(make_rve_through_centres_layer(r));
  layers.push_back(make_text_layer(r));
  return layers;
}

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

}  // namespace

struct Scene::Impl {
  vtkSmartPointer<vtkRenderer> renderer = vtkSmartPointer<vtkRenderer>::New();
  int width = 800, height = 800;
  double ppu = 1.0;  // pixels per world unit
  SceneUpdateTimes times{};
  std::vector<std::unique_ptr<SceneLayer>> layers = make_layers(*renderer);  // drawing order
  std::vector<std::size_t> key_order;  // indices into layers, in the order they add their keys
  KeyStrip keys;
  int top_strip = 0;  // pixels the layers took at the top in the last update (the text)

  Impl() {
    renderer->SetBackground(1.0, 1.0, 1.0);
    renderer->SetBackgroundAlpha(1.0);
    for (std::size_t k = 0; k < layers.size(); ++k) key_order.push_back(k);
    std::stable_sort(key_order.begin(), key_order.end(),
                     [this](std::size_t a, std::size_t b) { return layers[a]->key_rank() < layers[b]->key_rank(); });
  }

  SceneLayer* find(Layer id) const {
    for (const auto& l : layers) {
      if (l->id() == id) return l.get();
    }
    return nullptr;
  }

  void fit_camera(Box b, bool keys_shown, double margin) {
    if (b.empty()) {
      const double cx = 0.5 * (b.x0 + b.x1), cy = 0.5 * (b.y0 + b.y1);
      const double half = std::max({0.5, 0.5 * (b.x1 - b.x0), 0.5 * (b.y1 - b.y0)});
      b = {cx - half, cy - half, cx + half, cy + half};
    }
    const double pad = margin * std::max(b.x1 - b.x0, b.y1 - b.y0);
    b = {b.x0 - pad, b.y0 - pad, b.x1 + pad, b.y1 + pad};
    const double avail_w = std::max(0.5 * width, static_cast<double>(width - (keys_shown ? keys.width() : 0)));
    const double avail_h = std::max(0.5 * height, static_cast<double>(height - top_strip));
    ppu = std::min(avail_w / (b.x1 - b.x0), avail_h / (b.y1 - b.y0));
    // The box's centre goes to the centre of the free region (left, below the text strip).
    const double cx = 0.5 * (b.x0 + b.x1) - (0.5 * avail_w - 0.5 * width) / ppu;
    const double cy = 0.5 * (b.y0 + b.y1) - (0.5 * avail_h - 0.5 * height) / ppu;
    vtkCamera* camera = renderer->GetActiveCamera();
    camera->ParallelProjectionOn();
    camera->SetFocalPoint(cx, cy, 0.0);
    camera->SetPosition(cx, cy, 10.0);
    camera->SetViewUp(0.0, 1.0, 0.0);
    camera->SetParallelScale(0.5 * height / ppu);
    camera->SetClippingRange(5.0, 15.0);
  }

  void read_camera() {
    const double scale = renderer->GetActiveCamera()->GetParallelScale();
    if (scale > 0.0) ppu = 0.5 * height / scale;
  }

  void update(const Snapshot& s, const SceneOptions& o) {
    const auto t_begin = Clock::now();
    renderer->SetBackground(o.background.r / 255.0, o.background.g / 255.0, o.background.b / 255.0);
    std::vector<bool> want(layers.size());
    for (std::size_t k = 0; k < layers.size(); ++k) {
      want[k] = layers[k]->wanted(s, o);
      if (!want[k]) layers[k]->drop();
    }

    // Colours and keys, then the strips the keys and the text take, then the camera.
    KeyList blocks;
    for (std::size_t k : key_order) {
      if (want[k]) layers[k]->prepare(s, o, blocks);
    }
    if (!o.keys) blocks.clear();
    keys.layout(blocks.blocks(), width, height);
    top_strip = 0;
    for (std::size_t k = 0; k < layers.size(); ++k) {
      if (want[k]) top_strip += layers[k]->top_strip(s, width, height, keys.width());
    }
    if (o.fit_camera) {
      Box bounds = s.bounds;
      for (std::size_t k = 0; k < layers.size(); ++k) {
        if (want[k]) layers[k]->grow_bounds(s, bounds);
      }
      fit_camera(bounds, !blocks.blocks().empty(), o.margin);
    } else {
      read_camera();
    }
    const double ps = pixel_scale_for(width, height);
    times.prepare_ms += ms_since(t_begin);

    for (std::size_t k = 0; k < layers.size(); ++k) {
      if (!want[k]) continue;
      const auto t0 = Clock::now();
      layers[k]->update(s, o, {width, height, ppu, ps, kDepthStep * static_cast<double>(k)});
      layers[k]->stats().milliseconds += ms_since(t0);
    }
    const auto t_keys = Clock::now();
    keys.update(*renderer, blocks.blocks(), width, height, ps);
    times.keys_ms += ms_since(t_keys);
    ++times.updates;
    times.total_ms += ms_since(t_begin);
  }
};

Scene::Scene() : impl_(std::make_unique<Impl>()) {}
Scene::~Scene() = default;

void Scene::set_viewport_size(int width, int height) {
  impl_->width = std::max(1, width);
  impl_->height = std::max(1, height);
}

void Scene::update(const Snapshot& snapshot, const SceneOptions& options) { impl_->update(snapshot, options); }

vtkRenderer& Scene::renderer() { return *impl_->renderer; }

std::vector<Layer> Scene::built_layers() const {
  std::vector<Layer> out;
  for (int k = 0; k < kLayerCount; ++k) {
    if (is_built(static_cast<Layer>(k))) out.push_back(static_cast<Layer>(k));
  }
  return out;
}

bool Scene::is_built(Layer layer) const {
  const SceneLayer* l = impl_->find(layer);
  return l != nullptr && l->built();
}
LayerStats Scene::stats(Layer layer) const {
  const SceneLayer* l = impl_->find(layer);
  return l != nullptr ? l->stats() : LayerStats{};
}
SceneUpdateTimes Scene::update_times() const { return impl_->times; }
vtkPolyData* Scene::layer_geometry(Layer layer) const {
  const SceneLayer* l = impl_->find(layer);
  return l != nullptr ? l->geometry() : nullptr;
}
int Scene::key_items() const { return impl_->keys.items(); }
int Scene::key_strip_width() const { return impl_->keys.width(); }
int Scene::text_strip_height() const { return is_built(Layer::Text) ? impl_->top_strip : 0; }
double Scene::world_per_pixel() const { return 1.0 / impl_->ppu; }

Vec2 Scene::world_to_pixel(const Vec2& w) const {
  vtkCamera* camera = impl_->renderer->GetActiveCamera();
  const double* f = camera->GetFocalPoint();
  const double ppu = 0.5 * impl_->height / camera->GetParallelScale();
  return {0.5 * impl_->width + (w.x() - f[0]) * ppu, 0.5 * impl_->height - (w.y() - f[1]) * ppu};
}

Vec2 Scene::pixel_to_world(const Vec2& p) const {
  vtkCamera* camera = impl_->renderer->GetActiveCamera();
  const double* f = camera->GetFocalPoint();
  const double ppu = 0.5 * impl_->height / camera->GetParallelScale();
  return {f[0] + (p.x() - 0.5 * impl_->width) / ppu, f[1] - (p.y() - 0.5 * impl_->height) / ppu};
}

}  // namespace granbend::render
