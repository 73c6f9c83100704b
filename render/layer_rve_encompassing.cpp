// The RVE's encompassing boundary (through its contacts with outside particles), dashed so that
// it reads apart from the through-centres polygon where the two run close.
#include "render/layer_polyline.hpp"

namespace granbend::render {

std::unique_ptr<SceneLayer> make_rve_encompassing_layer(vtkRenderer& renderer) {
  return make_closed_polyline_layer(
      Layer::RveEncompassing, renderer, {palette::rve_encompassing, 3.0, "RVE (encompassing)", 41, true, 10.0, 7.0},
      [](const Snapshot& s, const SceneOptions& o) { return o.rve_encompassing && s.has_rve && s.rve_encompassing.size() >= 2; },
      [](const Snapshot& s) { return s.rve_encompassing; });
}

}  // namespace granbend::render
