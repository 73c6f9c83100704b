#include "render/synthetic_scene.hpp"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "render/layer_mesh.hpp"

namespace granbend::render {

namespace {

vtkSmartPointer<vtkActor> flat_actor(vtkPolyData* poly) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  mapper->SetColorModeToDirectScalars();
  mapper->SetScalarModeToUseCellData();
  mapper->ScalarVisibilityOn();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->LightingOff();  // colours exactly as given
  return actor;
}

void set_colour(vtkUnsignedCharArray* colours, vtkIdType i, Rgb8 c) {
  unsigned char* p = colours->GetPointer(3 * i);
  p[0] = c.r;
  p[1] = c.g;
  p[2] = c.b;
}

// splitmix64: the same numbers with every standard library.
struct Random {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53;
  }
  Rgb8 colour() {
    const std::uint64_t v = next();
    // Keep clear of pure red so that the marker disk stays the only (255, 0, 0) object.
    return {static_cast<std::uint8_t>(40 + (v & 0xFF) % 200), static_cast<std::uint8_t>(40 + ((v >> 8) & 0xFF) % 216),
            static_cast<std::uint8_t>(40 + ((v >> 16) & 0xFF) % 216)};
  }
};

}  // namespace

vtkSmartPointer<vtkActor> make_disks_actor(std::span<const Disk> disks, int sides, double z) {
  if (sides < 3) throw std::invalid_argument("make_disks_actor: sides must be at least 3");
  const auto n = static_cast<vtkIdType>(disks.size());
  vtkNew<vtkPoints> points;
  points->SetDataTypeToFloat();
  points->SetNumberOfPoints(n * sides);
  vtkNew<vtkCellArray> polys;
  polys->AllocateExact(n, n * sides);
  auto colours = colour_array(n);
  std::vector<double> cs(static_cast<std::size_t>(sides)), sn(static_cast<std::size_t>(sides));
  for (int k = 0; k < sides; ++k) {
    const double a = 2.0 * std::numbers::pi * k / sides;
    cs[static_cast<std::size_t>(k)] = std::cos(a);
    sn[static_cast<std::size_t>(k)] = std::sin(a);
  }
  std::vector<vtkIdType> ids(static_cast<std::size_t>(sides));
  for (vtkIdType i = 0; i < n; ++i) {
    const Disk& d = disks[static_cast<std::size_t>(i)];
    for (int k = 0; k < sides; ++k) {
      const vtkIdType id = i * sides + k;
      points->SetPoint(id, d.x + d.radius * cs[static_cast<std::size_t>(k)],
                       d.y + d.radius * sn[static_cast<std::size_t>(k)], z);
      ids[static_cast<std::size_t>(k)] = id;
    }
    polys->InsertNextCell(sides, ids.data());
    set_colour(colours, i, d.colour);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetPolys(polys);
  poly->GetCellData()->SetScalars(colours);
  return flat_actor(poly);
}

vtkSmartPointer<vtkActor> make_segments_actor(std::span<const Segment> segments, float line_width,
                                              double z) {
  const auto n = static_cast<vtkIdType>(segments.size());
  vtkNew<vtkPoints> points;
  points->SetDataTypeToFloat();
  points->SetNumberOfPoints(2 * n);
  vtkNew<vtkCellArray> lines;
  lines->AllocateExact(n, 2 * n);
  auto colours = colour_array(n);
  for (vtkIdType i = 0; i < n; ++i) {
    const Segment& s = segments[static_cast<std::size_t>(i)];
    points->SetPoint(2 * i, s.x0, s.y0, z);
    points->SetPoint(2 * i + 1, s.x1, s.y1, z);
    const vtkIdType ids[2] = {2 * i, 2 * i + 1};
    lines->InsertNextCell(2, ids);
    set_colour(colours, i, s.colour);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetLines(lines);
  poly->GetCellData()->SetScalars(colours);
  auto actor = flat_actor(poly);
  actor->GetProperty()->SetLineWidth(line_width);
  return actor;
}

void set_world_camera(vtkRenderer& renderer, double x0, double y0, double x1, double y1) {
  vtkCamera* camera = renderer.GetActiveCamera();
  const double cx = 0.5 * (x0 + x1);
  const double cy = 0.5 * (y0 + y1);
  camera->ParallelProjectionOn();
  camera->SetFocalPoint(cx, cy, 0.0);
  camera->SetPosition(cx, cy, 10.0);
  camera->SetViewUp(0.0, 1.0, 0.0);
  camera->SetParallelScale(0.5 * (y1 - y0));
  camera->SetClippingRange(5.0, 15.0);  // z in [-5, 5]
}

vtkSmartPointer<vtkRenderer> make_synthetic_scene(const SyntheticSceneOptions& o) {
  Random rng{o.seed};
  const double w = o.world_size;

  std::vector<Disk> disks(static_cast<std::size_t>(std::max(o.disks, 0)));
  for (Disk& d : disks) {
    d.radius = rng.uniform(o.disk_radius_min, o.disk_radius_max) * w;
    d.x = rng.uniform(0.0, w);
    d.y = rng.uniform(0.0, w);
    d.colour = rng.colour();
  }
  std::vector<Segment> segments(static_cast<std::size_t>(std::max(o.segments, 0)));
  for (Segment& s : segments) {
    s.x0 = rng.uniform(0.0, w);
    s.y0 = rng.uniform(0.0, w);
    s.x1 = s.x0 + rng.uniform(-o.segment_extent, o.segment_extent) * w;
    s.y1 = s.y0 + rng.uniform(-o.segment_extent, o.segment_extent) * w;
    s.colour = rng.colour();
  }

  auto renderer = vtkSmartPointer<vtkRenderer>::New();
  renderer->SetBackground(o.background.r / 255.0, o.background.g / 255.0, o.background.b / 255.0);
  if (!disks.empty()) renderer->AddActor(make_disks_actor(disks, o.disk_sides, 0.0));
  if (!segments.empty()) renderer->AddActor(make_segments_actor(segments, o.line_width, 0.5));
  if (o.marker_disk) {
    const Disk marker{0.5 * w, 0.5 * w, w / 8.0, Rgb8{255, 0, 0}};
    renderer->AddActor(make_disks_actor(std::span(&marker, 1), 64, 1.0));
  }
  if (!o.text.empty()) {
    vtkNew<vtkTextActor> text;
    text->SetInput(o.text.c_str());
    text->SetPosition(8, 8);  // display pixels from the bottom left
    vtkTextProperty* tp = text->GetTextProperty();
    tp->SetFontSize(24);
    tp->SetColor(1.0, 1.0, 0.0);
    tp->BoldOn();
    renderer->AddActor2D(text);
  }
  set_world_camera(*renderer, 0.0, 0.0, w, w);
  return renderer;
}

}  // namespace granbend::render
