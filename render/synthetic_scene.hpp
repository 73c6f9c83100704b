// Synthetic 2D scenes (disks, wide segments, a text label) in world coordinates, for the
// offscreen tests and render_frame_probe. Not the workbench's scene: that comes later and may
// reuse make_disks_actor / make_segments_actor / set_world_camera.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include <vtkSmartPointer.h>

#include "render/colour.hpp"

class vtkActor;
class vtkRenderer;

namespace granbend::render {

struct Disk {
  double x = 0, y = 0, radius = 1;
  Rgb8 colour;
};

struct Segment {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  Rgb8 colour;
};

/// All disks as one actor: one filled `sides`-gon per disk, flat colours, no lighting, at depth z.
vtkSmartPointer<vtkActor> make_disks_actor(std::span<const Disk> disks, int sides = 32, double z = 0);

/// All segments as one actor: lines `line_width` pixels wide, flat colours, no lighting, at depth z.
vtkSmartPointer<vtkActor> make_segments_actor(std::span<const Segment> segments, float line_width,
                                              double z = 0);

/// Parallel projection looking down -z at the world rectangle [x0, x1] x [y0, y1]: its height
/// fills the viewport, centred (so with a square viewport and a square rectangle, world (x, y)
/// lands at pixel column (x - x0) / (x1 - x0) * width, row from the bottom likewise).
/// Depths z in [-1, 1] are inside the clipping range.
void set_world_camera(vtkRenderer& renderer, double x0, double y0, double x1, double y1);

struct SyntheticSceneOptions {
  int disks = 100;          ///< random disks (colours, centres, radii from `seed`)
  int segments = 200;       ///< random wide segments drawn over the disks
  float line_width = 3.0f;  ///< in pixels
  double world_size = 100;  ///< the scene is the world square [0, world_size]^2
  double disk_radius_min = 0.005;  ///< disk radii, uniform in [min, max] * world_size
  double disk_radius_max = 0.03;
  int disk_sides = 32;             ///< polygon sides per disk
  double segment_extent = 0.1;     ///< segment end - start, uniform in [-e, e] * world_size per axis
  bool marker_disk = true;  ///< a red disk (255, 0, 0), radius world_size/8, at the centre, on top
  std::string text = "granbend";  ///< yellow text at the bottom left ("" for none)
  std::uint64_t seed = 1;
  Rgb8 background{20, 24, 32};
};

/// A renderer holding the synthetic scene and a camera on the world square.
vtkSmartPointer<vtkRenderer> make_synthetic_scene(const SyntheticSceneOptions& options);

}  // namespace granbend::render
