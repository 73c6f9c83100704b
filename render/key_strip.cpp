#include "render/key_strip.hpp"

#include <vtkActor2D.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper2D.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "render/layer_mesh.hpp"
#include "render/text_metrics.hpp"

namespace granbend::render {

namespace {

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

std::array<std::string, 3> bar_texts(const KeyBlock& b) {
  return {format_number(b.hi), format_number(b.diverging ? 0.0 : 0.5 * (b.lo + b.hi)), format_number(b.lo)};
}

// Column width and height at font size f (the geometry of KeyStrip::update()).
struct KeyExtent {
  double width = 0.0, height = 0.0;
};
KeyExtent key_extent(const std::vector<KeyBlock>& blocks, int f) {
  KeyExtent e;
  const double row = 1.45 * f, gap = 0.9 * f;
  double inner = 0.0;
  e.height = 0.6 * f;
  for (const KeyBlock& b : blocks) {
    inner = std::max(inner, text_width(b.title, f, true));
    e.height += row + gap + row * static_cast<double>(b.entries.size());
    if (b.bar) {
      e.height += 0.6 * f + 3.0 * f;  // the smallest bar update() draws
      const double labels = std::max({text_width(format_number(b.hi), f, false), text_width(format_number(b.lo), f, false),
                                      text_width(format_number(b.diverging ? 0.0 : 0.5 * (b.lo + b.hi)), f, false)});
      inner = std::max(inner, 1.1 * f + 0.5 * f + labels);
    }
    for (const KeyEntry& k : b.entries) inner = std::max(inner, 0.8 * f * 1.4 + 0.5 * f + text_width(k.label, f, false));
  }
  e.width = 0.4 * f + inner + 0.6 * f;  // left inset, content, right margin
  return e;
}

vtkSmartPointer<vtkTextActor> key_text(const std::string& s, double x, double y, int size, bool bold,
                                       bool centred_vertically) {
  auto t = vtkSmartPointer<vtkTextActor>::New();
  t->SetInput(s.c_str());
  set_overlay_text_style(*t->GetTextProperty(), size, bold, centred_vertically);
  t->SetPosition(x, y);
  t->PickableOff();
  return t;
}

}  // namespace

KeyBlock& KeyList::add(const std::string& title) {
  blocks_.push_back({});
  blocks_.back().title = title;
  return blocks_.back();
}

KeyBlock& KeyList::shared(const std::string& title) {
  for (KeyBlock& b : blocks_) {
    if (b.title == title) return b;
  }
  blocks_.push_back({});
  blocks_.back().title = title;
  return blocks_.back();
}

void KeyStrip::layout(const std::vector<KeyBlock>& blocks, int width, int height) {
  std::string sig = signature(blocks, width, height);
  if (sig == layout_signature_) return;  // text measurement is not free: only when the keys change
  layout_signature_ = std::move(sig);
  font_ = overlay_font_size(width, height);
  if (blocks.empty()) {
    width_ = 0;
    return;
  }
  const double max_w = 0.35 * width;
  KeyExtent e = key_extent(blocks, font_);
  while (font_ > kMinOverlayFont && (e.width > max_w || e.height > height)) {
    --font_;
    e = key_extent(blocks, font_);
  }
  width_ = static_cast<int>(std::ceil(std::min(e.width, max_w)));
}

void KeyStrip::clear(vtkRenderer& renderer) {
  for (auto& p : props_) renderer.RemoveViewProp(p);
  props_.clear();
  bar_labels_.clear();
  shape_.clear();
  items_ = 0;
}

void KeyStrip::update(vtkRenderer& renderer, const std::vector<KeyBlock>& blocks, int width, int height, double ps) {
  const std::string sig = signature(blocks, width, height);
  if (sig == signature_) return;
  const std::string shape = signature(blocks, width, height, false) + std::to_string(font_) + "/" + std::to_string(width_);
  if (shape == shape_ && !blocks.empty()) {
    std::size_t k = 0;
    for (const KeyBlock& b : blocks) {
      if (!b.bar) continue;
      for (const std::string& t : bar_texts(b)) {
        if (k < bar_labels_.size()) bar_labels_[k]->SetInput(t.c_str());
        ++k;
      }
    }
    signature_ = sig;
    return;
  }
  clear(renderer);
  signature_ = sig;
  shape_ = shape;
  if (blocks.empty()) return;

  const int f = font_;
  const double x0 = width - width_ + 0.4 * f;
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
  auto polygon = [&](std::initializer_list<std::array<double, 2>> corners, Rgb8 c) {
    const vtkIdType base = points->GetNumberOfPoints();
    std::vector<vtkIdType> ids;
    for (const auto& q : corners) {
      points->InsertNextPoint(q[0], q[1], 0.0);
      ids.push_back(base + static_cast<vtkIdType>(ids.size()));
    }
    polys->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    const unsigned char rgb[3] = {c.r, c.g, c.b};
    colours->InsertNextTypedTuple(rgb);
  };
  auto quad = [&](double xa, double ya, double xb, double yb, Rgb8 c) {
    polygon({{xa, ya}, {xb, ya}, {xb, yb}, {xa, yb}}, c);
  };
  auto frame = [&](double xa, double ya, double xb, double yb, double t, Rgb8 c) {
    quad(xa - t, ya - t, xb + t, ya, c);
    quad(xa - t, yb, xb + t, yb + t, c);
    quad(xa - t, ya, xa, yb, c);
    quad(xb, ya, xb + t, yb, c);
  };

  double y = height - 0.6 * f;
  for (const KeyBlock& b : blocks) {
    props_.push_back(key_text(b.title, x0, y, f, true, false));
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
        bar_labels_.push_back(t);
        props_.push_back(t);
      }
      ++items_;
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
        case SwatchStyle::Arrow: {  // a shaft and a head pointing right
          const double head = 0.45 * s * 1.4;
          quad(x0, cy - 1.0 * ps, x0 + s * 1.4 - head, cy + 1.0 * ps, e.colour);
          polygon({{x0 + s * 1.4 - head, cy - 0.4 * s}, {x0 + s * 1.4, cy}, {x0 + s * 1.4 - head, cy + 0.4 * s}}, e.colour);
          break;
        }
      }
      props_.push_back(key_text(e.label, x0 + s * 1.4 + 0.5 * f, cy, f, false, true));
      ++items_;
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
  props_.insert(props_.begin(), actor);
  for (auto& p : props_) renderer.AddViewProp(p);
}

}  // namespace granbend::render
