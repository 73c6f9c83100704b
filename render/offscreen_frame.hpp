// Headless frames: a VTK renderer drawn into an OSMesa context, read back as RGBA8.
// No X display, no GPU. The executable must be set up with granbend_enable_osmesa() (CMake).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

class vtkRenderer;

namespace granbend::render {

/// An 8-bit RGBA image, rows top first, 4 bytes per pixel, tightly packed.
struct RgbaImage {
  using Pixel = std::array<std::uint8_t, 4>;

  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  // width * height * 4 bytes

  bool empty() const noexcept { return width <= 0 || height <= 0; }
  /// The pixel in column x (from the left) and row y (from the top).
  Pixel at(int x, int y) const;
  bool operator==(const RgbaImage&) const = default;
};

/// Thrown when no OpenGL context can be made or used for headless rendering.
class HeadlessContextError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class GlProfile {
  Core32,         ///< core profile 3.2 or later (Mesa gives 4.5 core), the default
  Compatibility,  ///< compatibility profile
};

/// An offscreen frame of a given size. The OSMesa context (RGBA, depth 24, stencil 8, core 3.2 or
/// compatibility) is created on the first render(), not before. render() makes this frame's
/// context current on the calling thread (use a frame from one thread at a time); a GLX context
/// that was current (VTK's X window, Qt's widget) is released for the frame and made current
/// again afterwards. Several frames may coexist. Not copyable; movable.
class OffscreenFrame {
 public:
  OffscreenFrame(int width, int height, GlProfile profile = GlProfile::Core32);
  ~OffscreenFrame();
  OffscreenFrame(OffscreenFrame&&) noexcept;
  OffscreenFrame& operator=(OffscreenFrame&&) noexcept;
  OffscreenFrame(const OffscreenFrame&) = delete;
  OffscreenFrame& operator=(const OffscreenFrame&) = delete;

  /// Changes the size of the next frames. Throws std::invalid_argument for sizes < 1.
  void resize(int width, int height);
  int width() const noexcept;
  int height() const noexcept;

  /// True once a GL context exists (after the first successful render()).
  bool has_context() const noexcept;

  /// Draws `renderer` as the only renderer of this frame and returns the picture, rows top first,
  /// opaque (alpha 255 everywhere, whatever the renderer's background alpha). The renderer may be
  /// reused for later frames (of this or, after this one is gone, of another
  /// OffscreenFrame). Throws HeadlessContextError if the context cannot be made.
  RgbaImage render(vtkRenderer& renderer);
  /// The same into `out`, reusing its storage (no allocation when the size is unchanged).
  void render(vtkRenderer& renderer, RgbaImage& out);

  /// GL_VERSION and GL_RENDERER of the context ("" before the first frame).
  const std::string& gl_version() const noexcept;
  const std::string& gl_renderer() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Writes `image` as an 8-bit RGBA PNG (vtkPNGWriter). Throws std::runtime_error on failure.
void write_png(const RgbaImage& image, const std::filesystem::path& path);

/// Reads a PNG into RGBA8, rows top first (vtkPNGReader; grey and RGB are expanded, alpha 255).
RgbaImage read_png(const std::filesystem::path& path);

}  // namespace granbend::render
