// Built WITHOUT granbend_enable_osmesa(): rendering must fail with a clear error, not draw black.
#include "render/offscreen_frame.hpp"
#include "render/synthetic_scene.hpp"

#include <gtest/gtest.h>

#include <vtkRenderer.h>

#include <cstdlib>
#include <string>

namespace gr = granbend::render;

namespace {

TEST(OffscreenFrameWithoutGlue, ThrowsAClearError) {
  unsetenv("DISPLAY");
  gr::OffscreenFrame frame(32, 32);
  auto renderer = gr::make_synthetic_scene({});
  try {
    (void)frame.render(*renderer);
    FAIL() << "render() succeeded without the OSMesa glue";
  } catch (const gr::HeadlessContextError& e) {
    EXPECT_NE(std::string(e.what()).find("granbend_enable_osmesa"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(frame.has_context());
}

}  // namespace
