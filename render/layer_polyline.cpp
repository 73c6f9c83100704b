#include "render/layer_polyline.hpp"

#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "render/layer_mesh.hpp"

namespace granbend::render {

namespace {

// Pairs of dash ends along the closed polyline `pts` (dash and gap in world units); the dash
// pattern runs on across the corners.
std::vector<Vec2> dashes(const std::vector<Vec2>& pts, double dash, double gap) {
  std::vector<Vec2> seg;
  const std::size_t n = pts.size();
  double phase = 0.0;  // distance into the current dash+gap period
  const double period = dash + gap;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 a = pts[k], b = pts[(k + 1) % n];
    const double len = (b - a).norm();
    if (len <= 0.0) continue;
    const Vec2 u = (b - a) / len;
    double t = 0.0;
    while (t < len) {
      if (phase < dash) {
        const double step = std::min(dash - phase, len - t);
        seg.push_back(a + t * u);
        seg.push_back(a + (t + step) * u);
        t += step;
        phase += step;
      } else {
        const double step = std::min(period - phase, len - t);
        t += step;
        phase += step;
      }
      if (phase >= period) phase = 0.0;
    }
  }
  return seg;
}

class ClosedPolylineLayer final : public SceneLayer {
 public:
  ClosedPolylineLayer(Layer id, vtkRenderer& r, PolylineStyle style,
                      std::function<bool(const Snapshot&, const SceneOptions&)> wanted,
                      std::function<std::vector<Vec2>(const Snapshot&)> polygon)
      : SceneLayer(id, r), style_(std::move(style)), wanted_(std::move(wanted)), polygon_(std::move(polygon)) {}

  bool wanted(const Snapshot& s, const SceneOptions& o) const override { return wanted_(s, o); }
  int key_rank() const override { return style_.key_rank; }

  void prepare(const Snapshot&, const SceneOptions&, KeyList& keys) override {
    keys.shared("boundaries").entries.push_back(
        {style_.dashed ? SwatchStyle::Dashed : SwatchStyle::Line, style_.colour, style_.key_label});
  }

  void update(const Snapshot& s, const SceneOptions&, const LayerFrame& f) override {
    const std::vector<Vec2> pts = polygon_(s);
    if (style_.dashed) {
      dashed(pts, style_.dash_px * f.pixel_scale / f.ppu, style_.gap_px * f.pixel_scale / f.ppu, f.z);
    } else {
      solid(pts, f.z);
    }
    set_actor_colour(line_->actor, style_.colour);
    line_->actor->GetProperty()->SetLineWidth(static_cast<float>(style_.width_px * f.pixel_scale));
  }

  void drop() override { drop_mesh(renderer(), line_); }
  bool built() const override { return line_.has_value(); }
  vtkPolyData* geometry() const override { return line_ ? line_->poly.Get() : nullptr; }

 private:
  void solid(const std::vector<Vec2>& pts, double z) {
    const auto n = static_cast<vtkIdType>(pts.size());
    const bool rebuild = !line_ || line_->points->GetNumberOfPoints() != n;
    if (rebuild) {
      drop();
      auto points = float_points(n);
      vtkNew<vtkCellArray> lines;
      std::vector<vtkIdType> ids(static_cast<std::size_t>(n) + 1);
      for (vtkIdType k = 0; k < n; ++k) ids[static_cast<std::size_t>(k)] = k;
      ids.back() = 0;
      lines->InsertNextCell(n + 1, ids.data());
      line_ = make_mesh(points, nullptr, lines, false, z);
      renderer().AddActor(line_->actor);
    }
    tally(rebuild);
    float* d = line_->xyz();
    for (const Vec2& v : pts) write_point(d, v.x(), v.y());
    line_->modified();
  }

  // Rebuilt when its input changes; otherwise left as it is (and not counted).
  void dashed(const std::vector<Vec2>& pts, double dash, double gap, double z) {
    if (line_ && pts == source_ && std::abs(dash - dash_) <= 1e-9 * dash) return;
    drop();
    const std::vector<Vec2> seg = dashes(pts, dash, gap);
    const auto npts = static_cast<vtkIdType>(seg.size());
    auto points = float_points(npts);
    vtkNew<vtkCellArray> lines;
    lines->AllocateExact(npts / 2, npts);
    for (vtkIdType k = 0; k < npts; ++k) {
      points->SetPoint(k, seg[static_cast<std::size_t>(k)].x(), seg[static_cast<std::size_t>(k)].y(), 0.0);
    }
    for (vtkIdType k = 0; k + 1 < npts; k += 2) {
      const vtkIdType ids[2] = {k, k + 1};
      lines->InsertNextCell(2, ids);
    }
    line_ = make_mesh(points, nullptr, lines, false, z);
    renderer().AddActor(line_->actor);
    source_ = pts;
    dash_ = dash;
    tally(true);
  }

  PolylineStyle style_;
  std::function<bool(const Snapshot&, const SceneOptions&)> wanted_;
  std::function<std::vector<Vec2>(const Snapshot&)> polygon_;
  std::optional<Mesh> line_;
  std::vector<Vec2> source_;  // what the dashes were built from
  double dash_ = 0.0;
};

}  // namespace

std::unique_ptr<SceneLayer> make_closed_polyline_layer(Layer id, vtkRenderer& renderer, PolylineStyle style,
                                                       std::function<bool(const Snapshot&, const SceneOptions&)> wanted,
                                                       std::function<std::vector<Vec2>(const Snapshot&)> polygon) {
  return std::make_unique<ClosedPolylineLayer>(id, renderer, std::move(style), std::move(wanted), std::move(polygon));
}

}  // namespace granbend::render
