// The increment-field layer and its data: arrows from each centre along the particle's
// incremental displacement (the largest one mean particle size long), a disk at the centre
// coloured by its incremental rotation, nothing when off or without a field; the field made from
// two configurations of the engine (a probe's increment) or from per-particle vectors (a mode).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/cell.hpp"
#include "engine/rve.hpp"
#include "render/frames.hpp"
#include "render/increment_field.hpp"
#include "tests/render/image_compare.hpp"
#include "tests/render/render_test_env.hpp"
#include "tests/render/scene_fixtures.hpp"

namespace gr = granbend::render;
namespace gt = granbend::test;
using granbend::Vec2;
using granbend::World;

namespace {

using granbend::test::output_dir;

// Four separate circles with displacements in every quadrant, of different lengths, and
// rotations of both signs: an arrow drawn backwards, mirrored, unscaled or left out fails.
struct FourParticles {
  gr::Snapshot snapshot;
  std::vector<double> ux{1.0e-4, -0.5e-4, -0.6e-4, 0.25e-4};
  std::vector<double> uy{0.3e-4, 0.8e-4, -0.6e-4, -0.9e-4};
  std::vector<double> turn{2.0e-4, -1.0e-4, 0.5e-4, -2.0e-4};
};

FourParticles four_particles() {
  FourParticles f;
  const granbend::ShapeSpec disk{};
  std::vector<gt::Placed> bodies;
  for (int k = 0; k < 4; ++k) bodies.push_back({disk, 1.0, {3.0 * (k % 2), 3.0 * (k / 2)}, 0.0});
  f.snapshot = gr::make_snapshot(gt::place(bodies), nullptr, nullptr, nullptr);
  f.snapshot.increment = gr::increment_from_vectors(f.ux, f.uy, f.turn, "test mode");
  return f;
}

gr::SceneOptions field_only() {
  gr::SceneOptions o;
  o.increment_field = true;
  o.force_chains = o.keys = o.text = o.particle_edges = false;
  return o;
}

double largest(const FourParticles& f) {
  double m = 0.0;
  for (std::size_t k = 0; k < f.ux.size(); ++k) m = std::max(m, std::hypot(f.ux[k], f.uy[k]));
  return m;
}

// The arrow colour's pixels within `radius` pixels of `centre` (pixel coordinates): their mean
// offset (world orientation, y up), the farthest and how many.
struct ArrowPixels {
  Vec2 sum = Vec2::Zero();
  double reach = 0.0;
  int count = 0;
};
ArrowPixels arrow_pixels(const gr::RgbaImage& image, const Vec2& centre, double radius) {
  ArrowPixels a;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const Vec2 d(x + 0.5 - centre.x(), centre.y() - (y + 0.5));  // rows run down, world y up
      if (d.norm() < radius && gt::near_rgb(image.at(x, y), gr::palette::increment_arrow, 2)) {
        a.sum += d;
        a.reach = std::max(a.reach, d.norm());
        ++a.count;
      }
    }
  return a;
}

}  // namespace

// The mean of an arrow's pixels, seen from its particle's centre, points along the displacement;
// the farthest of them is where the tip should be (the largest arrow one mean size long).
TEST(IncrementField, ArrowsPointAlongEachParticlesDisplacement) {
  const FourParticles f = four_particles();
  gr::FrameRenderer frames(400, 400);
  const gr::RgbaImage image = frames.render(f.snapshot, field_only());
  write_png(image, output_dir / "increment_field_arrows.png");
  ASSERT_TRUE(frames.scene().is_built(gr::Layer::IncrementField));
  const double ppu = 1.0 / frames.scene().world_per_pixel();
  const double scale = f.snapshot.mean_size / largest(f);  // world length per unit displacement
  double worst_angle = 0.0, worst_length = 0.0;
  for (std::size_t k = 0; k < 4; ++k) {
    SCOPED_TRACE(k);
    const Vec2 c = frames.scene().world_to_pixel(f.snapshot.particles[k].position);
    const Vec2 u(f.ux[k], f.uy[k]);
    const double length_px = scale * u.norm() * ppu;
    const ArrowPixels a = arrow_pixels(image, c, 1.2 * length_px + 2.0);
    ASSERT_GT(a.count, 10);
    const double error = std::abs(std::remainder(std::atan2(a.sum.y(), a.sum.x()) - std::atan2(u.y(), u.x()), 2.0 * granbend::kPi));
    worst_angle = std::max(worst_angle, error);
    worst_length = std::max(worst_length, std::abs(a.reach - length_px));
    EXPECT_LT(error, 0.01);  // measured: up to 0.0009 rad (about 10x below)
    EXPECT_NEAR(a.reach, length_px, 2.0);  // the tip, within the pixels that rasterisation rounds to
  }
  std::printf("arrow direction error up to %.4f rad, tip within %.2f px\n", worst_angle, worst_length);
}

// The reference |du| is a quantile of all (the largest by default, of four), and arrows longer
// than increment_arrow_max mean sizes are cut there: a probe's few loose membrane particles or a
// mode's one rolling particle would otherwise shrink every other arrow to a dot.
TEST(IncrementField, ArrowsAreScaledByAQuantileAndCut) {
  FourParticles f = four_particles();
  // |du| of 1, 2, 4 and 8e-5, each pointing away from the others (diagonally outwards).
  const double magnitude[4] = {1e-5, 2e-5, 4e-5, 8e-5};
  std::vector<double> norms;
  for (std::size_t k = 0; k < 4; ++k) {
    const Vec2 out = Vec2(k % 2 == 0 ? -1.0 : 1.0, k / 2 == 0 ? -1.0 : 1.0).normalized();
    f.snapshot.increment->displacement[k] = magnitude[k] * out;
    norms.push_back(magnitude[k]);
  }
  const std::vector<double> sorted(norms);
  gr::SceneOptions o = field_only();
  o.increment_quantile = 0.34;  // nearest rank 1 of 0..3: the second smallest |du|, 2e-5 -> 1 D
  o.increment_arrow_max = 1.5;  // 4e-5 and 8e-5 (2 D and 4 D) are cut to 1.5 D
  gr::FrameRenderer frames(400, 400);
  const gr::RgbaImage image = frames.render(f.snapshot, o);
  const double ppu = 1.0 / frames.scene().world_per_pixel();
  int cut = 0;
  for (std::size_t k = 0; k < 4; ++k) {
    SCOPED_TRACE(k);
    const double length = std::min(norms[k] / sorted[1], 1.5) * f.snapshot.mean_size * ppu;
    cut += norms[k] / sorted[1] > 1.5 ? 1 : 0;
    const ArrowPixels a = arrow_pixels(image, frames.scene().world_to_pixel(f.snapshot.particles[k].position), 1.2 * length + 2.0);
    EXPECT_NEAR(a.reach, length, 2.0);
  }
  EXPECT_EQ(cut, 2);
}

// Opposite to its arrow, the disk at each centre has the colour of the particle's rotation on the
// diverging map (a fixed range, so that the colour is known).
TEST(IncrementField, DisksShowEachParticlesRotation) {
  const FourParticles f = four_particles();
  gr::SceneOptions o = field_only();
  o.increment_rotation_range = 2.0e-4;
  gr::FrameRenderer frames(400, 400);
  const gr::RgbaImage image = frames.render(f.snapshot, o);
  for (std::size_t k = 0; k < 4; ++k) {
    SCOPED_TRACE(k);
    const Vec2 dir = Vec2(f.ux[k], f.uy[k]).normalized();
    const Vec2 behind = f.snapshot.particles[k].position - 0.12 * f.snapshot.particles[k].size * dir;
    const Vec2 p = frames.scene().world_to_pixel(behind);
    const gr::Rgb8 expected = gr::map_colour(gr::ColourMap::CoolWarm, gr::diverging_t(f.turn[k], 2.0e-4));
    EXPECT_TRUE(gt::near_rgb(image.at(static_cast<int>(p.x()), static_cast<int>(p.y())), expected, 2));
  }
  // The two saturated ends (rotations of +-2e-4) are there.
  EXPECT_GT(gt::count_colour(image, gr::map_colour(gr::ColourMap::CoolWarm, 1.0)), 50u);
  EXPECT_GT(gt::count_colour(image, gr::map_colour(gr::ColourMap::CoolWarm, 0.0)), 50u);
}

TEST(IncrementField, OffOrWithoutAFieldLeavesNoPixelsOfItsColour) {
  FourParticles f = four_particles();
  gr::FrameRenderer frames(300, 300);
  gr::SceneOptions o = field_only();
  o.keys = true;  // the key's arrow swatch is of the same colour
  EXPECT_GT(gt::count_colour(frames.render(f.snapshot, o), gr::palette::increment_arrow, 2), 100u);
  EXPECT_GT(frames.scene().key_items(), 1);

  o.increment_field = false;  // the default
  EXPECT_FALSE(gr::SceneOptions{}.increment_field);
  EXPECT_EQ(gt::count_colour(frames.render(f.snapshot, o), gr::palette::increment_arrow, 2), 0u);
  EXPECT_FALSE(frames.scene().is_built(gr::Layer::IncrementField));
  EXPECT_EQ(frames.scene().layer_geometry(gr::Layer::IncrementField), nullptr);

  o.increment_field = true;
  gr::Snapshot none = f.snapshot;
  none.increment.reset();
  EXPECT_EQ(gt::count_colour(frames.render(none, o), gr::palette::increment_arrow, 2), 0u);
  EXPECT_FALSE(frames.scene().is_built(gr::Layer::IncrementField));
  gr::Snapshot other_world = f.snapshot;  // a field of another particle count is not drawn
  other_world.increment->displacement.pop_back();
  other_world.increment->rotation.pop_back();
  frames.render(other_world, o);
  EXPECT_FALSE(frames.scene().is_built(gr::Layer::IncrementField));
}

TEST(IncrementField, UpdatesInPlaceWhileTheParticlesStay) {
  FourParticles f = four_particles();
  gr::FrameRenderer frames(200, 200);
  frames.render(f.snapshot, field_only());
  vtkPolyData* arrows = frames.scene().layer_geometry(gr::Layer::IncrementField);
  ASSERT_NE(arrows, nullptr);
  for (Vec2& u : f.snapshot.increment->displacement) u = Vec2(-u.y(), u.x());  // turned by 90 degrees
  const gr::RgbaImage turned = frames.render(f.snapshot, field_only());
  EXPECT_EQ(frames.scene().stats(gr::Layer::IncrementField).builds, 1);
  EXPECT_EQ(frames.scene().stats(gr::Layer::IncrementField).updates, 1);
  EXPECT_EQ(frames.scene().layer_geometry(gr::Layer::IncrementField), arrows);
  EXPECT_TRUE(turned == gr::render_frame(f.snapshot, field_only(), 200, 200));  // as a fresh scene draws it
}

// A probe's increment: current minus reference, to the nearest image in a periodic cell.
TEST(IncrementField, ProbeIncrementFromTwoConfigurations) {
  const auto& c = gt::bending_case();
  const granbend::Configuration after = granbend::snapshot_configuration(c.after);
  const gr::IncrementField f = gr::increment_between(c.reference, after, gr::kProbeIncrementLabel);
  ASSERT_EQ(f.count(), c.after.particles.count());
  EXPECT_EQ(f.label, "probe increment");
  double largest = 0.0;
  for (std::size_t k = 0; k < f.count(); ++k) {
    EXPECT_EQ(f.displacement[k], Vec2(after.x[k] - c.reference.x[k], after.y[k] - c.reference.y[k]));
    EXPECT_EQ(f.rotation[k], after.theta[k] - c.reference.theta[k]);
    largest = std::max(largest, f.displacement[k].norm());
  }
  EXPECT_GT(largest, 0.0);
  // The snapshot's displacement magnitude is the same field's.
  const gr::Snapshot s = gr::make_snapshot(c.after, &c.boundary, &c.rve, &c.reference);
  for (std::size_t k = 0; k < f.count(); ++k) EXPECT_NEAR(s.particles[k].displacement, f.displacement[k].norm(), 1e-15);

  granbend::Cell cell;
  cell.periodic = true;
  cell.lx = 10.0;
  cell.ly = 8.0;
  const granbend::Configuration a{{9.9, 1.0}, {0.1, 4.0}, {0.0, 0.0}}, b{{0.05, 1.2}, {7.95, 4.0}, {0.1, -0.2}};
  const gr::IncrementField wrapped = gr::increment_between(a, b, "wrapped", &cell);
  EXPECT_NEAR(wrapped.displacement[0].x(), 0.15, 1e-12);  // across the right edge, not -9.85
  EXPECT_NEAR(wrapped.displacement[0].y(), -0.15, 1e-12);
  EXPECT_NEAR(wrapped.displacement[1].x(), 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(wrapped.rotation[1], -0.2);

  const granbend::Configuration fewer{{0.0}, {0.0}, {0.0}};
  EXPECT_THROW(gr::increment_between(a, fewer, "x"), std::invalid_argument);
  EXPECT_THROW(gr::increment_from_vectors({1.0, 2.0}, {1.0}, {0.0, 0.0}, "x"), std::invalid_argument);
  const gr::IncrementField mode = gr::increment_from_vectors({1.0, 2.0}, {3.0, 4.0}, {5.0, 6.0}, "mode");
  EXPECT_EQ(mode.displacement[1], Vec2(2.0, 4.0));
  EXPECT_EQ(mode.rotation[1], 6.0);
}
