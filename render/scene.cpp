#include "render/scene.hpp"

#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkFloatArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataMapper2D.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkTextRenderer.h>
#include <vtkNew.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

namespace granbend::render {

std::string_view to_string(Layer layer) {
  switch (layer) {
    case Layer::Particles: return "particles";
    case Layer::Rotation: return "rotation";
    case Layer::Orientation: return "orientation";
    case Layer::ForceChains: return "force chains";
    case Layer::FlexibleChain: return "flexible boundary";
    case Layer::PeriodicCell: return "periodic cell";
    case Layer::RveEncompassing: return "RVE encompassing";
    case Layer::RveThroughCentres: return "RVE through centres";
    case Layer::Text: return "text";
  }
  return "?";
}

std::string_view to_string(ParticleColouring c) {
  switch (c) {
    case ParticleColouring::Role: return "role";
    case ParticleColouring::Shape: return "shape";
    case ParticleColouring::Size: return "size";
    case ParticleColouring::Rotation: return "rotation";
    case ParticleColouring::Displacement: return "displacement";
    case ParticleColouring::Coordination: return "coordination";
    case ParticleColouring::MobilisedFriction: return "mobilised friction";
  }
  return "?";
}

namespace {

// Depths (camera at z = 10 looking down -z, clipping range 5..15): later layers above.
constexpr double kZFill = 0.0, kZEdges = 0.05, kZRotation = 0.1, kZOrientation = 0.15, kZForce = 0.2,
                 kZChain = 0.3, kZCell = 0.32, kZRveEnc = 0.35, kZRveTc = 0.4;

std::string format_number(double v) {
  char buf[32];
  const double a = std::abs(v);
  if (v == 0.0) return "0";
  if (a < 1e-2 || a >= 1e4) {
    std::snprintf(buf, sizeof buf, "%.2e", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.3g", v);
  }
  return buf;
}

void set_rgb(unsigned char* p, Rgb8 c) {
  p[0] = c.r;
  p[1] = c.g;
  p[2] = c.b;
}

vtkSmartPointer<vtkUnsignedCharArray> colour_array(vtkIdType n) {
  auto a = vtkSmartPointer<vtkUnsignedCharArray>::New();
  a->SetName("colour");
  a->SetNumberOfComponents(3);
  a->SetNumberOfTuples(n);
  return a;
}

// One polydata + mapper + actor in world coordinates, colours per point (direct RGB), unlit.
struct Mesh {
  vtkSmartPointer<vtkPoints> points;
  vtkSmartPointer<vtkUnsignedCharArray> colours;  // null: the actor's colour
  vtkSmartPointer<vtkPolyData> poly;
  vtkSmartPointer<vtkActor> actor;

  float* xyz() { return static_cast<float*>(points->GetVoidPointer(0)); }
  void modified() {
    points->Modified();
    if (colours) colours->Modified();
    poly->Modified();
  }
};

// `points` may be shared with another mesh (the particle edges use the fills' points).
Mesh make_mesh(vtkPoints* points, vtkCellArray* polys, vtkCellArray* lines, bool per_point_colours, double z) {
  Mesh m;
  m.points = points;
  m.poly = vtkSmartPointer<vtkPolyData>::New();
  m.poly->SetPoints(points);
  if (polys != nullptr) m.poly->SetPolys(polys);
  if (lines != nullptr) m.poly->SetLines(lines);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(m.poly);
  if (per_point_colours) {
    m.colours = colour_array(points->GetNumberOfPoints());
    m.poly->GetPointData()->SetScalars(m.colours);
    mapper->SetColorModeToDirectScalars();
    mapper->SetScalarModeToUsePointData();
    mapper->ScalarVisibilityOn();
  } else {
    mapper->ScalarVisibilityOff();
  }
  m.actor = vtkSmartPointer<vtkActor>::New();
  m.actor->SetMapper(mapper);
  m.actor->GetProperty()->LightingOff();
  m.actor->SetPosition(0.0, 0.0, z);
  m.actor->PickableOff();
  return m;
}

vtkSmartPointer<vtkPoints> float_points(vtkIdType n) {
  auto p = vtkSmartPointer<vtkPoints>::New();
  p->SetDataTypeToFloat();
  p->SetNumberOfPoints(n);
  return p;
}

void set_actor_colour(vtkActor* actor, Rgb8 c) {
  actor->GetProperty()->SetColor(c.r / 255.0, c.g / 255.0, c.b / 255.0);
}

// ---- keys (legends and colour bars), in pixels ---------------------------------------------------

enum class SwatchStyle { Fill, Line, Dashed };

struct KeyEntry {
  SwatchStyle style = SwatchStyle::Fill;
  Rgb8 colour;
  std::string label;
};

struct KeyBlock {
  std::string title;
  std::optional<ColourMap> bar;  // a colour bar from lo (bottom) to hi (top)
  double lo = 0.0, hi = 1.0;
  bool diverging = false;        // label the middle as 0
  std::vector<KeyEntry> entries;
};

// Everything the key strip shows; without the numbers, what its layout and actors depend on.
std::string signature(const std::vector<KeyBlock>& blocks, int w, int h, bool with_numbers = true) {
  std::string s = std::to_string(w) + "x" + std::to_string(h) + ";";
  for (const KeyBlock& b : blocks) {
    s += b.title + "|" +
         (b.bar ? std::to_string(static_cast<int>(*b.bar)) + (with_numbers ? format_number(b.lo) + "," + format_number(b.hi) : "")
                : "-");
    for (const KeyEntry& e : b.entries) {
      s += "|" + std::to_string(static_cast<int>(e.style)) + ":" + std::to_string(e.colour.r) + "," +
           std::to_string(e.colour.g) + "," + std::to_string(e.colour.b) + ":" + e.label;
    }
    s += ";";
  }
  return s;
}

// Particle values for a scalar colouring.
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

double percentile_abs(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  for (double& x : v) x = std::abs(x);
  const auto k = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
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

}  // namespace

struct Scene::Impl {
  vtkSmartPointer<vtkRenderer> renderer = vtkSmartPointer<vtkRenderer>::New();
  int width = 800, height = 800;
  double ppu = 1.0;  // pixels per world unit
  std::array<LayerStats, kLayerCount> stats{};
  SceneUpdateTimes times{};

  // Particles (fills + edges share the points) and the rotation cores.
  struct ParticleTopology {
    std::vector<std::uint16_t> shapes;
    std::vector<std::size_t> template_sizes;
    bool operator==(const ParticleTopology&) const = default;
  };
  std::optional<Mesh> fills, edges;
  ParticleTopology fills_topology;
  std::optional<Mesh> cores;
  ParticleTopology cores_topology;
  std::optional<Mesh> marks;  // orientation
  std::size_t marks_count = 0;
  std::optional<Mesh> forces;
  std::vector<std::uint64_t> forces_topology;  // the visible contacts of the last update
  bool forces_built = false;                   // forces_topology is valid
  std::size_t forces_cells = 0;                // bands the index list was written for
  std::optional<Mesh> chain, cell, rve_tc, rve_enc;
  std::vector<Vec2> rve_enc_source;  // what the dashes were built from
  double rve_enc_dash = 0.0;
  vtkSmartPointer<vtkTextActor> text;

  // Keys.
  std::vector<vtkSmartPointer<vtkProp>> key_props;
  std::string key_signature;
  int key_item_count = 0;

  Impl() {
    renderer->SetBackground(1.0, 1.0, 1.0);
    renderer->SetBackgroundAlpha(1.0);
  }

  double pixel_scale() const { return std::max(1.0, std::min(width, height) / 512.0); }
  int font_size() const { return std::clamp(static_cast<int>(std::lround(0.023 * std::min(width, height))), 12, 32); }
  // The key strip's font size and width, chosen by layout_keys() so that the widest label and
  // the whole column fit (shrinking the font down to kMinKeyFont on small frames).
  int key_font = 12;
  int key_width = 150;
  int key_panel_width() const { return key_width; }

  void drop(std::optional<Mesh>& m) {
    if (m) renderer->RemoveActor(m->actor);
    m.reset();
  }

  bool built(Layer l) const {
    switch (l) {
      case Layer::Particles: return fills.has_value();
      case Layer::Rotation: return cores.has_value();
      case Layer::Orientation: return marks.has_value();
      case Layer::ForceChains: return forces.has_value();
      case Layer::FlexibleChain: return chain.has_value();
      case Layer::PeriodicCell: return cell.has_value();
      case Layer::RveEncompassing: return rve_enc.has_value();
      case Layer::RveThroughCentres: return rve_tc.has_value();
      case Layer::Text: return text != nullptr;
    }
    return false;
  }

  vtkPolyData* geometry(Layer l) const {
    auto g = [](const std::optional<Mesh>& m) -> vtkPolyData* { return m ? m->poly.Get() : nullptr; };
    switch (l) {
      case Layer::Particles: return g(fills);
      case Layer::Rotation: return g(cores);
      case Layer::Orientation: return g(marks);
      case Layer::ForceChains: return g(forces);
      case Layer::FlexibleChain: return g(chain);
      case Layer::PeriodicCell: return g(cell);
      case Layer::RveEncompassing: return g(rve_enc);
      case Layer::RveThroughCentres: return g(rve_tc);
      case Layer::Text: return nullptr;
    }
    return nullptr;
  }

  // ---- camera --------------------------------------------------------------------------------

  // ---- key layout ---------------------------------------------------------------------------

  static constexpr int kMinKeyFont = 8;

  // Width of `text` in pixels at font size `size` (FreeType, the renderer's 72 dpi), or an
  // estimate when FreeType cannot tell.
  static double text_width(const std::string& text, int size, bool bold) {
    vtkNew<vtkTextProperty> tp;
    tp->SetFontFamilyToArial();
    tp->SetFontSize(size);
    tp->SetBold(bold);
    int bbox[4] = {0, 0, 0, 0};
    vtkTextRenderer* tr = vtkTextRenderer::GetInstance();
    if (tr != nullptr && tr->GetBoundingBox(tp, text, bbox, 72)) return bbox[1] - bbox[0] + 1;
    return 0.6 * size * static_cast<double>(text.size());
  }

  // Column width and height at font size f (the geometry of update_keys()).
  struct KeyExtent {
    double width = 0.0, height = 0.0;
  };
  static KeyExtent key_extent(const std::vector<KeyBlock>& blocks, int f) {
    KeyExtent e;
    const double row = 1.45 * f, gap = 0.9 * f;
    double inner = 0.0;
    e.height = 0.6 * f;
    for (const KeyBlock& b : blocks) {
      inner = std::max(inner, text_width(b.title, f, true));
      e.height += row + gap + row * static_cast<double>(b.entries.size());
      if (b.bar) {
        e.height += 0.6 * f + 3.0 * f;  // the smallest bar update_keys() draws
        const double labels = std::max({text_width(format_number(b.hi), f, false), text_width(format_number(b.lo), f, false),
                                        text_width(format_number(b.diverging ? 0.0 : 0.5 * (b.lo + b.hi)), f, false)});
        inner = std::max(inner, 1.1 * f + 0.5 * f + labels);
      }
      for (const KeyEntry& k : b.entries) inner = std::max(inner, 0.8 * f * 1.4 + 0.5 * f + text_width(k.label, f, false));
    }
    e.width = 0.4 * f + inner + 0.6 * f;  // left inset, content, right margin
    return e;
  }

  // The largest font (up to font_size()) at which the keys fit in at most 35 % of the width and
  // the full height; the strip is then as wide as its widest line.
  std::string layout_signature;
  void layout_keys(const std::vector<KeyBlock>& blocks) {
    std::string sig = signature(blocks, width, height);
    if (sig == layout_signature) return;  // text measurement is not free: only when the keys change
    layout_signature = std::move(sig);
    key_font = font_size();
    if (blocks.empty()) {
      key_width = 0;
      return;
    }
    const double max_w = 0.35 * width;
    KeyExtent e = key_extent(blocks, key_font);
    while (key_font > kMinKeyFont && (e.width > max_w || e.height > height)) {
      --key_font;
      e = key_extent(blocks, key_font);
    }
    key_width = static_cast<int>(std::ceil(std::min(e.width, max_w)));
  }

  void fit_camera(const Snapshot& s, bool keys_shown, bool text_shown, double margin) {
    Box b = s.bounds;
    if (b.empty()) {
      const double cx = 0.5 * (b.x0 + b.x1), cy = 0.5 * (b.y0 + b.y1);
      const double half = std::max({0.5, 0.5 * (b.x1 - b.x0), 0.5 * (b.y1 - b.y0)});
      b = {cx - half, cy - half, cx + half, cy + half};
    }
    const double pad = margin * std::max(b.x1 - b.x0, b.y1 - b.y0);
    b = {b.x0 - pad, b.y0 - pad, b.x1 + pad, b.y1 + pad};
    const double avail_w = std::max(0.5 * width, static_cast<double>(width - (keys_shown ? key_panel_width() : 0)));
    const double avail_h = std::max(0.5 * height, static_cast<double>(height - (text_shown ? text_strip_height() : 0)));
    ppu = std::min(avail_w / (b.x1 - b.x0), avail_h / (b.y1 - b.y0));
    // The box's centre goes to the centre of the free region (left, below the text strip).
    const double cx = 0.5 * (b.x0 + b.x1) - (0.5 * avail_w - 0.5 * width) / ppu;
    const double cy = 0.5 * (b.y0 + b.y1) - (0.5 * avail_h - 0.5 * height) / ppu;
    vtkCamera* camera = renderer->GetActiveCamera();
    camera->ParallelProjectionOn();
    camera->SetFocalPoint(cx, cy, 0.0);
    camera->SetPosition(cx, cy, 10.0);
    camera->SetViewUp(0.0, 1.0, 0.0);
    camera->SetParallelScale(0.5 * height / ppu);
    camera->SetClippingRange(5.0, 15.0);
  }

  void read_camera() {
    const double scale = renderer->GetActiveCamera()->GetParallelScale();
    if (scale > 0.0) ppu = 0.5 * height / scale;
  }

  // ---- particles -----------------------------------------------------------------------------

  static ParticleTopology topology_of(const Snapshot& s) {
    ParticleTopology t;
    t.shapes.reserve(s.count());
    for (const SnapshotParticle& p : s.particles) t.shapes.push_back(p.shape);
    for (const OutlineTemplate& o : s.templates) t.template_sizes.push_back(o.polygon.size());
    return t;
  }

  // Triangles of every particle (from its template) and, if wanted, its closed outline.
  static void particle_cells(const Snapshot& s, vtkCellArray* tris, vtkCellArray* loops) {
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

  // Outline points, optionally shrunk towards each centre by `scale`.
  static void write_outlines(const Snapshot& s, float* xyz, double scale) {
    for (const SnapshotParticle& p : s.particles) {
      const Vec2* o = s.outline(&p - s.particles.data());
      for (std::uint32_t k = 0; k < p.outline_count; ++k) {
        const Vec2 q = p.position + scale * (o[k] - p.position);
        float* d = xyz + 3 * static_cast<std::size_t>(p.outline_begin + k);
        d[0] = static_cast<float>(q.x());
        d[1] = static_cast<float>(q.y());
        d[2] = 0.0f;
      }
    }
  }

  static void write_particle_colours(const Snapshot& s, unsigned char* rgb, const std::vector<Rgb8>& colour) {
    for (std::size_t k = 0; k < s.count(); ++k) {
      const SnapshotParticle& p = s.particles[k];
      for (std::uint32_t i = 0; i < p.outline_count; ++i) set_rgb(rgb + 3 * (p.outline_begin + i), colour[k]);
    }
  }

  void update_fills(const Snapshot& s, const std::vector<Rgb8>& colour, bool with_edges) {
    ParticleTopology topo = topology_of(s);
    const bool same = fills && topo == fills_topology && fills->points->GetNumberOfPoints() ==
                                                            static_cast<vtkIdType>(s.outline_points.size());
    if (!same) {
      drop(fills);
      drop(edges);
      auto points = float_points(static_cast<vtkIdType>(s.outline_points.size()));
      vtkNew<vtkCellArray> tris;
      vtkNew<vtkCellArray> loops;
      particle_cells(s, tris, loops);
      fills = make_mesh(points, tris, nullptr, true, kZFill);
      renderer->AddActor(fills->actor);
      fills_topology = std::move(topo);
      edges = make_mesh(points, nullptr, loops, false, kZEdges);
      ++stats[static_cast<int>(Layer::Particles)].builds;
    } else {
      ++stats[static_cast<int>(Layer::Particles)].updates;
    }
    write_outlines(s, fills->xyz(), 1.0);
    write_particle_colours(s, fills->colours->GetPointer(0), colour);
    fills->modified();
    edges->poly->Modified();
    // The edges are part of the particle layer; shown or not without rebuilding it.
    if (with_edges && !renderer->HasViewProp(edges->actor)) renderer->AddActor(edges->actor);
    if (!with_edges && renderer->HasViewProp(edges->actor)) renderer->RemoveActor(edges->actor);
    set_actor_colour(edges->actor, palette::particle_edge);
    edges->actor->GetProperty()->SetLineWidth(1.0f);
  }

  void update_cores(const Snapshot& s, const std::vector<Rgb8>& colour, double scale) {
    ParticleTopology topo = topology_of(s);
    const bool same = cores && topo == cores_topology && cores->points->GetNumberOfPoints() ==
                                                             static_cast<vtkIdType>(s.outline_points.size());
    if (!same) {
      drop(cores);
      auto points = float_points(static_cast<vtkIdType>(s.outline_points.size()));
      vtkNew<vtkCellArray> tris;
      particle_cells(s, tris, nullptr);
      cores = make_mesh(points, tris, nullptr, true, kZRotation);
      renderer->AddActor(cores->actor);
      cores_topology = std::move(topo);
      ++stats[static_cast<int>(Layer::Rotation)].builds;
    } else {
      ++stats[static_cast<int>(Layer::Rotation)].updates;
    }
    write_outlines(s, cores->xyz(), scale);
    write_particle_colours(s, cores->colours->GetPointer(0), colour);
    cores->modified();
  }

  void update_marks(const Snapshot& s) {
    const std::size_t n = s.count();
    if (!marks || marks_count != n) {
      drop(marks);
      auto points = float_points(static_cast<vtkIdType>(2 * n));
      vtkNew<vtkCellArray> lines;
      lines->AllocateExact(static_cast<vtkIdType>(n), static_cast<vtkIdType>(2 * n));
      for (std::size_t k = 0; k < n; ++k) {
        const vtkIdType ids[2] = {static_cast<vtkIdType>(2 * k), static_cast<vtkIdType>(2 * k + 1)};
        lines->InsertNextCell(2, ids);
      }
      marks = make_mesh(points, nullptr, lines, false, kZOrientation);
      renderer->AddActor(marks->actor);
      marks_count = n;
      ++stats[static_cast<int>(Layer::Orientation)].builds;
    } else {
      ++stats[static_cast<int>(Layer::Orientation)].updates;
    }
    float* d = marks->xyz();
    for (const SnapshotParticle& p : s.particles) {
      const double reach = s.templates[p.shape].x_reach * p.size;
      const Vec2 tip = p.position + reach * Vec2(std::cos(p.angle), std::sin(p.angle));
      const float v[6] = {static_cast<float>(p.position.x()), static_cast<float>(p.position.y()), 0.0f,
                          static_cast<float>(tip.x()), static_cast<float>(tip.y()), 0.0f};
      std::copy(v, v + 6, d);
      d += 6;
    }
    marks->modified();
    set_actor_colour(marks->actor, palette::orientation);
    marks->actor->GetProperty()->SetLineWidth(static_cast<float>(1.5 * pixel_scale()));
  }

  // ---- force chains --------------------------------------------------------------------------

  struct Band {
    Vec2 p0, p1;
  };

  // The band's pieces; at the contact point of a band bent through it, both pieces reach `half`
  // beyond it, so that they join without a notch. A wrapped contact: one half at each particle.
  static void contact_bands(const SnapshotContact& c, double half, std::vector<Band>& out) {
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
  static void quad(const Band& b, double half, const Rgb8& colour, float*& d, unsigned char*& rgb, float z = 0.0f) {
    Vec2 dir = b.p1 - b.p0;
    const double len = dir.norm();
    dir = len > 1e-12 ? Vec2(dir / len) : Vec2(1.0, 0.0);
    const Vec2 side = half * perp(dir);
    const Vec2 q[4] = {b.p0 - side, b.p1 - side, b.p1 + side, b.p0 + side};
    for (const Vec2& v : q) {
      d[0] = static_cast<float>(v.x());
      d[1] = static_cast<float>(v.y());
      d[2] = z;
      d += 3;
      set_rgb(rgb, colour);
      rgb += 3;
    }
  }

  void update_forces(const Snapshot& s, const SceneOptions& o) {
    const double threshold = o.force_threshold * s.mean_fn;
    std::vector<std::uint32_t> visible;
    std::vector<std::uint64_t> topo;
    visible.reserve(s.contacts.size());
    topo.reserve(s.contacts.size());
    for (std::uint32_t k = 0; k < s.contacts.size(); ++k) {
      const SnapshotContact& c = s.contacts[k];
      if (!(c.fn > 0.0) || c.fn < threshold) continue;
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
    if (!forces) {
      forces = make_mesh(float_points(npoints), vtkNew<vtkCellArray>(), nullptr, true, kZForce);
      forces_cells = 0;
      renderer->AddActor(forces->actor);
    }
    if (!forces_built || topo != forces_topology) {
      forces_topology = std::move(topo);
      forces_built = true;
      ++stats[static_cast<int>(Layer::ForceChains)].builds;
    } else {
      ++stats[static_cast<int>(Layer::ForceChains)].updates;
    }
    if (forces->points->GetNumberOfPoints() != npoints) {
      forces->points->SetNumberOfPoints(npoints);
      forces->colours->SetNumberOfTuples(npoints);
    }
    if (forces_cells != nbands) {
      vtkCellArray* quads = forces->poly->GetPolys();
      quads->Initialize();
      quads->AllocateExact(static_cast<vtkIdType>(2 * nbands), static_cast<vtkIdType>(6 * nbands));
      for (vtkIdType b = 0; b < static_cast<vtkIdType>(nbands); ++b) {
        const vtkIdType t0[3] = {4 * b, 4 * b + 1, 4 * b + 2};
        const vtkIdType t1[3] = {4 * b, 4 * b + 2, 4 * b + 3};
        quads->InsertNextCell(3, t0);
        quads->InsertNextCell(3, t1);
      }
      quads->Modified();
      forces_cells = nbands;
    }
    const double base = o.force_width * s.mean_size;
    const double widest = std::max(o.force_width_max * s.mean_size, 1.0 / ppu);
    const double thinnest = 1.2 / ppu;
    float* d = forces->xyz();
    unsigned char* rgb = forces->colours->GetPointer(0);
    for (std::uint32_t k : visible) {
      const SnapshotContact& c = s.contacts[k];
      const double rel = s.mean_fn > 0.0 ? c.fn / s.mean_fn : 1.0;
      const double half = 0.5 * std::clamp(base * rel, thinnest, widest);
      const Rgb8 colour = map_colour(ColourMap::Force, s.max_fn > 0.0 ? c.fn / s.max_fn : 1.0);
      contact_bands(c, half, bands);
      for (const Band& b : bands) quad(b, half, colour, d, rgb);
    }
    for (std::uint32_t k : sliding) {  // after the bands: drawn over them
      const SnapshotContact& c = s.contacts[k];
      const double rel = s.mean_fn > 0.0 ? c.fn / s.mean_fn : 1.0;
      const double half = std::clamp(1.3 * 0.5 * std::clamp(base * rel, thinnest, widest), 2.0 / ppu, 0.12 * s.mean_size);
      // Above the bands (same mesh, same depth would leave the square under them), below the
      // next layer (kZChain).
      quad({c.point - half * c.normal, c.point + half * c.normal}, half, palette::sliding_contact, d, rgb, 0.02f);
    }
    forces->modified();
  }

  // ---- polylines -----------------------------------------------------------------------------

  // A closed polyline, updated in place while its vertex count stays.
  void update_loop(std::optional<Mesh>& m, Layer layer, const std::vector<Vec2>& pts, Rgb8 colour, double line_width,
                   double z) {
    const auto n = static_cast<vtkIdType>(pts.size());
    if (!m || m->points->GetNumberOfPoints() != n) {
      drop(m);
      auto points = float_points(n);
      vtkNew<vtkCellArray> lines;
      std::vector<vtkIdType> ids(static_cast<std::size_t>(n) + 1);
      for (vtkIdType k = 0; k < n; ++k) ids[static_cast<std::size_t>(k)] = k;
      ids.back() = 0;
      lines->InsertNextCell(n + 1, ids.data());
      m = make_mesh(points, nullptr, lines, false, z);
      renderer->AddActor(m->actor);
      ++stats[static_cast<int>(layer)].builds;
    } else {
      ++stats[static_cast<int>(layer)].updates;
    }
    float* d = m->xyz();
    for (const Vec2& v : pts) {
      d[0] = static_cast<float>(v.x());
      d[1] = static_cast<float>(v.y());
      d[2] = 0.0f;
      d += 3;
    }
    m->modified();
    set_actor_colour(m->actor, colour);
    m->actor->GetProperty()->SetLineWidth(static_cast<float>(line_width));
  }

  // A dashed closed polyline (dash and gap in world units); rebuilt when its input changes.
  void update_dashed(std::optional<Mesh>& m, Layer layer, const std::vector<Vec2>& pts, Rgb8 colour, double line_width,
                     double dash, double gap, double z) {
    if (m && pts == rve_enc_source && std::abs(dash - rve_enc_dash) <= 1e-9 * dash) {
      set_actor_colour(m->actor, colour);
      m->actor->GetProperty()->SetLineWidth(static_cast<float>(line_width));
      return;
    }
    drop(m);
    std::vector<Vec2> seg;  // pairs of dash ends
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
    m = make_mesh(points, nullptr, lines, false, z);
    renderer->AddActor(m->actor);
    set_actor_colour(m->actor, colour);
    m->actor->GetProperty()->SetLineWidth(static_cast<float>(line_width));
    rve_enc_source = pts;
    rve_enc_dash = dash;
    ++stats[static_cast<int>(layer)].builds;
  }

  // ---- text ----------------------------------------------------------------------------------

  // The text overlay's lines and font: items packed greedily into lines that fit left of the key
  // strip (preset and stage first, then the counters), at font_size() unless one item alone is
  // too wide. Runs before the camera fit, which leaves text_strip_height() free at the top.
  std::vector<std::string> text_lines;
  int text_font = 12;

  void layout_text(const Snapshot& s) {
    std::vector<std::vector<std::string>> groups(2);
    if (!s.text.preset.empty()) groups[0].push_back("preset: " + s.text.preset);
    if (!s.text.stage.empty()) groups[0].push_back("stage: " + s.text.stage);
    if (s.text.strain) {
      char buf[48];
      std::snprintf(buf, sizeof buf, "strain: %.3f %%", 100.0 * *s.text.strain);
      groups[1].push_back(buf);
    }
    if (s.text.step) groups[1].push_back("step: " + std::to_string(*s.text.step));
    groups[1].push_back("particles: " + std::to_string(s.count()));
    groups[1].push_back("contacts: " + std::to_string(s.contacts.size()));
    static const std::string kGap = "     ";
    text_font = font_size();
    const auto avail = [&](int f) { return width - key_panel_width() - 1.2 * f; };
    double widest_item = 0.0;
    for (const auto& g : groups)
      for (const auto& item : g) widest_item = std::max(widest_item, text_width(item, text_font, false));
    if (widest_item > avail(text_font) && avail(text_font) > 0.0)
      text_font = std::max(kMinKeyFont, static_cast<int>(std::floor(text_font * avail(text_font) / widest_item)));
    text_lines.clear();
    for (const auto& g : groups) {
      std::string line;
      for (const auto& item : g) {
        const std::string longer = line.empty() ? item : line + kGap + item;
        if (!line.empty() && text_width(longer, text_font, false) > avail(text_font)) {
          text_lines.push_back(line);
          line = item;
        } else {
          line = longer;
        }
      }
      if (!line.empty()) text_lines.push_back(line);
    }
  }

  int text_strip_height() const {
    return static_cast<int>(std::lround(text_font * (0.95 + 1.15 * static_cast<double>(std::max<std::size_t>(text_lines.size(), 1)))));
  }

  void update_text() {
    std::string all;
    for (const std::string& line : text_lines) all += (all.empty() ? "" : "\n") + line;
    if (!text) {
      text = vtkSmartPointer<vtkTextActor>::New();
      text->PickableOff();
      renderer->AddActor2D(text);
      ++stats[static_cast<int>(Layer::Text)].builds;
    } else {
      ++stats[static_cast<int>(Layer::Text)].updates;
    }
    text->SetInput(all.c_str());
    vtkTextProperty* tp = text->GetTextProperty();
    tp->SetFontFamilyToArial();
    tp->SetFontSize(text_font);
    tp->SetColor(palette::text.r / 255.0, palette::text.g / 255.0, palette::text.b / 255.0);
    tp->SetJustificationToLeft();
    tp->SetVerticalJustificationToTop();
    tp->SetLineSpacing(1.15);
    tp->ShadowOff();
    tp->BoldOff();
    text->SetPosition(0.6 * text_font, height - 0.5 * text_font);
  }

  // ---- keys ----------------------------------------------------------------------------------

  void clear_keys() {
    for (auto& p : key_props) renderer->RemoveViewProp(p);
    key_props.clear();
    bar_labels.clear();
    key_shape.clear();
    key_item_count = 0;
  }

  vtkSmartPointer<vtkTextActor> key_text(const std::string& s, double x, double y, int size, bool bold,
                                         bool centred_vertically) {
    auto t = vtkSmartPointer<vtkTextActor>::New();
    t->SetInput(s.c_str());
    vtkTextProperty* tp = t->GetTextProperty();
    tp->SetFontFamilyToArial();
    tp->SetFontSize(size);
    tp->SetColor(palette::text.r / 255.0, palette::text.g / 255.0, palette::text.b / 255.0);
    tp->SetJustificationToLeft();
    if (centred_vertically) {
      tp->SetVerticalJustificationToCentered();
    } else {
      tp->SetVerticalJustificationToTop();
    }
    tp->SetBold(bold);
    tp->ShadowOff();
    t->SetPosition(x, y);
    t->PickableOff();
    return t;
  }

  // The colour bars' numbers (hi, middle, lo per bar), rewritten in place while the rest of the
  // strip stays: the force bar's maximum changes with every snapshot of a running engine.
  std::vector<vtkTextActor*> bar_labels;
  std::string key_shape;

  static std::array<std::string, 3> bar_texts(const KeyBlock& b) {
    return {format_number(b.hi), format_number(b.diverging ? 0.0 : 0.5 * (b.lo + b.hi)), format_number(b.lo)};
  }

  void update_keys(const std::vector<KeyBlock>& blocks) {
    const std::string sig = signature(blocks, width, height);
    if (sig == key_signature) return;
    const std::string shape = signature(blocks, width, height, false) + std::to_string(key_font) + "/" + std::to_string(key_width);
    if (shape == key_shape && !blocks.empty()) {
      std::size_t k = 0;
      for (const KeyBlock& b : blocks) {
        if (!b.bar) continue;
        for (const std::string& t : bar_texts(b)) {
          if (k < bar_labels.size()) bar_labels[k]->SetInput(t.c_str());
          ++k;
        }
      }
      key_signature = sig;
      return;
    }
    clear_keys();
    key_signature = sig;
    key_shape = shape;
    if (blocks.empty()) return;

    const int f = key_font;
    const double ps = pixel_scale();
    const double x0 = width - key_panel_width() + 0.4 * f;
    const double row = 1.45 * f;
    const double gap = 0.9 * f;
    // Bar heights share what the titles and entries leave.
    int nbars = 0;
    double fixed = 0.6 * f;
    for (const KeyBlock& b : blocks) {
      fixed += row + gap + row * static_cast<double>(b.entries.size());
      if (b.bar) {
        ++nbars;
        fixed += 0.6 * f;
      }
    }
    const double bar_h = nbars > 0 ? std::clamp((height - fixed) / nbars, 3.0 * f, 0.3 * height) : 0.0;
    const double bar_w = 1.1 * f;

    // All swatches and bars in one 2D polydata, colours per cell.
    vtkNew<vtkPoints> points;
    vtkNew<vtkCellArray> polys;
    auto colours = colour_array(0);
    auto quad = [&](double xa, double ya, double xb, double yb, Rgb8 c) {
      const vtkIdType base = points->GetNumberOfPoints();
      points->InsertNextPoint(xa, ya, 0.0);
      points->InsertNextPoint(xb, ya, 0.0);
      points->InsertNextPoint(xb, yb, 0.0);
      points->InsertNextPoint(xa, yb, 0.0);
      const vtkIdType ids[4] = {base, base + 1, base + 2, base + 3};
      polys->InsertNextCell(4, ids);
      const unsigned char rgb[3] = {c.r, c.g, c.b};
      colours->InsertNextTypedTuple(rgb);
    };
    auto frame = [&](double xa, double ya, double xb, double yb, double t, Rgb8 c) {
      quad(xa - t, ya - t, xb + t, ya, c);
      quad(xa - t, yb, xb + t, yb + t, c);
      quad(xa - t, ya, xa, yb, c);
      quad(xb, ya, xb + t, yb, c);
    };

    double y = height - 0.6 * f;
    for (const KeyBlock& b : blocks) {
      key_props.push_back(key_text(b.title, x0, y, f, true, false));
      y -= row;
      if (b.bar) {
        const double top = y - 0.3 * f, bottom = top - bar_h;
        const int steps = 64;
        for (int k = 0; k < steps; ++k) {
          const double t0 = static_cast<double>(k) / steps, t1 = static_cast<double>(k + 1) / steps;
          quad(x0, bottom + t0 * bar_h, x0 + bar_w, bottom + t1 * bar_h, map_colour(*b.bar, (t0 + t1) * 0.5));
        }
        frame(x0, bottom, x0 + bar_w, top, 1.0, palette::particle_edge);
        const double lx = x0 + bar_w + 0.5 * f;
        const std::array<std::string, 3> labels = bar_texts(b);
        const double label_y[3] = {top, 0.5 * (top + bottom), bottom};
        for (int k = 0; k < 3; ++k) {
          auto t = key_text(labels[k], lx, label_y[k], f, false, true);
          bar_labels.push_back(t);
          key_props.push_back(t);
        }
        ++key_item_count;
        y = bottom - 0.6 * f;
      }
      for (const KeyEntry& e : b.entries) {
        const double cy = y - 0.5 * row;
        const double s = 0.8 * f;
        switch (e.style) {
          case SwatchStyle::Fill:
            quad(x0, cy - 0.5 * s, x0 + s * 1.4, cy + 0.5 * s, e.colour);
            frame(x0, cy - 0.5 * s, x0 + s * 1.4, cy + 0.5 * s, 1.0, palette::particle_edge);
            break;
          case SwatchStyle::Line:
            quad(x0, cy - 1.5 * ps, x0 + s * 1.4, cy + 1.5 * ps, e.colour);
            break;
          case SwatchStyle::Dashed: {
            const double len = s * 1.4 / 3.0;
            for (int k = 0; k < 2; ++k) {
              quad(x0 + 2.0 * k * len, cy - 1.5 * ps, x0 + (2.0 * k + 1.0) * len, cy + 1.5 * ps, e.colour);
            }
            break;
          }
        }
        key_props.push_back(key_text(e.label, x0 + s * 1.4 + 0.5 * f, cy, f, false, true));
        ++key_item_count;
        y -= row;
      }
      y -= gap;
    }

    vtkNew<vtkPolyData> poly;
    poly->SetPoints(points);
    poly->SetPolys(polys);
    poly->GetCellData()->SetScalars(colours);
    vtkNew<vtkPolyDataMapper2D> mapper;
    mapper->SetInputData(poly);
    mapper->SetColorModeToDirectScalars();
    mapper->SetScalarModeToUseCellData();
    mapper->ScalarVisibilityOn();
    auto actor = vtkSmartPointer<vtkActor2D>::New();
    actor->SetMapper(mapper);
    actor->PickableOff();
    key_props.insert(key_props.begin(), actor);
    for (auto& p : key_props) renderer->AddViewProp(p);
  }

  // ---- the update ----------------------------------------------------------------------------

  using Clock = std::chrono::steady_clock;
  static double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  }
  template <class F>
  void timed(Layer layer, F&& f) {
    const auto t0 = Clock::now();
    f();
    stats[static_cast<int>(layer)].milliseconds += ms_since(t0);
  }

  void update(const Snapshot& s, const SceneOptions& o) {
    const auto t_begin = Clock::now();
    renderer->SetBackground(o.background.r / 255.0, o.background.g / 255.0, o.background.b / 255.0);
    const bool has_particles = s.count() > 0;
    std::array<bool, kLayerCount> want{};
    want[static_cast<int>(Layer::Particles)] = o.particles && has_particles;
    want[static_cast<int>(Layer::Rotation)] = o.rotation && has_particles && s.has_reference;
    want[static_cast<int>(Layer::Orientation)] = o.orientation && has_particles;
    bool any_force = false;
    for (const SnapshotContact& c : s.contacts) any_force = any_force || (c.fn > 0.0 && c.fn >= o.force_threshold * s.mean_fn);
    want[static_cast<int>(Layer::ForceChains)] = o.force_chains && any_force;
    want[static_cast<int>(Layer::FlexibleChain)] = o.flexible_chain && s.has_flexible_boundary && s.flexible_chain.size() >= 2;
    want[static_cast<int>(Layer::PeriodicCell)] = o.periodic_cell && s.periodic && !s.cell.empty();
    want[static_cast<int>(Layer::RveEncompassing)] = o.rve_encompassing && s.has_rve && s.rve_encompassing.size() >= 2;
    want[static_cast<int>(Layer::RveThroughCentres)] =
        o.rve_through_centres && s.has_rve && s.rve_through_centres.size() >= 2;
    want[static_cast<int>(Layer::Text)] = o.text;
    auto on = [&](Layer l) { return want[static_cast<int>(l)]; };

    // Drop what is off.
    if (!on(Layer::Particles)) {
      drop(fills);
      drop(edges);
    }
    if (!on(Layer::Rotation)) drop(cores);
    if (!on(Layer::Orientation)) drop(marks);
    if (!on(Layer::ForceChains)) {
      drop(forces);
      forces_built = false;
    }
    if (!on(Layer::FlexibleChain)) drop(chain);
    if (!on(Layer::PeriodicCell)) drop(cell);
    if (!on(Layer::RveEncompassing)) drop(rve_enc);
    if (!on(Layer::RveThroughCentres)) drop(rve_tc);
    if (!on(Layer::Text) && text) {
      renderer->RemoveActor2D(text);
      text = nullptr;
    }

    // Colours and keys.
    std::vector<KeyBlock> blocks;
    std::vector<Rgb8> fill_colour;
    if (on(Layer::Particles)) {
      fill_colour.resize(s.count());
      if (o.colour_by == ParticleColouring::Role || o.colour_by == ParticleColouring::Shape) {
        const bool by_role = o.colour_by == ParticleColouring::Role;
        std::array<bool, kRoleCount> seen{};
        std::array<bool, 3> kinds{};
        for (std::size_t k = 0; k < s.count(); ++k) {
          const SnapshotParticle& p = s.particles[k];
          fill_colour[k] = by_role ? role_colour(p.role) : shape_colour(p.kind);
          seen[static_cast<int>(p.role)] = true;
          kinds[static_cast<int>(p.kind)] = true;
        }
        KeyBlock b;
        b.title = by_role ? "particles" : "shape";
        if (by_role) {
          for (Role r : {Role::Interior, Role::Membrane, Role::Side, Role::RveInterior, Role::RvePeripheral, Role::Outside}) {
            if (seen[static_cast<int>(r)]) b.entries.push_back({SwatchStyle::Fill, role_colour(r), role_label(r)});
          }
        } else {
          for (ShapeKind k : {ShapeKind::Circle, ShapeKind::Oval, ShapeKind::Nobby}) {
            if (kinds[static_cast<int>(k)]) b.entries.push_back({SwatchStyle::Fill, shape_colour(k), std::string(granbend::to_string(k))});
          }
        }
        blocks.push_back(std::move(b));
      } else {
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
        for (std::size_t k = 0; k < s.count(); ++k) fill_colour[k] = m(v[k]);
        KeyBlock b;
        switch (o.colour_by) {
          case ParticleColouring::Size: b.title = "size / mean"; break;
          case ParticleColouring::Rotation: b.title = "rotation [rad]"; break;
          case ParticleColouring::Displacement: b.title = "displacement"; break;
          case ParticleColouring::Coordination: b.title = "contacts"; break;
          case ParticleColouring::MobilisedFriction: b.title = "mobilised friction"; break;
          default: break;
        }
        b.bar = m.map;
        b.lo = m.lo;
        b.hi = m.hi;
        b.diverging = m.diverging;
        blocks.push_back(std::move(b));
      }
    }
    std::vector<Rgb8> core_colour;
    if (on(Layer::Rotation)) {
      std::vector<double> v(s.count());
      for (std::size_t k = 0; k < s.count(); ++k) v[k] = s.particles[k].rotation;
      double r = o.rotation_range > 0.0 ? o.rotation_range : percentile_abs(v, 0.95);
      if (!(r > 0.0)) r = 1e-12;
      core_colour.resize(s.count());
      for (std::size_t k = 0; k < s.count(); ++k) core_colour[k] = map_colour(ColourMap::CoolWarm, diverging_t(v[k], r));
      KeyBlock b;
      b.title = "rotation [rad]";
      b.bar = ColourMap::CoolWarm;
      b.lo = -r;
      b.hi = r;
      b.diverging = true;
      blocks.push_back(std::move(b));
    }
    if (on(Layer::ForceChains)) {
      KeyBlock b;
      b.title = "normal force";
      b.bar = ColourMap::Force;
      b.lo = 0.0;
      b.hi = s.max_fn;
      bool any_sliding = false;
      for (const SnapshotContact& c : s.contacts) any_sliding = any_sliding || c.sliding;
      if (o.sliding_distinct && any_sliding) b.entries.push_back({SwatchStyle::Fill, palette::sliding_contact, "sliding"});
      blocks.push_back(std::move(b));
    }
    {
      KeyBlock b;
      b.title = "boundaries";
      if (on(Layer::RveThroughCentres)) b.entries.push_back({SwatchStyle::Line, palette::rve_through_centres, "RVE (through centres)"});
      if (on(Layer::RveEncompassing)) b.entries.push_back({SwatchStyle::Dashed, palette::rve_encompassing, "RVE (encompassing)"});
      if (on(Layer::FlexibleChain)) b.entries.push_back({SwatchStyle::Line, palette::flexible_chain, "flexible chain"});
      if (on(Layer::PeriodicCell)) b.entries.push_back({SwatchStyle::Line, palette::periodic_cell, "periodic cell"});
      if (!b.entries.empty()) blocks.push_back(std::move(b));
    }
    if (!o.keys) blocks.clear();
    layout_keys(blocks);
    if (on(Layer::Text)) layout_text(s);

    // Camera, then geometry (the force bands' thinnest width is one pixel).
    if (o.fit_camera) {
      fit_camera(s, !blocks.empty(), on(Layer::Text), o.margin);
    } else {
      read_camera();
    }
    const double ps = pixel_scale();
    times.prepare_ms += ms_since(t_begin);

    if (on(Layer::Particles)) timed(Layer::Particles, [&] { update_fills(s, fill_colour, o.particle_edges && s.mean_size * ppu >= o.particle_edges_min_pixels); });
    if (on(Layer::Rotation))
      timed(Layer::Rotation, [&] { update_cores(s, core_colour, std::clamp(o.rotation_core, 0.05, 1.0)); });
    if (on(Layer::Orientation)) timed(Layer::Orientation, [&] { update_marks(s); });
    if (on(Layer::ForceChains)) timed(Layer::ForceChains, [&] { update_forces(s, o); });
    if (on(Layer::FlexibleChain)) {
      timed(Layer::FlexibleChain, [&] {
        update_loop(chain, Layer::FlexibleChain, s.flexible_chain, palette::flexible_chain, 2.5 * ps, kZChain);
      });
    }
    if (on(Layer::PeriodicCell)) {
      timed(Layer::PeriodicCell, [&] {
        const std::vector<Vec2> rect{{s.cell.x0, s.cell.y0}, {s.cell.x1, s.cell.y0}, {s.cell.x1, s.cell.y1}, {s.cell.x0, s.cell.y1}};
        update_loop(cell, Layer::PeriodicCell, rect, palette::periodic_cell, 2.0 * ps, kZCell);
      });
    }
    if (on(Layer::RveEncompassing)) {
      timed(Layer::RveEncompassing, [&] {
        update_dashed(rve_enc, Layer::RveEncompassing, s.rve_encompassing, palette::rve_encompassing, 3.0 * ps,
                      10.0 * ps / ppu, 7.0 * ps / ppu, kZRveEnc);
      });
    }
    if (on(Layer::RveThroughCentres)) {
      timed(Layer::RveThroughCentres, [&] {
        update_loop(rve_tc, Layer::RveThroughCentres, s.rve_through_centres, palette::rve_through_centres, 3.0 * ps, kZRveTc);
      });
    }
    if (on(Layer::Text)) timed(Layer::Text, [&] { update_text(); });
    const auto t_keys = Clock::now();
    update_keys(blocks);
    times.keys_ms += ms_since(t_keys);
    ++times.updates;
    times.total_ms += ms_since(t_begin);
  }
};

Scene::Scene() : impl_(std::make_unique<Impl>()) {}
Scene::~Scene() = default;

void Scene::set_viewport_size(int width, int height) {
  impl_->width = std::max(1, width);
  impl_->height = std::max(1, height);
}

void Scene::update(const Snapshot& snapshot, const SceneOptions& options) { impl_->update(snapshot, options); }

vtkRenderer& Scene::renderer() { return *impl_->renderer; }

std::vector<Layer> Scene::built_layers() const {
  std::vector<Layer> out;
  for (int k = 0; k < kLayerCount; ++k) {
    if (impl_->built(static_cast<Layer>(k))) out.push_back(static_cast<Layer>(k));
  }
  return out;
}

bool Scene::is_built(Layer layer) const { return impl_->built(layer); }
LayerStats Scene::stats(Layer layer) const { return impl_->stats[static_cast<int>(layer)]; }
SceneUpdateTimes Scene::update_times() const { return impl_->times; }
vtkPolyData* Scene::layer_geometry(Layer layer) const { return impl_->geometry(layer); }
int Scene::key_items() const { return impl_->key_item_count; }
int Scene::key_strip_width() const { return impl_->key_panel_width(); }
int Scene::text_strip_height() const { return impl_->text != nullptr ? impl_->text_strip_height() : 0; }
double Scene::world_per_pixel() const { return 1.0 / impl_->ppu; }

Vec2 Scene::world_to_pixel(const Vec2& w) const {
  vtkCamera* camera = impl_->renderer->GetActiveCamera();
  const double* f = camera->GetFocalPoint();
  const double ppu = 0.5 * impl_->height / camera->GetParallelScale();
  return {0.5 * impl_->width + (w.x() - f[0]) * ppu, 0.5 * impl_->height - (w.y() - f[1]) * ppu};
}

Vec2 Scene::pixel_to_world(const Vec2& p) const {
  vtkCamera* camera = impl_->renderer->GetActiveCamera();
  const double* f = camera->GetFocalPoint();
  const double ppu = 0.5 * impl_->height / camera->GetParallelScale();
  return {f[0] + (p.x() - 0.5 * impl_->width) / ppu, f[1] - (p.y() - 0.5 * impl_->height) / ppu};
}

}  // namespace granbend::render
