// Force chains: one band per contact with fn above the threshold, width proportional to
// fn / mean fn (within [1.2 px, force_width_max]) and coloured by fn / max fn; a sliding contact
// gets a square at its contact point on top. Bands of nobbies run through the contact point (a
// centre-to-centre line can leave both bodies); a contact across a periodic edge is drawn as one
// half at each particle.
#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkRenderer.h>

#include <algorithm>
#include <cstdint>
#include <optional>

#include "render/layer.hpp"
#include "render/layer_mesh.hpp"

namespace granbend::render {

namespace {

struct Band {
  Vec2 p0, p1;
};

// The band's pieces; at the contact point of a band bent through it, both pieces reach `half`
// beyond it, so that they join without a notch. A wrapped contact: one half at each particle.
void contact_bands(const SnapshotContact& c, double half, std::vector<Band>& out) {
  out.clear();
  auto past = [half](const Vec2& from, const Vec2& to) {
    const Vec2 d = to - from;
    const double len = d.norm();
    return len > 1e-12 ? Vec2(to + d * (half / len)) : to;
  };
  if (c.wrapped()) {  // each half at its own particle
    out.push_back({c.a, c.point});
    out.push_back({c.b + c.image_offset, c.point + c.image_offset});
  } else if (c.via_point) {
    out.push_back({c.a, past(c.a, c.point)});
    out.push_back({past(c.b, c.point), c.b});
  } else {
    out.push_back({c.a, c.b});
  }
}

// A band's quad, `half` wide on each side, at d (xyz) and rgb; both advance.
void band_quad(const Band& b, double half, const Rgb8& colour, float*& d, unsigned char*& rgb, float z = 0.0f) {
  Vec2 dir = b.p1 - b.p0;
  const double len = dir.norm();
  dir = len > 1e-12 ? Vec2(dir / len) : Vec2(1.0, 0.0);
  const Vec2 side = half * perp(dir);
  const Vec2 q[4] = {b.p0 - side, b.p1 - side, b.p1 + side, b.p0 + side};
  for (const Vec2& v : q) {
    write_point(d, v.x(), v.y(), z);
    set_rgb(rgb, colour);
    rgb += 3;
  }
}

bool shown(const SnapshotContact& c, double threshold) { return c.fn > 0.0 && c.fn >= threshold; }

class ForceChainsLayer final : public SceneLayer {
 public:
  explicit ForceChainsLayer(vtkRenderer& r) : SceneLayer(Layer::ForceChains, r) {}

  bool wanted(const Snapshot& s, const SceneOptions& o) const override {
    if (!o.force_chains) return false;
    const double threshold = o.force_threshold * s.mean_fn;
    return std::any_of(s.contacts.begin(), s.contacts.end(), [&](const SnapshotContact& c) { return shown(c, threshold); });
  }
  int key_rank() const override { return 20; }

  void prepare(const Snapshot& s, const SceneOptions& o, KeyList& keys) override {
    KeyBlock& b = keys.add("normal force");
    b.bar = ColourMap::Force;
    b.lo = 0.0;
    b.hi = s.max_fn;
    const bool any_sliding = std::any_of(s.contacts.begin(), s.contacts.end(), [](const SnapshotContact& c) { return c.sliding; });
    if (o.sliding_distinct && any_sliding) b.entries.push_back({SwatchStyle::Fill, palette::sliding_contact, "sliding"});
  }

  void update(const Snapshot& s, const SceneOptions& o, const LayerFrame& f) override;

  void drop() override {
    drop_mesh(renderer(), forces_);
    topology_valid_ = false;
  }
  bool built() const override { return forces_.has_value(); }
  vtkPolyData* geometry() const override { return forces_ ? forces_->poly.Get() : nullptr; }

 private:
  std::optional<Mesh> forces_;
  std::vector<std::uint64_t> topology_;  // the visible contacts of the last update
  bool topology_valid_ = false;
  std::size_t cells_ = 0;                // bands the index list was written for
};

void ForceChainsLayer::update(const Snapshot& s, const SceneOptions& o, const LayerFrame& f) {
  const double threshold = o.force_threshold * s.mean_fn;
  std::vector<std::uint32_t> visible;
  std::vector<std::uint64_t> topo;
  visible.reserve(s.contacts.size());
  topo.reserve(s.contacts.size());
  for (std::uint32_t k = 0; k < s.contacts.size(); ++k) {
    const SnapshotContact& c = s.contacts[k];
    if (!shown(c, threshold)) continue;
    visible.push_back(k);
    topo.push_back(std::uint64_t{c.i} << 34 | std::uint64_t{c.j} << 2 | std::uint64_t{c.via_point} << 1 |
                   std::uint64_t{c.wrapped()});
    if (o.sliding_distinct && c.sliding) topo.push_back(std::uint64_t{1} << 63 | k);
  }
  // Sliding contacts keep their band coloured by force and get a square at the contact point
  // on top: drawn in the sliding colour instead, a stage where most contacts slide (the packing
  // before friction was on: issue 14) lost its force network.
  std::vector<std::uint32_t> sliding;
  std::vector<Band> bands;
  std::size_t nbands = 0;
  for (std::uint32_t k : visible) {
    contact_bands(s.contacts[k], 0.0, bands);
    nbands += bands.size();
    if (o.sliding_distinct && s.contacts[k].sliding) sliding.push_back(k);
  }
  nbands += sliding.size();
  // Two triangles per band; the connectivity depends only on the number of bands. A new set of
  // contacts (every check of a packing or a relaxation) rewrites the arrays of the existing
  // polydata in place: no new actor, mapper or buffers, only a new index list when the count
  // changes.
  const auto npoints = static_cast<vtkIdType>(4 * nbands);
  if (!forces_) {
    forces_ = make_mesh(float_points(npoints), vtkNew<vtkCellArray>(), nullptr, true, f.z);
    cells_ = 0;
    renderer().AddActor(forces_->actor);
  }
  const bool rebuilt = !topology_valid_ || topo != topology_;
  if (rebuilt) {
    topology_ = std::move(topo);
    topology_valid_ = true;
  }
  tally(rebuilt);
  if (forces_->points->GetNumberOfPoints() != npoints) {
    forces_->points->SetNumberOfPoints(npoints);
    forces_->colours->SetNumberOfTuples(npoints);
  }
  if (cells_ != nbands) {
    vtkCellArray* quads = forces_->poly->GetPolys();
    quads->Initialize();
    quads->AllocateExact(static_cast<vtkIdType>(2 * nbands), static_cast<vtkIdType>(6 * nbands));
    for (vtkIdType b = 0; b < static_cast<vtkIdType>(nbands); ++b) {
      const vtkIdType t0[3] = {4 * b, 4 * b + 1, 4 * b + 2};
      const vtkIdType t1[3] = {4 * b, 4 * b + 2, 4 * b + 3};
      quads->InsertNextCell(3, t0);
      quads->InsertNextCell(3, t1);
    }
    quads->Modified();
    cells_ = nbands;
  }
  const double base = o.force_width * s.mean_size;
  const double widest = std::max(o.force_width_max * s.mean_size, 1.0 / f.ppu);
  const double thinnest = 1.2 / f.ppu;
  float* d = forces_->xyz();
  unsigned char* rgb = forces_->colours->GetPointer(0);
  for (std::uint32_t k : visible) {
    const SnapshotContact& c = s.contacts[k];
    const double rel = s.mean_fn > 0.0 ? c.fn / s.mean_fn : 1.0;
    const double half = 0.5 * std::clamp(base * rel, thinnest, widest);
    const Rgb8 colour = map_colour(ColourMap::Force, s.max_fn > 0.0 ? c.fn / s.max_fn : 1.0);
    contact_bands(c, half, bands);
    for (const Band& b : bands) band_quad(b, half, colour, d, rgb);
  }
  for (std::uint32_t k : sliding) {  // after the bands: drawn over them
    const SnapshotContact& c = s.contacts[k];
    const double rel = s.mean_fn > 0.0 ? c.fn / s.mean_fn : 1.0;
    const double half = std::clamp(1.3 * 0.5 * std::clamp(base * rel, thinnest, widest), 2.0 / f.ppu, 0.12 * s.mean_size);
    // Above the bands (same mesh, same depth would leave the square under them), below the
    // next layer.
    band_quad({c.point - half * c.normal, c.point + half * c.normal}, half, palette::sliding_contact, d, rgb, 0.02f);
  }
  forces_->modified();
}

}  // namespace

std::unique_ptr<SceneLayer> make_force_chains_layer(vtkRenderer& renderer) {
  return std::make_unique<ForceChainsLayer>(renderer);
}

}  // namespace granbend::render
