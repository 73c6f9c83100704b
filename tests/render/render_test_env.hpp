#pragma once
// Shared by the render tests (one test binary): none of them may find an X display, whatever the
// shell had (an inline variable, initialised once at start-up, before any test), and their images
// go to one folder.
#include <cstdlib>
#include <filesystem>

namespace granbend::test {

inline const bool display_unset = [] {
  unsetenv("DISPLAY");
  unsetenv("WAYLAND_DISPLAY");
  return true;
}();

inline const std::filesystem::path output_dir{GRANBEND_RENDER_TEST_OUTPUT_DIR};

}  // namespace granbend::test
