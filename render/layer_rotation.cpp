// Rotation since the snapshot's reference: the inner part of each outline (a linear fraction
// rotation_core of it) coloured on a diverging map centred on 0, so that the particle's own fill
// still shows around it. Built only when the snapshot has a reference.
#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkRenderer.h>

#include <algorithm>
#include <optional>

#include "render/layer.hpp"
#include "render/layer_mesh.hpp"
#include "render/particle_outlines.hpp"

namespace granbend::render {

namespace {

class RotationLayer final : public SceneLayer {
 public:
  explicit RotationLayer(vtkRenderer& r) : SceneLayer(Layer::Rotation, r) {}

  bool wanted(const Snapshot& s, const SceneOptions& o) const override {
    return o.rotation && s.count() > 0 && s.has_reference;
  }
  int key_rank() const override { return 10; }

  void prepare(const Snapshot& s, const SceneOptions& o, KeyList& keys) override {
    std::vector<double> v(s.count());
    for (std::size_t k = 0; k < s.count(); ++k) v[k] = s.particles[k].rotation;
    double r = o.rotation_range > 0.0 ? o.rotation_range : percentile_abs(v, 0.95);
    if (!(r > 0.0)) r = 1e-12;
    colour_.resize(s.count());
    for (std::size_t k = 0; k < s.count(); ++k) colour_[k] = map_colour(ColourMap::CoolWarm, diverging_t(v[k], r));
    KeyBlock& b = keys.add("rotation [rad]");
    b.bar = ColourMap::CoolWarm;
    b.lo = -r;
    b.hi = r;
    b.diverging = true;
  }

  void update(const Snapshot& s, const SceneOptions& o, const LayerFrame& f) override {
    ParticleTopology topo = topology_of(s);
    const bool same = cores_ && topo == topology_ &&
                      cores_->points->GetNumberOfPoints() == static_cast<vtkIdType>(s.outline_points.size());
    if (!same) {
      drop();
      auto points = float_points(static_cast<vtkIdType>(s.outline_points.size()));
      vtkNew<vtkCellArray> tris;
      particle_cells(s, tris, nullptr);
      cores_ = make_mesh(points, tris, nullptr, true, f.z);
      renderer().AddActor(cores_->actor);
      topology_ = std::move(topo);
    }
    tally(!same);
    write_outlines(s, cores_->xyz(), std::clamp(o.rotation_core, 0.05, 1.0));
    write_particle_colours(s, cores_->colours->GetPointer(0), colour_);
    cores_->modified();
  }

  void drop() override { drop_mesh(renderer(), cores_); }
  bool built() const override { return cores_.has_value(); }
  vtkPolyData* geometry() const override { return cores_ ? cores_->poly.Get() : nullptr; }

 private:
  std::vector<Rgb8> colour_;
  std::optional<Mesh> cores_;
  ParticleTopology topology_;
};

}  // namespace

std::unique_ptr<SceneLayer> make_rotation_layer(vtkRenderer& renderer) { return std::make_unique<RotationLayer>(renderer); }

}  // namespace granbend::render
