// One layer of the workbench's scene (as OVITO's visual elements are): it builds its VTK geometry
// from an immutable Snapshot and the SceneOptions, updates it in place while its topology stays,
// drops it when it is off, and adds its legend entries or colour bar to the key strip. Scene
// (scene.cpp) holds one of each in a single list, bottom to top; a new overlay is a new file
// with a SceneLayer, its factory below and one line in that list (and its Layer value and option
// in scene.hpp).
// A layer reads only the Snapshot: drawing never touches the engine.
#pragma once

#include <memory>
#include <string>

#include "render/key_strip.hpp"
#include "render/scene.hpp"
#include "render/snapshot.hpp"

class vtkPolyData;
class vtkRenderer;

namespace granbend::render {

/// What a layer needs of the viewport when it writes its geometry (after the camera fit).
struct LayerFrame {
  int width = 800, height = 800;  ///< viewport pixels
  double ppu = 1.0;               ///< pixels per world unit
  double pixel_scale = 1.0;       ///< line widths grow with the frame: max(1, smaller side / 512)
  /// The layer's depth: its place in the scene's list. Its parts may stack up to kDepthStep / 2
  /// above it (a mesh drawn over another of the same layer).
  double z = 0.0;
};

/// The distance in depth between consecutive layers of the list (the camera looks down -z,
/// parallel projection: depth only orders the layers).
inline constexpr double kDepthStep = 0.04;

/// The viewport's pixel scale (line widths, swatches): max(1, smaller side / 512).
double pixel_scale_for(int width, int height);

class SceneLayer {
 public:
  SceneLayer(Layer id, vtkRenderer& renderer) : id_(id), renderer_(renderer) {}
  virtual ~SceneLayer() = default;
  SceneLayer(const SceneLayer&) = delete;
  SceneLayer& operator=(const SceneLayer&) = delete;

  Layer id() const { return id_; }

  /// Whether the layer shows something: its option is on and the snapshot has what it draws.
  virtual bool wanted(const Snapshot& s, const SceneOptions& o) const = 0;
  /// Where its keys go in the strip, top first: particles 0, rotation 10, force chains 20,
  /// increment field 30, then the shared "boundaries" block's entries, RVE through centres 40,
  /// encompassing 41, flexible chain 42, periodic cell 43 (the strip's order differs from the
  /// drawing order there: the RVE, on top, is listed first). Layers without keys: 1000.
  virtual int key_rank() const { return 1000; }
  /// Before the camera fit, for a wanted layer: its key blocks, and whatever else it computes
  /// once per update (its colours). Counted as Scene's prepare time.
  virtual void prepare(const Snapshot&, const SceneOptions&, KeyList&) {}
  /// After prepare(): grows `bounds` (world) by what it draws outside the particles' outlines (an
  /// arrow pointing out of the assembly), so that the camera fit shows it.
  virtual void grow_bounds(const Snapshot&, Box& /*bounds*/) const {}
  /// Pixels it needs at the top of the viewport (the text), once the key strip is `key_width`
  /// wide; the camera fit leaves them free.
  virtual int top_strip(const Snapshot&, int /*width*/, int /*height*/, int /*key_width*/) { return 0; }
  /// Builds its geometry, or rewrites it in place when its topology is unchanged; counts a build
  /// or an update in stats().
  virtual void update(const Snapshot& s, const SceneOptions& o, const LayerFrame& frame) = 0;
  /// Removes its actors and forgets its geometry.
  virtual void drop() = 0;
  virtual bool built() const = 0;
  /// Its main geometry (null if not built); for tests.
  virtual vtkPolyData* geometry() const { return nullptr; }

  LayerStats& stats() { return stats_; }
  const LayerStats& stats() const { return stats_; }

 protected:
  vtkRenderer& renderer() { return renderer_; }
  /// Counts one build (`rebuilt`) or one in-place update in stats().
  void tally(bool rebuilt) { ++(rebuilt ? stats_.builds : stats_.updates); }

 private:
  Layer id_;
  vtkRenderer& renderer_;
  LayerStats stats_;
};

// The layers, one file each (render/layer_*.cpp).
std::unique_ptr<SceneLayer> make_particles_layer(vtkRenderer& renderer);
std::unique_ptr<SceneLayer> make_rotation_layer(vtkRenderer& renderer);
std::unique_ptr<SceneLayer> make_orientation_layer(vtkRenderer& renderer);
std::unique_ptr<SceneLayer> make_force_chains_layer(vtkRenderer& renderer);
std::unique_ptr<SceneLayer> make_increment_field_layer(vtkRenderer& renderer);
std::unique_ptr<SceneLayer> make_flexible_chain_layer(vtkRenderer& renderer);
std::unique_ptr<SceneLayer> make_periodic_cell_layer(vtkRenderer& renderer);
std::unique_ptr<SceneLayer> make_rve_encompassing_layer(vtkRenderer& renderer);
std::unique_ptr<SceneLayer> make_rve_through_centres_layer(vtkRenderer& renderer);
std::unique_ptr<SceneLayer> make_text_layer(vtkRenderer& renderer);

}  // namespace granbend::render
