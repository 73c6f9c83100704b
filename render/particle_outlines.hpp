// The particles' true outlines as VTK cells, shared by the layers drawn on them (the filled
// particles, the rotation cores): the triangles of each particle's template, its closed outline,
// its points (optionally shrunk towards the centre) and one colour per particle.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "render/colour.hpp"
#include "render/snapshot.hpp"

class vtkCellArray;

namespace granbend::render {

/// What the cells depend on: the same templates for the same particles keep them.
struct ParticleTopology {
  std::vector<std::uint16_t> shapes;
  std::vector<std::size_t> template_sizes;
  bool operator==(const ParticleTopology&) const = default;
};
ParticleTopology topology_of(const Snapshot& s);

/// Triangles of every particle (from its template) and, when `loops` is given, its closed outline.
void particle_cells(const Snapshot& s, vtkCellArray* tris, vtkCellArray* loops);

/// Outline points (3 floats each), shrunk towards each centre by `scale` (1: the outline).
void write_outlines(const Snapshot& s, float* xyz, double scale);

/// One colour per particle on all its outline points (3 bytes each).
void write_particle_colours(const Snapshot& s, unsigned char* rgb, const std::vector<Rgb8>& colour);

}  // namespace granbend::render
