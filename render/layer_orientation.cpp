// Orientation marks: a line from each centre to its outline along the body x axis, so that the
// turning of non-circular particles (and of circles, which look the same at every angle) shows.
#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>

#include <cmath>
#include <optional>

#include "render/layer.hpp"
#include "render/layer_mesh.hpp"

namespace granbend::render {

namespace {

class OrientationLayer final : public SceneLayer {
 public:
  explicit OrientationLayer(vtkRenderer& r) : SceneLayer(Layer::Orientation, r) {}

  bool wanted(const Snapshot& s, const SceneOptions& o) const override { return o.orientation && s.count() > 0; }

  void update(const Snapshot& s, const SceneOptions&, const LayerFrame& f) override {
    const std::size_t n = s.count();
    const bool rebuild = !marks_ || count_ != n;
    if (rebuild) {
      drop();
      auto points = float_points(static_cast<vtkIdType>(2 * n));
      vtkNew<vtkCellArray> lines;
      lines->AllocateExact(static_cast<vtkIdType>(n), static_cast<vtkIdType>(2 * n));
      for (std::size_t k = 0; k < n; ++k) {
        const vtkIdType ids[2] = {static_cast<vtkIdType>(2 * k), static_cast<vtkIdType>(2 * k + 1)};
        lines->InsertNextCell(2, ids);
      }
      marks_ = make_mesh(points, nullptr, lines, false, f.z);
      renderer().AddActor(marks_->actor);
      count_ = n;
    }
    tally(rebuild);
    float* d = marks_->xyz();
    for (const SnapshotParticle& p : s.particles) {
      const double reach = s.templates[p.shape].x_reach * p.size;
      const Vec2 tip = p.position + reach * Vec2(std::cos(p.angle), std::sin(p.angle));
      write_point(d, p.position.x(), p.position.y());
      write_point(d, tip.x(), tip.y());
    }
    marks_->modified();
    set_actor_colour(marks_->actor, palette::orientation);
    marks_->actor->GetProperty()->SetLineWidth(static_cast<float>(1.5 * f.pixel_scale));
  }

  void drop() override { drop_mesh(renderer(), marks_); }
  bool built() const override { return marks_.has_value(); }
  vtkPolyData* geometry() const override { return marks_ ? marks_->poly.Get() : nullptr; }

 private:
  std::optional<Mesh> marks_;
  std::size_t count_ = 0;
};

}  // namespace

std::unique_ptr<SceneLayer> make_orientation_layer(vtkRenderer& renderer) {
  return std::make_unique<OrientationLayer>(renderer);
}

}  // namespace granbend::render
