// Tolerant comparison of frames with the reference PNGs in tests/snapshots/, and pixel helpers.
//
// A pixel differs when one of its channels differs by more than `channel_tolerance`; a frame
// matches when at most `allowed_fraction` of its pixels differ (and the sizes agree). On a
// mismatch the frame and a diff image (differing pixels red over a faded copy of the reference)
// are written to <test binary dir>/snapshots/.
//
// Regenerate the references (then look at every one of them before committing):
//   GRANBEND_UPDATE_SNAPSHOTS=1 ./build/release/tests/render/granbend_render_tests --gtest_filter='SnapshotImage.*'
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "render/colour.hpp"
#include "render/offscreen_frame.hpp"

namespace granbend::test {

struct ImageDifference {
  std::size_t differing = 0;
  std::size_t total = 0;
  int max_channel = 0;
  double fraction() const { return total ? static_cast<double>(differing) / static_cast<double>(total) : 1.0; }
};

inline ImageDifference compare_images(const render::RgbaImage& a, const render::RgbaImage& b, int channel_tolerance,
                                      render::RgbaImage* diff = nullptr) {
  ImageDifference d;
  if (a.width != b.width || a.height != b.height) {
    d.total = d.differing = 1;
    d.max_channel = 255;
    return d;
  }
  d.total = static_cast<std::size_t>(a.width) * static_cast<std::size_t>(a.height);
  if (diff != nullptr) {
    *diff = b;
  }
  for (std::size_t i = 0; i < d.total; ++i) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(int{a.pixels[4 * i + c]} - int{b.pixels[4 * i + c]}));
    d.max_channel = std::max(d.max_channel, worst);
    const bool differs = worst > channel_tolerance;
    d.differing += differs ? 1 : 0;
    if (diff != nullptr) {
      std::uint8_t* p = diff->pixels.data() + 4 * i;
      if (differs) {
        p[0] = 255;
        p[1] = 0;
        p[2] = 0;
      } else {
        const int grey = (p[0] + p[1] + p[2]) / 3;
        p[0] = p[1] = p[2] = static_cast<std::uint8_t>(170 + grey / 3);
      }
      p[3] = 255;
    }
  }
  return d;
}

inline bool updating_snapshots() {
  const char* v = std::getenv("GRANBEND_UPDATE_SNAPSHOTS");
  return v != nullptr && std::string(v) == "1";
}

/// Compares `image` with tests/snapshots/<name>.png (or writes it when updating).
inline void expect_matches_snapshot(const render::RgbaImage& image, const std::string& name,
                                    int channel_tolerance = 40, double allowed_fraction = 0.004) {
  const std::filesystem::path reference = std::filesystem::path(GRANBEND_SNAPSHOT_DIR) / (name + ".png");
  const std::filesystem::path out_dir = std::filesystem::path(GRANBEND_RENDER_TEST_OUTPUT_DIR) / "snapshots";
  std::filesystem::create_directories(out_dir);
  render::write_png(image, out_dir / (name + ".png"));
  if (updating_snapshots()) {
    render::write_png(image, reference);
    std::printf("updated snapshot %s\n", reference.c_str());
    return;
  }
  ASSERT_TRUE(std::filesystem::exists(reference))
      << "no reference " << reference << "; make it with GRANBEND_UPDATE_SNAPSHOTS=1 and look at it";
  const render::RgbaImage expected = render::read_png(reference);
  render::RgbaImage diff;
  const ImageDifference d = compare_images(image, expected, channel_tolerance, &diff);
  if (d.fraction() > allowed_fraction) {
    if (!diff.empty()) render::write_png(diff, out_dir / (name + ".diff.png"));
    ADD_FAILURE() << name << ": " << d.differing << " of " << d.total << " pixels differ by more than "
                  << channel_tolerance << " (" << 100.0 * d.fraction() << " %, allowed " << 100.0 * allowed_fraction
                  << " %); frame " << (out_dir / (name + ".png")) << ", diff " << (out_dir / (name + ".diff.png"));
  }
}

inline bool near_rgb(const render::RgbaImage::Pixel& p, render::Rgb8 c, int tol = 2) {
  return std::abs(int{p[0]} - c.r) <= tol && std::abs(int{p[1]} - c.g) <= tol && std::abs(int{p[2]} - c.b) <= tol;
}

inline std::size_t count_colour(const render::RgbaImage& image, render::Rgb8 c, int tol = 2) {
  std::size_t n = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) n += near_rgb(image.at(x, y), c, tol) ? 1 : 0;
  return n;
}

/// Whether colour `c` is within `radius` pixels of (x, y).
inline bool colour_near(const render::RgbaImage& image, int x, int y, render::Rgb8 c, int radius, int tol = 2) {
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx) {
      const int u = x + dx, v = y + dy;
      if (u >= 0 && v >= 0 && u < image.width && v < image.height && near_rgb(image.at(u, v), c, tol)) return true;
    }
  return false;
}

}  // namespace granbend::test
