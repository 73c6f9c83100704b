// The flexible boundary's chain through the peripheral centres (membrane and sides).
#include "render/layer_polyline.hpp"

namespace granbend::render {

std::unique_ptr<SceneLayer> make_flexible_chain_layer(vtkRenderer& renderer) {
  return make_closed_polyline_layer(
      Layer::FlexibleChain, renderer, {palette::flexible_chain, 2.5, "flexible chain", 42},
      [](const Snapshot& s, const SceneOptions& o) { return o.flexible_chain && s.has_flexible_boundary && s.flexible_chain.size() >= 2; },
      [](const Snapshot& s) { return s.flexible_chain; });
}

}  // namespace granbend::render
