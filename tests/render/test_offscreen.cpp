// Headless frames through OSMesa: not blank, right colours in the right places, deterministic,
// resizable, several frames at once, PNG round trip. Runs with DISPLAY unset.
#include "tests/render/render_test_env.hpp"
#include "render/offscreen_frame.hpp"
#include "render/synthetic_scene.hpp"

#include <gtest/gtest.h>

#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace gr = granbend::render;

namespace {

using granbend::test::output_dir;

using Pixel = gr::RgbaImage::Pixel;

constexpr Pixel rgb(int r, int g, int b) {
  return {static_cast<std::uint8_t>(r), static_cast<std::uint8_t>(g), static_cast<std::uint8_t>(b), 0};
}

bool same_rgb(const Pixel& a, const Pixel& b, int tolerance = 0) {
  for (int i = 0; i < 3; ++i) {
    if (std::abs(int{a[static_cast<std::size_t>(i)]} - int{b[static_cast<std::size_t>(i)]}) > tolerance) return false;
  }
  return true;
}

std::string show(const Pixel& p) {
  return "(" + std::to_string(p[0]) + ", " + std::to_string(p[1]) + ", " + std::to_string(p[2]) + ", " +
         std::to_string(p[3]) + ")";
}

std::size_t distinct_colours(const gr::RgbaImage& image) {
  std::set<std::uint32_t> colours;
  for (std::size_t i = 0; i + 3 < image.pixels.size(); i += 4) {
    colours.insert(std::uint32_t{image.pixels[i]} << 16 | std::uint32_t{image.pixels[i + 1]} << 8 |
                   image.pixels[i + 2]);
  }
  return colours.size();
}

int count_in_row(const gr::RgbaImage& image, int y, const Pixel& colour) {
  int n = 0;
  for (int x = 0; x < image.width; ++x) n += same_rgb(image.at(x, y), colour) ? 1 : 0;
  return n;
}

int count_in_column(const gr::RgbaImage& image, int x, const Pixel& colour) {
  int n = 0;
  for (int y = 0; y < image.height; ++y) n += same_rgb(image.at(x, y), colour) ? 1 : 0;
  return n;
}

const Pixel background = rgb(20, 24, 32);
const Pixel red = rgb(255, 0, 0);
const Pixel green = rgb(0, 255, 0);
const Pixel blue = rgb(0, 0, 255);

// World square [0, 256]^2 seen by a 256x256 frame: one world unit per pixel, so world (x, y) is
// pixel column x, row 255 - y from the top.
//  - a red disk of radius 32 at the centre,
//  - a green disk of radius 8 at world (32, 224): near the top-left corner of the image,
//  - a blue segment 9 pixels wide from (16, 40) to (240, 40), over the disks.
vtkSmartPointer<vtkRenderer> known_scene() {
  auto renderer = vtkSmartPointer<vtkRenderer>::New();
  renderer->SetBackground(20 / 255.0, 24 / 255.0, 32 / 255.0);
  const std::vector<gr::Disk> disks{{128, 128, 32, {255, 0, 0}}, {32, 224, 8, {0, 255, 0}}};
  renderer->AddActor(gr::make_disks_actor(disks, 128));
  const std::vector<gr::Segment> lines{{16, 40, 240, 40, {0, 0, 255}}};
  renderer->AddActor(gr::make_segments_actor(lines, 9.0f, 0.5));
  gr::set_world_camera(*renderer, 0, 0, 256, 256);
  return renderer;
}

TEST(OffscreenFrame, RejectsEmptySizes) {
  EXPECT_THROW(gr::OffscreenFrame(0, 10), std::invalid_argument);
  EXPECT_THROW(gr::OffscreenFrame(10, -1), std::invalid_argument);
  gr::OffscreenFrame frame(4, 4);
  EXPECT_THROW(frame.resize(0, 0), std::invalid_argument);
  EXPECT_EQ(frame.width(), 4);
}

TEST(OffscreenFrame, CreatesTheContextOnlyOnTheFirstFrame) {
  gr::OffscreenFrame frame(64, 48);
  EXPECT_FALSE(frame.has_context());
  EXPECT_TRUE(frame.gl_version().empty());
  frame.resize(32, 32);
  EXPECT_FALSE(frame.has_context());

  auto renderer = known_scene();
  const gr::RgbaImage image = frame.render(*renderer);
  EXPECT_TRUE(frame.has_context());
  EXPECT_EQ(image.width, 32);
  EXPECT_EQ(image.height, 32);
  EXPECT_EQ(image.pixels.size(), 32u * 32u * 4u);
  EXPECT_NE(frame.gl_version().find("Mesa"), std::string::npos) << frame.gl_version();
  EXPECT_FALSE(frame.gl_renderer().empty());
  RecordProperty("gl_version", frame.gl_version());
  RecordProperty("gl_renderer", frame.gl_renderer());
}

TEST(OffscreenFrame, DrawsKnownGeometryAtKnownPixels) {
  gr::OffscreenFrame frame(256, 256);
  auto renderer = known_scene();
  const gr::RgbaImage image = frame.render(*renderer);
  write_png(image, output_dir / "known_scene.png");

  // Not blank: background, red, green, blue all present.
  EXPECT_GE(distinct_colours(image), 4u);

  // The red disk: centre red, diameter 64 pixels along its middle row and column.
  EXPECT_TRUE(same_rgb(image.at(128, 127), red)) << show(image.at(128, 127));
  EXPECT_NEAR(count_in_row(image, 127, red), 64, 2);
  EXPECT_NEAR(count_in_column(image, 128, red), 64, 2);
  EXPECT_TRUE(same_rgb(image.at(128 + 36, 127), background)) << show(image.at(128 + 36, 127));

  // Rows top first: the green disk at world (32, 224) is near the top-left of the image.
  EXPECT_TRUE(same_rgb(image.at(32, 255 - 224), green)) << show(image.at(32, 31));
  EXPECT_TRUE(same_rgb(image.at(32, 224), background)) << show(image.at(32, 224));
  EXPECT_NEAR(count_in_row(image, 31, green), 16, 2);

  // The blue segment at world y = 40 (row 215 from the top), 9 pixels wide, 224 long.
  EXPECT_TRUE(same_rgb(image.at(128, 215), blue)) << show(image.at(128, 215));
  EXPECT_NEAR(count_in_column(image, 128, blue), 9, 1);
  EXPECT_NEAR(count_in_row(image, 215, blue), 224, 2);

  // Corners are background; the frame is opaque.
  for (auto [x, y] : {std::pair{0, 0}, {255, 0}, {0, 255}, {255, 255}}) {
    EXPECT_TRUE(same_rgb(image.at(x, y), background)) << x << "," << y << " " << show(image.at(x, y));
    EXPECT_EQ(image.at(x, y)[3], 255);
  }
}

TEST(OffscreenFrame, DrawsABusySceneWithText) {
  gr::OffscreenFrame frame(256, 256);
  gr::SyntheticSceneOptions options;  // 100 disks, 200 wide lines, red marker disk, text
  auto renderer = gr::make_synthetic_scene(options);
  const gr::RgbaImage image = frame.render(*renderer);
  const auto png = output_dir / "busy_scene.png";
  write_png(image, png);

  EXPECT_GE(distinct_colours(image), 100u);
  // The marker disk (radius 100/8 world = 32 pixels) is on top at the centre.
  EXPECT_TRUE(same_rgb(image.at(128, 128), red)) << show(image.at(128, 128));
  EXPECT_TRUE(same_rgb(image.at(128 + 25, 128), red)) << show(image.at(153, 128));

  // Yellow text in the bottom-left corner (antialiased: count near-yellow pixels).
  int yellow = 0;
  for (int y = 256 - 40; y < 256; ++y) {
    for (int x = 0; x < 140; ++x) yellow += same_rgb(image.at(x, y), rgb(255, 255, 0), 40) ? 1 : 0;
  }
  EXPECT_GT(yellow, 100);
  int yellow_elsewhere = 0;
  for (int y = 0; y < 200; ++y) {
    for (int x = 0; x < 256; ++x) yellow_elsewhere += same_rgb(image.at(x, y), rgb(255, 255, 0), 40) ? 1 : 0;
  }
  EXPECT_LT(yellow_elsewhere, yellow / 4);

  // The PNG reads back to the same pixels.
  ASSERT_TRUE(std::filesystem::exists(png));
  const gr::RgbaImage back = gr::read_png(png);
  EXPECT_EQ(back.width, 256);
  EXPECT_EQ(back.height, 256);
  EXPECT_TRUE(back == image);
}

TEST(OffscreenFrame, RendersDeterministically) {
  gr::OffscreenFrame frame(256, 256);
  auto renderer = gr::make_synthetic_scene({});
  const gr::RgbaImage first = frame.render(*renderer);
  const gr::RgbaImage second = frame.render(*renderer);
  EXPECT_TRUE(first == second);

  // A fresh context and a fresh scene built from the same seed give the same pixels too.
  gr::OffscreenFrame other(256, 256);
  auto renderer2 = gr::make_synthetic_scene({});
  EXPECT_TRUE(other.render(*renderer2) == first);

  // ... and a different seed does not.
  gr::SyntheticSceneOptions changed;
  changed.seed = 2;
  auto renderer3 = gr::make_synthetic_scene(changed);
  EXPECT_FALSE(other.render(*renderer3) == first);
}

TEST(OffscreenFrame, ResizesBetweenFrames) {
  gr::OffscreenFrame frame(256, 256);
  auto renderer = known_scene();
  const gr::RgbaImage square = frame.render(*renderer);

  frame.resize(320, 200);
  const gr::RgbaImage wide = frame.render(*renderer);
  ASSERT_EQ(wide.width, 320);
  ASSERT_EQ(wide.height, 200);
  ASSERT_EQ(wide.pixels.size(), 320u * 200u * 4u);
  write_png(wide, output_dir / "known_scene_320x200.png");
  // The world height (256) now fills 200 rows: the disk (diameter 64) spans 50 pixels, centred.
  EXPECT_TRUE(same_rgb(wide.at(160, 100), red)) << show(wide.at(160, 100));
  EXPECT_NEAR(count_in_row(wide, 100, red), 50, 2);
  EXPECT_NEAR(count_in_column(wide, 160, red), 50, 2);
  EXPECT_TRUE(same_rgb(wide.at(0, 0), background));
  EXPECT_TRUE(same_rgb(wide.at(319, 199), background));

  frame.resize(64, 64);
  const gr::RgbaImage small = frame.render(*renderer);
  ASSERT_EQ(small.width, 64);
  EXPECT_TRUE(same_rgb(small.at(32, 32), red)) << show(small.at(32, 32));
  EXPECT_NEAR(count_in_row(small, 32, red), 16, 2);

  frame.resize(256, 256);
  EXPECT_TRUE(frame.render(*renderer) == square);
}

TEST(OffscreenFrame, SeveralFramesCoexist) {
  gr::OffscreenFrame a(128, 128);
  gr::OffscreenFrame b(96, 64);
  auto scene_a = known_scene();
  gr::SyntheticSceneOptions options;
  options.text.clear();
  auto scene_b = gr::make_synthetic_scene(options);

  const gr::RgbaImage a1 = a.render(*scene_a);
  const gr::RgbaImage b1 = b.render(*scene_b);
  const gr::RgbaImage a2 = a.render(*scene_a);
  const gr::RgbaImage b2 = b.render(*scene_b);
  EXPECT_TRUE(a1 == a2);
  EXPECT_TRUE(b1 == b2);
  EXPECT_TRUE(same_rgb(a2.at(64, 64), red)) << show(a2.at(64, 64));
  EXPECT_TRUE(same_rgb(b2.at(48, 32), red)) << show(b2.at(48, 32));

  // A frame can be moved and keeps rendering.
  gr::OffscreenFrame moved = std::move(a);
  EXPECT_TRUE(moved.render(*scene_a) == a1);
}

TEST(OffscreenFrame, SwitchesRenderers) {
  gr::OffscreenFrame frame(128, 128);
  auto known = known_scene();
  auto busy = gr::make_synthetic_scene({});
  const gr::RgbaImage k1 = frame.render(*known);
  const gr::RgbaImage b1 = frame.render(*busy);
  const gr::RgbaImage k2 = frame.render(*known);
  EXPECT_FALSE(k1 == b1);
  EXPECT_TRUE(k1 == k2);
}

TEST(OffscreenFrame, CompatibilityProfileRendersTheSame) {
  gr::OffscreenFrame core(256, 256, gr::GlProfile::Core32);
  gr::OffscreenFrame compat(256, 256, gr::GlProfile::Compatibility);
  auto renderer = known_scene();
  const gr::RgbaImage a = core.render(*renderer);
  auto renderer2 = known_scene();
  const gr::RgbaImage b = compat.render(*renderer2);
  EXPECT_TRUE(same_rgb(b.at(128, 127), red)) << show(b.at(128, 127));
  EXPECT_NEAR(count_in_column(b, 128, blue), 9, 1);
  EXPECT_NE(core.gl_version(), compat.gl_version());
  RecordProperty("compat_gl_version", compat.gl_version());
}

TEST(OffscreenFrame, TooLargeAFrameFailsCleanly) {
  gr::OffscreenFrame frame(100000, 1);
  auto renderer = known_scene();
  EXPECT_THROW(frame.render(*renderer), gr::HeadlessContextError);
  EXPECT_FALSE(frame.has_context());
  // The same object works once given a sane size.
  frame.resize(32, 32);
  const gr::RgbaImage image = frame.render(*renderer);
  EXPECT_TRUE(same_rgb(image.at(16, 16), red)) << show(image.at(16, 16));
  // Too large after a good frame: an error, the context stays usable.
  frame.resize(1, 100000);
  EXPECT_THROW(frame.render(*renderer), gr::HeadlessContextError);
  EXPECT_TRUE(frame.has_context());
  frame.resize(32, 32);
  EXPECT_TRUE(frame.render(*renderer) == image);
}

TEST(Png, RejectsMissingFilesAndEmptyImages) {
  EXPECT_THROW(gr::read_png(output_dir / "does_not_exist.png"), std::runtime_error);
  EXPECT_THROW(gr::write_png(gr::RgbaImage{}, output_dir / "empty.png"), std::invalid_argument);
}

TEST(Png, RoundTripsRgba) {
  gr::RgbaImage image;
  image.width = 3;
  image.height = 2;
  image.pixels = {255, 0, 0, 255,  0, 255, 0, 255,  0, 0, 255, 255,
                  1, 2, 3, 4,      50, 60, 70, 128, 255, 255, 255, 0};
  const auto path = output_dir / "tiny.png";
  gr::write_png(image, path);
  const gr::RgbaImage back = gr::read_png(path);
  EXPECT_TRUE(back == image);
  EXPECT_EQ(back.at(0, 0), (Pixel{255, 0, 0, 255}));
  EXPECT_EQ(back.at(1, 1), (Pixel{50, 60, 70, 128}));
}

}  // namespace

namespace {

TEST(OffscreenFrame, CanBeDestroyedAfterAFailedResize) {
  auto renderer = known_scene();
  {
    gr::OffscreenFrame frame(32, 32);
    (void)frame.render(*renderer);
    frame.resize(100000, 1);
    EXPECT_THROW(frame.render(*renderer), gr::HeadlessContextError);
  }  // destroyed with an impossible size pending: no throw, no crash
  gr::OffscreenFrame next(32, 32);
  const gr::RgbaImage image = next.render(*renderer);
  EXPECT_TRUE(same_rgb(image.at(16, 16), red)) << show(image.at(16, 16));
}

}  // namespace
