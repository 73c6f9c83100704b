// scene_frame_probe: time headless frames of the workbench's scene (Snapshot -> Scene ->
// OffscreenFrame) on an engine assembly (built with -DGRANBEND_BUILD_RENDER_PROBE=ON).
//
//   scene_frame_probe [--size 1024] [--frames 20] [--lattice 64 | --tiled 4] [--count 256]
//                     [--shape circle|oval|nobby] [--no-forces] [--no-edges]
//                     [--points-per-radian 8 | --auto-resolution] [--draw-only] [--all] [--png out.png]
//
// --lattice R (default 64): an R x R hexagonal lattice of equal disks (R^2 particles, 3 R^2
//   contacts), lightly compressed.
// --tiled T: an isotropic random packing of --count particles (default 256, --shape), tiled
//   T x T into a periodic cell T times larger (T^2 * count particles), contacts re-evaluated.
// Each timed frame makes a new Snapshot of the world after moving every particle a little (so
// every point is rewritten: the in-place update path), updates the scene and draws + reads back
// the frame (--draw-only: the same scene redrawn, nothing updated: the GPU-side cost alone).
// Reported: the first frame (GL context, shader compilation), then the median, min and
// max of the next --frames frames, split into snapshot, scene update and draw.
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "engine/packing.hpp"
#include "engine/rve.hpp"
#include "engine/world.hpp"
#include "render/frames.hpp"

namespace gr = granbend::render;
using namespace granbend;

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

void evaluate(World& w) {
  update_time_step(w);
  update_pairs(w);
  update_geometry(w);
  collide(w);
}

World tiled(const World& base, int tiles) {
  World w;
  w.params = base.params;
  w.cell = base.cell;
  w.cell.lx *= tiles;
  w.cell.ly *= tiles;
  for (const ShapeSpec& spec : base.shape_specs) add_shape(w, spec);
  const Particles& p = base.particles;
  for (int ty = 0; ty < tiles; ++ty)
    for (int tx = 0; tx < tiles; ++tx)
      for (std::size_t k = 0; k < p.count(); ++k)
        add_particle(w, p.shape[k], p.size[k], {p.x[k] + tx * base.cell.lx, p.y[k] + ty * base.cell.ly}, p.theta[k]);
  evaluate(w);
  return w;
}

struct Stats {
  double median, min, max;
};
Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v.front(), v.back()};
}

}  // namespace

int main(int argc, char** argv) {
  int size = 1024, frames = 20, lattice = 64, tiles = 0;
  std::size_t count = 256;
  ShapeKind shape = ShapeKind::Circle;
  bool forces = true, all = false, edges = true, draw_only = false;
  double points_per_radian = 8.0;
  std::string png;
  bool no_forces = false, no_edges = false, auto_resolution = false;
  std::string shape_name = "circle";
  CLI::App app{"Frame time of the real scene (render/scene.hpp) at a given size, median of N frames"};
  app.add_option("--size", size, "Frame width and height in pixels")->capture_default_str();
  app.add_option("--frames", frames, "Timed frames after the first")->check(CLI::PositiveNumber)->capture_default_str();
  auto* lattice_opt = app.add_option("--lattice", lattice, "Hexagonal lattice of R x R disks")->capture_default_str();
  app.add_option("--tiled", tiles, "Tile a packing T x T instead of the lattice")->excludes(lattice_opt);
  app.add_option("--count", count, "Particles of the tiled packing")->capture_default_str();
  app.add_option("--shape", shape_name, "Shape of the tiled packing")->check(CLI::IsMember({"circle", "oval", "nobby"}));
  app.add_flag("--no-forces", no_forces, "No force chains");
  app.add_flag("--no-edges", no_edges, "No particle outlines");
  auto* ppr = app.add_option("--points-per-radian", points_per_radian, "Outline resolution")->capture_default_str();
  app.add_flag("--auto-resolution", auto_resolution, "Outline resolution from the frame size")->excludes(ppr);
  app.add_flag("--draw-only", draw_only, "Time only drawing and read-back");
  app.add_flag("--all", all, "Print every frame time");
  app.add_option("--png", png, "Write the last frame here");
  CLI11_PARSE(app, argc, argv);
  parse_shape_kind(shape_name, shape);
  forces = !no_forces;
  edges = !no_edges;
  if (auto_resolution) points_per_radian = -1.0;
  try {
    const Clock::time_point t_build = Clock::now();
    World world;
    std::string what;
    if (tiles > 0) {
      PackingParams pp;
      pp.count = count;
      pp.seed = 1;
      pp.shape.kind = shape;
      pp.relax.force_ratio = 1e-3;
      world = tiled(make_isotropic_packing(pp, WorldParams{}), tiles);
      what = "tiled packing " + std::to_string(tiles) + "x" + std::to_string(tiles) + " of " + std::to_string(count) + " " +
             std::string(to_string(shape)) + "s";
    } else {
      world = make_hex_lattice(lattice, lattice, 1.0, 0.01, WorldParams{});
      evaluate(world);
      what = "hex lattice " + std::to_string(lattice) + "x" + std::to_string(lattice);
    }
    const double build_ms = ms_since(t_build);
    std::printf("assembly: %s, %zu particles, %zu contacts (built in %.0f ms)\n", what.c_str(), world.particles.count(),
                world.contacts.size(), build_ms);

    if (points_per_radian <= 0.0) points_per_radian = gr::outline_points_per_radian_for(world, size);
    std::printf("outline: %.2f points per radian\n", points_per_radian);
    gr::SceneOptions options;
    options.force_chains = forces;
    options.particle_edges = edges;
    options.orientation = all;
    options.text = true;
    const Configuration reference = snapshot_configuration(world);
    options.rotation = all;

    gr::FrameRenderer renderer(size, size);
    gr::SnapshotText text{"probe", what, 0.0, {}};
    Clock::time_point t0 = Clock::now();
    gr::Snapshot snap = gr::make_snapshot(world, nullptr, nullptr, &reference, text, points_per_radian);
    const double first_snapshot = ms_since(t0);
    t0 = Clock::now();
    const gr::RgbaImage& first = renderer.render(snap, options);
    const double first_frame = ms_since(t0);
    std::printf("first frame: %.1f ms (snapshot %.1f ms; %zu outline points; GL %s, %s)\n", first_frame, first_snapshot,
                snap.outline_points.size(), renderer.frame().gl_version().c_str(), renderer.frame().gl_renderer().c_str());
    if (!png.empty()) gr::write_png(first, png);

    std::vector<double> total, snapshot, update, draw;
    for (int f = 0; f < frames; ++f) {
      for (std::size_t k = 0; k < world.particles.count(); ++k) {  // a small motion: every point changes
        world.particles.x[k] += 1e-4 * (static_cast<double>((k * 7 + static_cast<std::size_t>(f)) % 5) - 2.0);
        world.particles.theta[k] += 1e-3;
      }
      const Clock::time_point a = Clock::now();
      if (!draw_only) snap = gr::make_snapshot(world, nullptr, nullptr, &reference, text, points_per_radian);
      const Clock::time_point b = Clock::now();
      renderer.scene().set_viewport_size(size, size);
      if (!draw_only) renderer.scene().update(snap, options);
      const Clock::time_point c = Clock::now();
      gr::RgbaImage image;
      renderer.frame().render(renderer.scene().renderer(), image);
      const Clock::time_point d = Clock::now();
      snapshot.push_back(std::chrono::duration<double, std::milli>(b - a).count());
      update.push_back(std::chrono::duration<double, std::milli>(c - b).count());
      draw.push_back(std::chrono::duration<double, std::milli>(d - c).count());
      total.push_back(std::chrono::duration<double, std::milli>(d - a).count());
    }
    const Stats t = stats(total), s = stats(snapshot), u = stats(update), r = stats(draw);
    const gr::LayerStats ps = renderer.scene().stats(gr::Layer::Particles);
    std::printf("%d frames at %dx%d (force chains %s): median %.1f ms (min %.1f, max %.1f)\n", frames, size, size,
                forces ? "on" : "off", t.median, t.min, t.max);
    std::printf("  make_snapshot median %.1f ms, Scene::update %.1f ms, draw + read-back %.1f ms (min %.1f, max %.1f)\n",
                s.median, u.median, r.median, r.min, r.max);
    std::printf("  particle layer: %d build(s), %d in-place update(s)\n", ps.builds, ps.updates);
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    std::printf("  peak memory %.0f MB\n", static_cast<double>(usage.ru_maxrss) / 1024.0);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scene_frame_probe: %s\n", e.what());
    return 1;
  }
  return 0;
}
