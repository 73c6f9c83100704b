// Particles: true outlines, filled, coloured by role or shape (with a legend) or by a scalar
// (with a colour bar), with a thin edge while the particles are large enough on screen.
#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "render/layer.hpp"
#include "render/layer_mesh.hpp"
#include "render/particle_outlines.hpp"

namespace granbend::render {

namespace {

double particle_value(const SnapshotParticle& p, ParticleColouring c, double mean_size) {
  switch (c) {
    case ParticleColouring::Size: return mean_size > 0 ? p.size / mean_size : p.size;
    case ParticleColouring::Rotation: return p.rotation;
    case ParticleColouring::Displacement: return p.displacement;
    case ParticleColouring::Coordination: return p.coordination;
    case ParticleColouring::MobilisedFriction: return p.mobilised_friction;
    case ParticleColouring::Role:
    case ParticleColouring::Shape: break;
  }
  return 0.0;
}

Rgb8 role_colour(Role r) {
  switch (r) {
    case Role::Interior: return palette::role_interior;
    case Role::Membrane: return palette::role_membrane;
    case Role::Side: return palette::role_side;
    case Role::RveInterior: return palette::role_rve_interior;
    case Role::RvePeripheral: return palette::role_rve_peripheral;
    case Role::Outside: return palette::role_outside;
  }
  return palette::role_interior;
}

Rgb8 shape_colour(ShapeKind k) {
  switch (k) {
    case ShapeKind::Circle: return palette::shape_circle;
    case ShapeKind::Oval: return palette::shape_oval;
    case ShapeKind::Nobby: return palette::shape_nobby;
  }
  return palette::shape_circle;
}

std::string role_label(Role r) {
  switch (r) {
    case Role::Interior: return "interior";
    case Role::Membrane: return "membrane";
    case Role::Side: return "side (Eqs. 1-2)";
    case Role::RveInterior: return "RVE interior";
    case Role::RvePeripheral: return "RVE peripheral";
    case Role::Outside: return "outside RVE";
  }
  return "?";
}

// The colour mapping of one scalar: t = (v - lo) / (hi - lo), or diverging about 0.
struct ScalarMapping {
  ColourMap map = ColourMap::Viridis;
  double lo = 0.0, hi = 1.0;
  bool diverging = false;
  Rgb8 operator()(double v) const {
    if (diverging) return map_colour(map, diverging_t(v, hi));
    const double span = hi - lo;
    return map_colour(map, span > 0.0 ? (v - lo) / span : 0.0);
  }
};

class ParticlesLayer final : public SceneLayer {
 public:
  explicit ParticlesLayer(vtkRenderer& r) : SceneLayer(Layer::Particles, r) {}

  bool wanted(const Snapshot& s, const SceneOptions& o) const override { return o.particles && s.count() > 0; }
  int key_rank() const override { return 0; }

  void prepare(const Snapshot& s, const SceneOptions& o, KeyList& keys) override {
    colour_.resize(s.count());
    if (o.colour_by == ParticleColouring::Role || o.colour_by == ParticleColouring::Shape) {
      categorical(s, o.colour_by == ParticleColouring::Role, keys);
    } else {
      scalar(s, o, keys);
    }
  }

  void update(const Snapshot& s, const SceneOptions& o, const LayerFrame& f) override {
    const bool with_edges = o.particle_edges && s.mean_size * f.ppu >= o.particle_edges_min_pixels;
    ParticleTopology topo = topology_of(s);
    const bool same = fills_ && topo == topology_ &&
                      fills_->points->GetNumberOfPoints() == static_cast<vtkIdType>(s.outline_points.size());
    if (!same) {
      drop();
      auto points = float_points(static_cast<vtkIdType>(s.outline_points.size()));
      vtkNew<vtkCellArray> tris;
      vtkNew<vtkCellArray> loops;
      particle_cells(s, tris, loops);
      fills_ = make_mesh(points, tris, nullptr, true, f.z);
      renderer().AddActor(fills_->actor);
      topology_ = std::move(topo);
      edges_ = make_mesh(points, nullptr, loops, false, f.z + 0.5 * kDepthStep);
    }
    tally(!same);
    write_outlines(s, fills_->xyz(), 1.0);
    write_particle_colours(s, fills_->colours->GetPointer(0), colour_);
    fills_->modified();
    edges_->poly->Modified();
    // The edges are part of the particle layer; shown or not without rebuilding it.
    if (with_edges && !renderer().HasViewProp(edges_->actor)) renderer().AddActor(edges_->actor);
    if (!with_edges && renderer().HasViewProp(edges_->actor)) renderer().RemoveActor(edges_->actor);
    set_actor_colour(edges_->actor, palette::particle_edge);
    edges_->actor->GetProperty()->SetLineWidth(1.0f);
  }

  void drop() override {
    drop_mesh(renderer(), fills_);
    drop_mesh(renderer(), edges_);
  }
  bool built() const override { return fills_.has_value(); }
  vtkPolyData* geometry() const override { return fills_ ? fills_->poly.Get() : nullptr; }

 private:
  void categorical(const Snapshot& s, bool by_role, KeyList& keys) {
    std::array<bool, kRoleCount> seen{};
    std::array<bool, 3> kinds{};
    for (std::size_t k = 0; k < s.count(); ++k) {
      const SnapshotParticle& p = s.particles[k];
      colour_[k] = by_role ? role_colour(p.role) : shape_colour(p.kind);
      seen[static_cast<int>(p.role)] = true;
      kinds[static_cast<int>(p.kind)] = true;
    }
    KeyBlock& b = keys.add(by_role ? "particles" : "shape");
    if (by_role) {
      for (Role r : {Role::Interior, Role::Membrane, Role::Side, Role::RveInterior, Role::RvePeripheral, Role::Outside}) {
        if (seen[static_cast<int>(r)]) b.entries.push_back({SwatchStyle::Fill, role_colour(r), role_label(r)});
      }
    } else {
      for (ShapeKind k : {ShapeKind::Circle, ShapeKind::Oval, ShapeKind::Nobby}) {
        if (kinds[static_cast<int>(k)]) b.entries.push_back({SwatchStyle::Fill, shape_colour(k), std::string(granbend::to_string(k))});
      }
    }
  }

  void scalar(const Snapshot& s, const SceneOptions& o, KeyList& keys) {
    std::vector<double> v(s.count());
    for (std::size_t k = 0; k < s.count(); ++k) v[k] = particle_value(s.particles[k], o.colour_by, s.mean_size);
    ScalarMapping m;
    if (o.colour_by == ParticleColouring::Rotation) {
      m.map = ColourMap::CoolWarm;
      m.diverging = true;
      const double r = o.scalar_min < o.scalar_max ? std::max(std::abs(o.scalar_min), std::abs(o.scalar_max))
                                                   : percentile_abs(v, 0.95);
      m.hi = r > 0.0 ? r : 1e-12;
      m.lo = -m.hi;
    } else if (o.scalar_min < o.scalar_max) {
      m.lo = o.scalar_min;
      m.hi = o.scalar_max;
    } else if (o.colour_by == ParticleColouring::MobilisedFriction) {
      m.lo = 0.0;
      m.hi = 1.0;
    } else {
      const auto [mn, mx] = std::minmax_element(v.begin(), v.end());
      m.lo = o.colour_by == ParticleColouring::Size ? *mn : std::min(0.0, *mn);
      m.hi = *mx;
    }
    for (std::size_t k = 0; k < s.count(); ++k) colour_[k] = m(v[k]);
    std::string title;
    switch (o.colour_by) {
      case ParticleColouring::Size: title = "size / mean"; break;
      case ParticleColouring::Rotation: title = "rotation [rad]"; break;
      case ParticleColouring::Displacement: title = "displacement"; break;
      case ParticleColouring::Coordination: title = "contacts"; break;
      case ParticleColouring::MobilisedFriction: title = "mobilised friction"; break;
      default: break;
    }
    KeyBlock& b = keys.add(title);
    b.bar = m.map;
    b.lo = m.lo;
    b.hi = m.hi;
    b.diverging = m.diverging;
  }

  std::vector<Rgb8> colour_;  // per particle, from prepare()
  std::optional<Mesh> fills_, edges_;  // the edges share the fills' points
  ParticleTopology topology_;
};

}  // namespace

std::unique_ptr<SceneLayer> make_particles_layer(vtkRenderer& renderer) { return std::make_unique<ParticlesLayer>(renderer); }

}  // namespace granbend::render
