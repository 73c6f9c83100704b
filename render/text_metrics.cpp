#include "render/text_metrics.hpp"

#include <vtkNew.h>
#include <vtkStdString.h>
#include <vtkTextProperty.h>
#include <vtkTextRenderer.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "render/colour.hpp"

namespace granbend::render {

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

double text_width(const std::string& text, int size, bool bold) {
  vtkNew<vtkTextProperty> tp;
  tp->SetFontFamilyToArial();
  tp->SetFontSize(size);
  tp->SetBold(bold);
  int bbox[4] = {0, 0, 0, 0};
  vtkTextRenderer* tr = vtkTextRenderer::GetInstance();
  if (tr != nullptr && tr->GetBoundingBox(tp, text, bbox, 72)) return bbox[1] - bbox[0] + 1;
  return 0.6 * size * static_cast<double>(text.size());
}

void set_overlay_text_style(vtkTextProperty& tp, int size, bool bold, bool centred_vertically) {
  tp.SetFontFamilyToArial();
  tp.SetFontSize(size);
  tp.SetColor(palette::text.r / 255.0, palette::text.g / 255.0, palette::text.b / 255.0);
  tp.SetJustificationToLeft();
  if (centred_vertically) {
    tp.SetVerticalJustificationToCentered();
  } else {
    tp.SetVerticalJustificationToTop();
  }
  tp.SetBold(bold);
  tp.ShadowOff();
}

int overlay_font_size(int width, int height) {
  return std::clamp(static_cast<int>(std::lround(0.023 * std::min(width, height))), 12, 32);
}

}  // namespace granbend::render
