// The key strip on the right of the frame: the legends and colour bars of the layers that are
// built, in pixels. Each layer adds its blocks (KeyList); the strip lays them out at the largest
// font that fits (before the camera is fitted, which leaves the strip free) and rebuilds its 2D
// actors only when the keys change: a colour bar's numbers alone are rewritten in place (the
// force bar's maximum changes with every snapshot of a running engine).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <vtkSmartPointer.h>

#include "render/colour.hpp"

class vtkProp;
class vtkRenderer;
class vtkTextActor;

namespace granbend::render {

enum class SwatchStyle { Fill, Line, Dashed, Arrow };

struct KeyEntry {
  SwatchStyle style = SwatchStyle::Fill;
  Rgb8 colour;
  std::string label;
};

struct KeyBlock {
  std::string title;
  std::optional<ColourMap> bar;  ///< a colour bar from lo (bottom) to hi (top)
  double lo = 0.0, hi = 1.0;
  bool diverging = false;        ///< label the middle as 0
  std::vector<KeyEntry> entries;
};

/// The blocks of one update, in order.
class KeyList {
 public:
  /// A new block at the end.
  KeyBlock& add(const std::string& title);
  /// The block titled `title` that several layers add entries to (the boundaries), appended at
  /// the first call.
  KeyBlock& shared(const std::string& title);
  const std::vector<KeyBlock>& blocks() const { return blocks_; }
  void clear() { blocks_.clear(); }

 private:
  std::vector<KeyBlock> blocks_;
};

class KeyStrip {
 public:
  /// Chooses the font and the strip's width for `blocks` in a width x height viewport: the
  /// largest font (up to overlay_font_size()) at which they fit in 35 % of the width and the full
  /// height. Measures text only when the keys change.
  void layout(const std::vector<KeyBlock>& blocks, int width, int height);
  /// Makes the strip's actors in `renderer` (after layout()); `pixel_scale` sets the line swatches.
  void update(vtkRenderer& renderer, const std::vector<KeyBlock>& blocks, int width, int height, double pixel_scale);

  int width() const { return width_; }  ///< pixels on the right; 0 without keys
  int items() const { return items_; }  ///< legend entries and colour bars shown

 private:
  void clear(vtkRenderer& renderer);

  int font_ = 12;
  int width_ = 150;
  int items_ = 0;
  std::string layout_signature_, signature_, shape_;
  std::vector<vtkSmartPointer<vtkProp>> props_;
  std::vector<vtkTextActor*> bar_labels_;  // hi, middle, lo per bar; owned by props_
};

}  // namespace granbend::render
