// The workbench's scene: a vtkRenderer holding one layer per overlay, built from a Snapshot.
// Shared by the headless frames (frames.hpp) and, later, the GUI's VTK widget.
//
// Layers, bottom to top: particles (true outlines, filled, coloured by role with a legend or by a
// scalar with a colour bar), rotation (the inner part of each outline coloured by the rotation
// since the reference, diverging map centred on 0), orientation marks (centre to outline along
// the body x axis), force chains (one band per contact, width proportional to fn / mean fn,
// coloured by fn; sliding contacts marked by a square at the contact point), the increment field
// (an arrow per particle along its incremental displacement, over a disk coloured by its
// incremental rotation: a probe's increment or a stiffness mode, Snapshot::increment), the flexible
// boundary chain, the periodic cell, the RVE's encompassing polygon (dashed) and through-centres
// polygon (solid), the text. Each layer is a file of its own (render/layer.hpp).
// Keys (legends, colour bars) sit in a strip on the right, the text in a strip at the top; the
// camera is a parallel projection fitted to the rest of the viewport with a margin.
//
// A layer that is off (or has nothing to show) is not built: no geometry, no actor. Between
// updates a layer whose topology is unchanged (same particles and templates; same visible
// contacts) has its point coordinates and colours rewritten in place; otherwise it is rebuilt.
// Scene never touches the engine: it reads only the Snapshot.
#pragma once

#include <array>
#include <memory>
#include <string_view>
#include <vector>

#include "render/colour.hpp"
#include "render/snapshot.hpp"

class vtkRenderer;
class vtkActor;
class vtkPolyData;

namespace granbend::render {

enum class Layer : int {
  Particles = 0,
  Rotation,
  Orientation,
  ForceChains,
  IncrementField,
  FlexibleChain,
  PeriodicCell,
  RveEncompassing,
  RveThroughCentres,
  Text,
};
inline constexpr int kLayerCount = 10;
std::string_view to_string(Layer layer);

/// What the particles' fill shows.
enum class ParticleColouring {
  Role,               ///< categorical, with a legend
  Shape,              ///< categorical (circle / oval / nobby), with a legend
  Size,               ///< viridis
  Rotation,           ///< diverging, centred on 0
  Displacement,       ///< viridis
  Coordination,       ///< viridis
  MobilisedFriction,  ///< viridis on [0, 1]
};
std::string_view to_string(ParticleColouring colouring);

struct SceneOptions {
  // Particles.
  bool particles = true;
  ParticleColouring colour_by = ParticleColouring::Role;
  double scalar_min = 0.0, scalar_max = 0.0;  ///< colour range of a scalar; automatic unless min < max
  bool particle_edges = true;                 ///< a thin outline around each fill
  /// ... drawn only while the mean particle is at least this many pixels across: below it the
  /// 1-px edges mostly darken the picture, and they cost about a third of llvmpipe's frame
  /// (4096 particles, docs/gui.md). 0: always.
  double particle_edges_min_pixels = 12.0;

  bool orientation = false;

  // Force chains.
  bool force_chains = true;
  double force_threshold = 0.0;  ///< hide contacts with fn < threshold * mean fn
  double force_width = 0.12;     ///< band width at fn = mean fn, in mean particle sizes
  double force_width_max = 0.45; ///< the widest band, in mean particle sizes
  bool sliding_distinct = true;  ///< a square in palette::sliding_contact on each sliding contact

  // Rotation since the snapshot's reference (built only when the snapshot has one).
  bool rotation = false;
  double rotation_range = 0.0;  ///< colours span [-range, range]; 0: the 95th percentile of |rotation|
  double rotation_core = 0.62;  ///< the coloured part of each outline, as a linear fraction

  // The increment field (built only when the snapshot has one, Snapshot::increment).
  bool increment_field = false;
  double increment_arrow_length = 1.0;    ///< the arrow of the reference |du|, in mean particle sizes
  double increment_quantile = 0.95;       ///< the reference |du|: this quantile of all (1: the largest)
  double increment_arrow_max = 3.0;       ///< longer arrows are cut at this length, in mean sizes
  double increment_rotation_range = 0.0;  ///< disk colours span [-range, range]; 0: the 95th percentile

  bool rve_through_centres = true;
  bool rve_encompassing = true;
  bool flexible_chain = true;
  bool periodic_cell = true;
  bool text = true;
  bool keys = true;  ///< legends and colour bars of the layers that are built

  double margin = 0.03;    ///< around the assembly, as a fraction of its larger side
  bool fit_camera = true;  ///< refit the camera at every update (off: keep the current one)
  Rgb8 background = palette::background;
};

/// How often each layer's geometry was built from scratch or updated in place, and the CPU time
/// that took in Scene::update (VTK's upload of the buffers happens later, in the render).
struct LayerStats {
  int builds = 0;
  int updates = 0;
  double milliseconds = 0.0;  ///< summed over all builds and updates
};

/// Where Scene::update's time went, summed over all updates (milliseconds).
struct SceneUpdateTimes {
  int updates = 0;
  double total_ms = 0.0;    ///< the whole of Scene::update
  double prepare_ms = 0.0;  ///< colours, key and text layout, camera (before the layers)
  double keys_ms = 0.0;     ///< building the key strip (only when the keys change)
};

class Scene {
 public:
  Scene();
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  /// The viewport size in pixels (text, keys, line widths and the camera fit depend on it); call
  /// before update() when it changes. Default 800 x 800.
  void set_viewport_size(int width, int height);

  /// Builds or refreshes the layers from `snapshot` (not kept: its data are copied into VTK).
  void update(const Snapshot& snapshot, const SceneOptions& options);

  vtkRenderer& renderer();

  /// Layers that currently have geometry and actors, in drawing order.
  std::vector<Layer> built_layers() const;
  bool is_built(Layer layer) const;
  LayerStats stats(Layer layer) const;
  SceneUpdateTimes update_times() const;
  /// The polydata of a built layer's main geometry (null if not built); for tests.
  vtkPolyData* layer_geometry(Layer layer) const;
  /// Number of 2D key items (legend entries and colour bars) currently shown.
  int key_items() const;
  /// Pixels reserved on the right for the keys (0 without keys) and at the top for the text
  /// (0 without text), as laid out by the last update().
  int key_strip_width() const;
  int text_strip_height() const;

  /// World units per pixel after the last camera fit.
  double world_per_pixel() const;
  /// Where a world point lands in the viewport: (column, row from the top) in pixels, for the
  /// current camera; pixel (i, j) covers [i, i + 1) x [j, j + 1).
  Vec2 world_to_pixel(const Vec2& world) const;
  Vec2 pixel_to_world(const Vec2& pixel) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace granbend::render
