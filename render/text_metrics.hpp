// Text in the scene's 2D overlays (the key strip, the text strip): how numbers are written, how
// wide a string is in pixels, and the font size that follows the viewport. Shared by the key
// strip and the text layer, which lay themselves out before the camera is fitted.
#pragma once

#include <string>

class vtkTextProperty;

namespace granbend::render {

/// The smallest font the key and text strips shrink to on small frames.
inline constexpr int kMinOverlayFont = 8;

/// A number as the keys show it: 3 significant digits, exponent form below 1e-2 and from 1e4.
std::string format_number(double v);

/// Width of `text` in pixels at font size `size` (FreeType, the renderer's 72 dpi), or an
/// estimate when FreeType cannot tell.
double text_width(const std::string& text, int size, bool bold);

/// The overlays' font size for a viewport: 2.3 % of its smaller side, within [12, 32].
int overlay_font_size(int width, int height);

/// The overlays' text style (Arial, palette::text, left-aligned, no shadow) at `size`; vertically
/// centred on its position or hanging from it.
void set_overlay_text_style(vtkTextProperty& tp, int size, bool bold, bool centred_vertically);

}  // namespace granbend::render
