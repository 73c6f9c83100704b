// An executable set up for OSMesa (glue + libOSMesa first) must still render through GLX, as
// granbend-gui will under Xvfb, and both kinds of context may take turns in one process.
// Run under xvfb-run (tests/render/CMakeLists.txt); skipped without a DISPLAY.
#include "render/offscreen_frame.hpp"
#include "render/synthetic_scene.hpp"

#include <gtest/gtest.h>

#include <vtkNew.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>

#include <dlfcn.h>
#include <link.h>

#include <array>
#include <cstdlib>
#include <cstring>
#include <string>

namespace gr = granbend::render;

namespace {

struct GlxResult {
  std::string window_class;
  std::array<int, 3> centre{};
  std::array<int, 3> corner{};
};

// The stock VTK window on X (vtkXOpenGLRenderWindow), offscreen, 256x256.
class GlxWindow {
 public:
  GlxWindow() {
    window_->SetOffScreenRendering(1);
    window_->SetSize(256, 256);
    window_->SetMultiSamples(0);
    window_->AddRenderer(renderer_);
  }
  ~GlxWindow() { window_->Finalize(); }
  GlxWindow(const GlxWindow&) = delete;
  GlxWindow& operator=(const GlxWindow&) = delete;

  GlxResult render() {
    renderer_->Modified();
    window_->Render();
    vtkNew<vtkUnsignedCharArray> pixels;
    window_->GetRGBACharPixelData(0, 0, 255, 255, 1, pixels, 0);
    GlxResult r;
    r.window_class = window_->GetClassName();
    const unsigned char* c = pixels->GetPointer((128 * 256 + 128) * 4);  // rows bottom first
    const unsigned char* k = pixels->GetPointer((1 * 256 + 254) * 4);
    r.centre = {c[0], c[1], c[2]};
    r.corner = {k[0], k[1], k[2]};
    return r;
  }

 private:
  vtkNew<vtkRenderWindow> window_;
  vtkSmartPointer<vtkRenderer> renderer_ = gr::make_synthetic_scene({});
};

// Keeps Mesa's DRI driver mapped until exit, so that LeakSanitizer (sanitize preset) can name
// it and the glue's suppressions apply to its leaks; without this it is "<unknown module>".
void pin_dri_driver() {
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void*) {
        if (info->dlpi_name != nullptr && std::strstr(info->dlpi_name, "_dri.so") != nullptr) {
          dlopen(info->dlpi_name, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
        }
        return 0;
      },
      nullptr);
}

const std::array<int, 3> red{255, 0, 0};
const std::array<int, 3> background{20, 24, 32};

void expect_osmesa_frame(gr::OffscreenFrame& frame, vtkRenderer& renderer) {
  const gr::RgbaImage image = frame.render(renderer);
  EXPECT_EQ(image.at(128, 128), (gr::RgbaImage::Pixel{255, 0, 0, 255}));
  EXPECT_EQ(image.at(254, 254), (gr::RgbaImage::Pixel{20, 24, 32, 255}));
}

// GLEW's function pointers are process-wide and set by the last glewInit: GLX windows and OSMesa
// frames must keep working whichever kind of context initialised GLEW last.
TEST(GlxCoexistence, GlxAndOsmesaTakeTurns) {
  // Registered only where xvfb-run exists and run under it (tests/render/CMakeLists.txt): no
  // display is a broken setup, not a reason to pass.
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "no DISPLAY: this test runs under xvfb-run";

  GlxWindow long_lived;  // like the GUI's view: initialised once, rendered again later
  const GlxResult first = long_lived.render();
  pin_dri_driver();
  EXPECT_EQ(first.window_class, "vtkXOpenGLRenderWindow");
  EXPECT_EQ(first.centre, red);
  EXPECT_EQ(first.corner, background);

  gr::OffscreenFrame frame(256, 256);  // glewInit again, from the OSMesa context
  auto renderer = gr::make_synthetic_scene({});
  expect_osmesa_frame(frame, *renderer);

  const GlxResult again = long_lived.render();  // GLX with GLEW last set up by OSMesa
  EXPECT_EQ(again.centre, red);
  EXPECT_EQ(again.corner, background);

  {
    GlxWindow fresh;  // glewInit from a GLX context
    const GlxResult r = fresh.render();
    EXPECT_EQ(r.centre, red);
    EXPECT_EQ(r.corner, background);
  }
  expect_osmesa_frame(frame, *renderer);  // OSMesa with GLEW last set up by GLX

  const GlxResult last = long_lived.render();
  EXPECT_EQ(last.centre, red);
  EXPECT_EQ(last.corner, background);
}

}  // namespace
