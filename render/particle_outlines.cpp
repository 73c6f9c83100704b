#include "render/particle_outlines.hpp"

#include <vtkCellArray.h>

#include "render/layer_mesh.hpp"

namespace granbend::render {

ParticleTopology topology_of(const Snapshot& s) {
  ParticleTopology t;
  t.shapes.reserve(s.count());
  for (const SnapshotParticle& p : s.particles) t.shapes.push_back(p.shape);
  for (const OutlineTemplate& o : s.templates) t.template_sizes.push_back(o.polygon.size());
  return t;
}

void particle_cells(const Snapshot& s, vtkCellArray* tris, vtkCellArray* loops) {
  std::size_t ntri = 0;
  for (const SnapshotParticle& p : s.particles) ntri += s.templates[p.shape].triangles.size() / 3;
  tris->AllocateExact(static_cast<vtkIdType>(ntri), static_cast<vtkIdType>(3 * ntri));
  if (loops != nullptr) loops->AllocateExact(static_cast<vtkIdType>(s.count()),
                                             static_cast<vtkIdType>(s.outline_points.size() + s.count()));
  std::vector<vtkIdType> ids;
  for (const SnapshotParticle& p : s.particles) {
    const std::vector<std::uint32_t>& t = s.templates[p.shape].triangles;
    for (std::size_t k = 0; k + 2 < t.size(); k += 3) {
      const vtkIdType tri[3] = {p.outline_begin + t[k], p.outline_begin + t[k + 1], p.outline_begin + t[k + 2]};
      tris->InsertNextCell(3, tri);
    }
    if (loops != nullptr) {
      ids.resize(p.outline_count + 1);
      for (std::uint32_t k = 0; k < p.outline_count; ++k) ids[k] = p.outline_begin + k;
      ids[p.outline_count] = p.outline_begin;
      loops->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    }
  }
}

void write_outlines(const Snapshot& s, float* xyz, double scale) {
  for (const SnapshotParticle& p : s.particles) {
    const Vec2* o = s.outline(static_cast<std::size_t>(&p - s.particles.data()));
    float* d = xyz + 3 * static_cast<std::size_t>(p.outline_begin);
    for (std::uint32_t k = 0; k < p.outline_count; ++k) {
      const Vec2 q = p.position + scale * (o[k] - p.position);
      write_point(d, q.x(), q.y());
    }
  }
}

void write_particle_colours(const Snapshot& s, unsigned char* rgb, const std::vector<Rgb8>& colour) {
  for (std::size_t k = 0; k < s.count(); ++k) {
    const SnapshotParticle& p = s.particles[k];
    for (std::uint32_t i = 0; i < p.outline_count; ++i) set_rgb(rgb + 3 * (p.outline_begin + i), colour[k]);
  }
}

}  // namespace granbend::render
