// A closed polyline of the snapshot drawn as one layer: the boundaries (the flexible chain, the
// periodic cell, both RVE polygons). Solid lines are updated in place while the vertex count
// stays; dashed ones are rebuilt when their vertices or the dash length change. Each adds its
// entry to the shared "boundaries" block of the keys.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "render/layer.hpp"

namespace granbend::render {

struct PolylineStyle {
  Rgb8 colour;
  double width_px = 2.0;  ///< line width at pixel scale 1
  std::string key_label;  ///< its entry in the boundaries block
  int key_rank = 100;     ///< the entry's place in that block
  bool dashed = false;
  double dash_px = 10.0, gap_px = 7.0;  ///< at pixel scale 1, when dashed
};

/// `wanted`: the option is on and the snapshot has the polygon; `polygon`: its vertices (closed:
/// the last joins the first).
std::unique_ptr<SceneLayer> make_closed_polyline_layer(Layer id, vtkRenderer& renderer, PolylineStyle style,
                                                       std::function<bool(const Snapshot&, const SceneOptions&)> wanted,
                                                       std::function<std::vector<Vec2>(const Snapshot&)> polygon);

}  // namespace granbend::render
