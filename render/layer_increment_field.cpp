// The incremental displacement and rotation field (Snapshot::increment): a probe's increment or a
// mode of the stiffness matrix. Per particle an arrow from its centre along its displacement,
// scaled so that the 95th percentile of |du| (increment_quantile) is increment_arrow_length mean
// particle sizes, the few longer ones cut at increment_arrow_max (the key says what one mean size
// of arrow is worth), over a small disk at the centre coloured by its rotation on the diverging
// map. A percentile rather than the largest: a probe's few loose membrane particles at the
// corners move several times more than the rest (largest |du| 2.6e-3, 95th percentile 6.8e-4 in
// a relaxed bending probe of 256 circles), and a stability mode often has one particle rolling
// far more than its neighbours; scaled by the largest, every interior arrow was a dot. The disk rather than an arc: a sense and a size of turn still read on the
// 10-pixel particles of a 4096-particle frame, where an arc would be a smudge, it has a colour
// bar to read magnitudes from, and it leaves the particle's own fill (role, or the rotation
// layer's core) visible around it.
#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkRenderer.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "render/layer.hpp"
#include "render/layer_mesh.hpp"
#include "render/text_metrics.hpp"

namespace granbend::render {

namespace {

constexpr int kDiskSides = 16;
constexpr vtkIdType kDiskPoints = kDiskSides + 1;  // centre and rim
constexpr vtkIdType kArrowPoints = 7;              // shaft quad and head triangle
constexpr double kDiskRadius = 0.2;                // of the particle's size

double displacement_quantile(const IncrementField& f, double q) {
  std::vector<double> norms;
  norms.reserve(f.count());
  for (const Vec2& u : f.displacement) norms.push_back(u.norm());
  return percentile_abs(std::move(norms), q);
}

class IncrementFieldLayer final : public SceneLayer {
 public:
  explicit IncrementFieldLayer(vtkRenderer& r) : SceneLayer(Layer::IncrementField, r) {}

  bool wanted(const Snapshot& s, const SceneOptions& o) const override {
    return o.increment_field && s.count() > 0 && s.increment && s.increment->count() == s.count() &&
           s.increment->rotation.size() == s.count();
  }
  int key_rank() const override { return 30; }

  void prepare(const Snapshot& s, const SceneOptions& o, KeyList& keys) override {
    const IncrementField& f = *s.increment;
    double r = o.increment_rotation_range > 0.0 ? o.increment_rotation_range : percentile_abs(f.rotation, 0.95);
    if (!(r > 0.0)) r = 1e-12;
    colour_.resize(s.count());
    for (std::size_t k = 0; k < s.count(); ++k) colour_[k] = map_colour(ColourMap::CoolWarm, diverging_t(f.rotation[k], r));
    const double reference = displacement_quantile(f, o.increment_quantile);
    const double length = std::max(o.increment_arrow_length, 1e-6) * s.mean_size;  // of the reference arrow
    scale_ = reference > 0.0 ? length / reference : 0.0;
    longest_ = std::max(o.increment_arrow_max, o.increment_arrow_length) * s.mean_size;
    // What an arrow one mean particle size long stands for.
    const double per_size = scale_ > 0.0 ? s.mean_size / scale_ : 0.0;
    KeyBlock& arrows = keys.add(f.label.empty() ? std::string("increment") : f.label);
    arrows.entries.push_back({SwatchStyle::Arrow, palette::increment_arrow, "1 D arrow = " + format_number(per_size)});
    KeyBlock& turns = keys.add("disks: rotation [rad]");
    turns.bar = ColourMap::CoolWarm;
    turns.lo = -r;
    turns.hi = r;
    turns.diverging = true;
  }

  void grow_bounds(const Snapshot& s, Box& b) const override {
    if (b.empty()) return;  // nothing to grow (the camera fit makes a box of its own)
    for (std::size_t k = 0; k < s.count(); ++k) {
      const Vec2 tip = s.particles[k].position + arrow(s.increment->displacement[k]);
      b = {std::min(b.x0, tip.x()), std::min(b.y0, tip.y()), std::max(b.x1, tip.x()), std::max(b.y1, tip.y())};
    }
  }

  void update(const Snapshot& s, const SceneOptions&, const LayerFrame& f) override {
    const auto n = static_cast<vtkIdType>(s.count());
    const bool rebuild = !disks_ || count_ != n;
    if (rebuild) build(n, f.z);
    tally(rebuild);
    write_disks(s);
    write_arrows(s, f.ppu);
  }

  void drop() override {
    drop_mesh(renderer(), disks_);
    drop_mesh(renderer(), arrows_);
  }
  bool built() const override { return arrows_.has_value(); }
  vtkPolyData* geometry() const override { return arrows_ ? arrows_->poly.Get() : nullptr; }

 private:
  // The arrow of a displacement: scaled, cut at longest_; zero when it cannot be drawn.
  Vec2 arrow(const Vec2& du) const {
    const Vec2 u = scale_ * du;
    const double len = u.norm();
    if (!(len > 0.0) || !std::isfinite(len)) return Vec2::Zero();
    return len > longest_ ? Vec2(u * (longest_ / len)) : u;
  }

  // The connectivity depends only on the particle count.
  void build(vtkIdType n, double z) {
    drop();
    vtkNew<vtkCellArray> fans;
    fans->AllocateExact(n * kDiskSides, 3 * n * kDiskSides);
    for (vtkIdType k = 0; k < n; ++k) {
      const vtkIdType c = k * kDiskPoints;
      for (vtkIdType i = 0; i < kDiskSides; ++i) {
        const vtkIdType tri[3] = {c, c + 1 + i, c + 1 + (i + 1) % kDiskSides};
        fans->InsertNextCell(3, tri);
      }
    }
    disks_ = make_mesh(float_points(n * kDiskPoints), fans, nullptr, true, z);
    vtkNew<vtkCellArray> tris;
    tris->AllocateExact(3 * n, 9 * n);
    for (vtkIdType k = 0; k < n; ++k) {
      const vtkIdType a = k * kArrowPoints;
      const vtkIdType t[3][3] = {{a, a + 1, a + 2}, {a, a + 2, a + 3}, {a + 4, a + 5, a + 6}};
      for (const auto& tri : t) tris->InsertNextCell(3, tri);
    }
    arrows_ = make_mesh(float_points(n * kArrowPoints), tris, nullptr, false, z + 0.5 * kDepthStep);
    set_actor_colour(arrows_->actor, palette::increment_arrow);
    renderer().AddActor(disks_->actor);
    renderer().AddActor(arrows_->actor);
    count_ = n;
  }

  void write_disks(const Snapshot& s) {
    float* d = disks_->xyz();
    unsigned char* rgb = disks_->colours->GetPointer(0);
    for (std::size_t k = 0; k < s.count(); ++k) {
      const SnapshotParticle& p = s.particles[k];
      const double radius = kDiskRadius * p.size;
      write_point(d, p.position.x(), p.position.y());
      for (int i = 0; i < kDiskSides; ++i) {
        const double a = 2.0 * kPi * i / kDiskSides;
        write_point(d, p.position.x() + radius * std::cos(a), p.position.y() + radius * std::sin(a));
      }
      for (vtkIdType i = 0; i < kDiskPoints; ++i, rgb += 3) set_rgb(rgb, colour_[k]);
    }
    disks_->modified();
  }

  // An arrow from the centre: the shaft `w` wide on each side (0.03 D, at least 0.75 px), a head
  // 6 w long and 3 w wide on each side; an arrow shorter than its head is a head scaled down.
  void write_arrows(const Snapshot& s, double ppu) {
    const double w = std::max(0.03 * s.mean_size, 0.75 / ppu);
    float* d = arrows_->xyz();
    for (std::size_t k = 0; k < s.count(); ++k) {
      const Vec2 c = s.particles[k].position;
      const Vec2 u = arrow(s.increment->displacement[k]);
      const double len = u.norm();
      if (!(len > 0.0)) {  // nothing to draw: all points at the centre
        for (vtkIdType i = 0; i < kArrowPoints; ++i) write_point(d, c.x(), c.y());
        continue;
      }
      const Vec2 dir = u / len, side = perp(dir);
      const double head = std::min(6.0 * w, len);
      const double shrink = head / (6.0 * w);
      const double shaft = shrink * w, head_half = 3.0 * w * shrink;
      const Vec2 neck = c + (len - head) * dir, tip = c + u;
      for (const Vec2& q : {Vec2(c - shaft * side), Vec2(neck - shaft * side), Vec2(neck + shaft * side), Vec2(c + shaft * side),
                            Vec2(neck - head_half * side), Vec2(tip), Vec2(neck + head_half * side)}) {
        write_point(d, q.x(), q.y());
      }
    }
    arrows_->modified();
  }

  std::vector<Rgb8> colour_;  // per particle: its rotation
  double scale_ = 0.0;        // arrow length per unit displacement
  double longest_ = 0.0;      // arrows are cut at this length
  std::optional<Mesh> disks_, arrows_;
  vtkIdType count_ = 0;
};

}  // namespace

std::unique_ptr<SceneLayer> make_increment_field_layer(vtkRenderer& renderer) {
  return std::make_unique<IncrementFieldLayer>(renderer);
}

}  // namespace granbend::render
