// The periodic cell of the packing and biaxial stages.
#include "render/layer_polyline.hpp"

namespace granbend::render {

std::unique_ptr<SceneLayer> make_periodic_cell_layer(vtkRenderer& renderer) {
  return make_closed_polyline_layer(
      Layer::PeriodicCell, renderer, {palette::periodic_cell, 2.0, "periodic cell", 43},
      [](const Snapshot& s, const SceneOptions& o) { return o.periodic_cell && s.periodic && !s.cell.empty(); },
      [](const Snapshot& s) {
        const Box& c = s.cell;
        return std::vector<Vec2>{{c.x0, c.y0}, {c.x1, c.y0}, {c.x1, c.y1}, {c.x0, c.y1}};
      });
}

}  // namespace granbend::render
