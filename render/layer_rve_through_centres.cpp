// The RVE's boundary through its peripheral centres (the paper's Fig. 4d), on top of the others.
#include "render/layer_polyline.hpp"

namespace granbend::render {

std::unique_ptr<SceneLayer> make_rve_through_centres_layer(vtkRenderer& renderer) {
  return make_closed_polyline_layer(
      Layer::RveThroughCentres, renderer, {palette::rve_through_centres, 3.0, "RVE (through centres)", 40},
      [](const Snapshot& s, const SceneOptions& o) { return o.rve_through_centres && s.has_rve && s.rve_through_centres.size() >= 2; },
      [](const Snapshot& s) { return s.rve_through_centres; });
}

}  // namespace granbend::render
