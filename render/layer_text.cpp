// The text over the frame: preset and stage, then strain, step, particle and contact counts,
// packed greedily into lines that fit left of the key strip, in a strip at the top that the
// camera fit leaves free.
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "render/layer.hpp"
#include "render/text_metrics.hpp"

namespace granbend::render {

namespace {

class TextLayer final : public SceneLayer {
 public:
  explicit TextLayer(vtkRenderer& r) : SceneLayer(Layer::Text, r) {}

  bool wanted(const Snapshot&, const SceneOptions& o) const override { return o.text; }

  // The lines and the font: font_size() unless one item alone is too wide.
  int top_strip(const Snapshot& s, int width, int height, int key_width) override {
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
    font_ = overlay_font_size(width, height);
    const auto avail = [&](int f) { return width - key_width - 1.2 * f; };
    double widest_item = 0.0;
    for (const auto& g : groups)
      for (const auto& item : g) widest_item = std::max(widest_item, text_width(item, font_, false));
    if (widest_item > avail(font_) && avail(font_) > 0.0)
      font_ = std::max(kMinOverlayFont, static_cast<int>(std::floor(font_ * avail(font_) / widest_item)));
    lines_.clear();
    for (const auto& g : groups) {
      std::string line;
      for (const auto& item : g) {
        const std::string longer = line.empty() ? item : line + kGap + item;
        if (!line.empty() && text_width(longer, font_, false) > avail(font_)) {
          lines_.push_back(line);
          line = item;
        } else {
          line = longer;
        }
      }
      if (!line.empty()) lines_.push_back(line);
    }
    return static_cast<int>(std::lround(font_ * (0.95 + 1.15 * static_cast<double>(std::max<std::size_t>(lines_.size(), 1)))));
  }

  void update(const Snapshot&, const SceneOptions&, const LayerFrame& f) override {
    std::string all;
    for (const std::string& line : lines_) all += (all.empty() ? "" : "\n") + line;
    const bool fresh = text_ == nullptr;
    if (fresh) {
      text_ = vtkSmartPointer<vtkTextActor>::New();
      text_->PickableOff();
      renderer().AddActor2D(text_);
    }
    tally(fresh);
    text_->SetInput(all.c_str());
    set_overlay_text_style(*text_->GetTextProperty(), font_, false, false);
    text_->GetTextProperty()->SetLineSpacing(1.15);
    text_->SetPosition(0.6 * font_, f.height - 0.5 * font_);
  }

  void drop() override {
    if (text_) renderer().RemoveActor2D(text_);
    text_ = nullptr;
  }
  bool built() const override { return text_ != nullptr; }

 private:
  vtkSmartPointer<vtkTextActor> text_;
  std::vector<std::string> lines_;
  int font_ = 12;
};

}  // namespace

std::unique_ptr<SceneLayer> make_text_layer(vtkRenderer& renderer) { return std::make_unique<TextLayer>(renderer); }

}  // namespace granbend::render
