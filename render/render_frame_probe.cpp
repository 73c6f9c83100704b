// render_frame_probe: time headless frames of a synthetic scene (built with
// -DGRANBEND_BUILD_RENDER_PROBE=ON). Each timed frame moves the camera a little so that VTK
// really redraws, and includes the read-back into RGBA8.
//
//   render_frame_probe [--size 1024] [--disks 4096] [--sides 32] [--lines 5000] [--line-width 3]
//                      [--frames 20] [--compat] [--stress] [--png out.png]
//
// Default scene: a packing-like picture, disks covering about 80% of the frame once (radius
// 0.6-1.0% of the world) and contact-like segments (up to 2% of the world per axis).
// --stress: the test scene's sizes instead (radius 0.5-3%, segments up to 10%): about five
// layers of disks over every pixel, a fill-rate test.
#include "render/offscreen_frame.hpp"
#include "render/synthetic_scene.hpp"

#include <vtkCamera.h>
#include <vtkRenderer.h>

#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

namespace gr = granbend::render;

int main(int argc, char** argv) {
  int size = 1024, frames = 20;
  gr::SyntheticSceneOptions options;
  options.disks = 4096;
  options.segments = 5000;
  options.line_width = 3.0f;
  options.disk_radius_min = 0.006;
  options.disk_radius_max = 0.010;
  options.segment_extent = 0.02;
  gr::GlProfile profile = gr::GlProfile::Core32;
  std::string png;
  bool compat = false, stress = false;
  CLI::App app{"Frame time of a synthetic scene (disks + wide lines) through OSMesa, median of N frames"};
  app.add_option("--size", size, "Frame width and height in pixels")->capture_default_str();
  app.add_option("--disks", options.disks, "Filled disks")->capture_default_str();
  app.add_option("--lines", options.segments, "Wide coloured segments")->capture_default_str();
  app.add_option("--sides", options.disk_sides, "Polygon sides per disk")->capture_default_str();
  app.add_option("--line-width", options.line_width, "Line width in pixels")->capture_default_str();
  app.add_option("--frames", frames, "Timed frames after the first")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_flag("--compat", compat, "Compatibility profile instead of core 3.2");
  app.add_flag("--stress", stress, "Overlapping large disks and long lines");
  app.add_option("--png", png, "Write the last frame here");
  CLI11_PARSE(app, argc, argv);
  if (compat) profile = gr::GlProfile::Compatibility;
  if (stress) {
    options.disk_radius_min = 0.005;
    options.disk_radius_max = 0.03;
    options.segment_extent = 0.1;
  }

  try {
    using clock = std::chrono::steady_clock;
    const auto ms = [](clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); };

    const auto t0 = clock::now();
    auto renderer = gr::make_synthetic_scene(options);
    const auto t1 = clock::now();
    gr::OffscreenFrame frame(size, size, profile);
    gr::RgbaImage image = frame.render(*renderer);
    const auto t2 = clock::now();

    std::vector<double> times;
    vtkCamera* camera = renderer->GetActiveCamera();
    for (int f = 0; f < frames; ++f) {
      const double dx = (f % 2 == 0 ? 0.01 : -0.01) * options.world_size;
      double p[3], q[3];
      camera->GetPosition(p);
      camera->GetFocalPoint(q);
      camera->SetPosition(p[0] + dx, p[1], p[2]);
      camera->SetFocalPoint(q[0] + dx, q[1], q[2]);
      const auto a = clock::now();
      frame.render(*renderer, image);
      times.push_back(ms(clock::now() - a));
    }
    std::vector<double> sorted = times;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted.size() % 2 == 1
                              ? sorted[sorted.size() / 2]
                              : 0.5 * (sorted[sorted.size() / 2 - 1] + sorted[sorted.size() / 2]);
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);

    std::printf("gl: %s | %s\n", frame.gl_version().c_str(), frame.gl_renderer().c_str());
    std::printf("scene: %dx%d, %d disks (%d-gons, radius %.1f-%.1f px), %d lines (width %.1f px, "
                "extent up to %.0f px), marker disk, text\n", size, size, options.disks, options.disk_sides,
                options.disk_radius_min * size, options.disk_radius_max * size, options.segments,
                static_cast<double>(options.line_width), options.segment_extent * size);
    std::printf("build scene: %.1f ms; first frame (context + shaders): %.1f ms\n", ms(t1 - t0), ms(t2 - t1));
    std::printf("frames: %d, median %.1f ms, min %.1f ms, max %.1f ms\n", frames, median, sorted.front(),
                sorted.back());
    std::printf("peak RSS: %.0f MB\n", static_cast<double>(usage.ru_maxrss) / 1024.0);
    if (!png.empty()) {
      gr::write_png(image, png);
      std::printf("wrote %s\n", png.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "render_frame_probe: %s\n", e.what());
    return 1;
  }
  return 0;
}
