// The scene's content, independent of reference images: layers that are off are not built and
// leave no pixels of their colour, the RVE colour lies along the RVE polygon, the force-chain
// colour between contacting centres, the camera fits the assembly, in-place updates between
// frames (and give the same pixels as a fresh build), no GL context before the first frame.
#include <gtest/gtest.h>

#include <vtkActor2DCollection.h>
#include <vtkActorCollection.h>
#include <vtkPolyData.h>
#include <vtkRenderer.h>

#include <algorithm>
#include <cstdlib>
#include <set>

#include "tests/render/render_test_env.hpp"
#include "render/frames.hpp"
#include "tests/render/image_compare.hpp"
#include "tests/render/scene_fixtures.hpp"

namespace gr = granbend::render;
namespace gt = granbend::test;
using granbend::Vec2;
using granbend::World;

namespace {

using granbend::test::output_dir;

gr::SceneOptions everything() {
  gr::SceneOptions o;
  o.orientation = true;
  o.rotation = true;
  o.keys = false;  // colours only where the geometry is
  o.text = false;
  return o;
}

gr::Snapshot bending_snapshot() {
  const auto& c = gt::bending_case();
  return gr::make_snapshot(c.after, &c.boundary, &c.rve, &c.reference, {"test", "bending", 1e-4, {}});
}

int actor_count(gr::Scene& scene) { return scene.renderer().GetActors()->GetNumberOfItems(); }

// Pixel (column, row from the top) of a world point.
std::pair<int, int> pixel(const gr::Scene& scene, const Vec2& w) {
  const Vec2 p = scene.world_to_pixel(w);
  return {static_cast<int>(std::floor(p.x())), static_cast<int>(std::floor(p.y()))};
}

}  // namespace

TEST(Scene, NoContextBeforeTheFirstFrame) {
  gr::FrameRenderer frames(64, 64);
  EXPECT_FALSE(frames.frame().has_context());
  const gr::Snapshot s = gr::make_snapshot(gt::two_circles(), nullptr, nullptr, nullptr);
  frames.scene().update(s, gr::SceneOptions{});
  EXPECT_FALSE(frames.frame().has_context());
  const gr::RgbaImage& image = frames.render(s, gr::SceneOptions{});
  EXPECT_TRUE(frames.frame().has_context());
  EXPECT_EQ(image.width, 64);
}

TEST(Scene, LayersThatAreOffAreNotBuilt) {
  const gr::Snapshot s = bending_snapshot();
  gr::Scene scene;
  scene.set_viewport_size(256, 256);

  gr::SceneOptions o = everything();
  o.keys = true;
  o.text = true;
  scene.update(s, o);
  EXPECT_EQ(scene.built_layers().size(), 8u);  // all but the periodic cell (the world is not periodic)
  EXPECT_FALSE(scene.is_built(gr::Layer::PeriodicCell));
  EXPECT_GT(scene.key_items(), 0);

  gr::SceneOptions only_particles;
  only_particles.force_chains = only_particles.rve_through_centres = only_particles.rve_encompassing = false;
  only_particles.flexible_chain = only_particles.periodic_cell = only_particles.text = only_particles.keys = false;
  only_particles.particle_edges = false;
  scene.update(s, only_particles);
  EXPECT_EQ(scene.built_layers(), std::vector<gr::Layer>{gr::Layer::Particles});
  EXPECT_EQ(actor_count(scene), 1);
  EXPECT_EQ(scene.renderer().GetActors2D()->GetNumberOfItems(), 0);
  EXPECT_EQ(scene.key_items(), 0);
  for (gr::Layer l : {gr::Layer::ForceChains, gr::Layer::Rotation, gr::Layer::Orientation, gr::Layer::RveEncompassing,
                      gr::Layer::RveThroughCentres, gr::Layer::FlexibleChain}) {
    EXPECT_EQ(scene.layer_geometry(l), nullptr) << gr::to_string(l);
  }

  // A fresh scene with everything off builds nothing at all.
  gr::Scene empty;
  gr::SceneOptions none = only_particles;
  none.particles = false;
  empty.update(s, none);
  EXPECT_TRUE(empty.built_layers().empty());
  EXPECT_EQ(actor_count(empty), 0);
  for (int k = 0; k < gr::kLayerCount; ++k) EXPECT_EQ(empty.stats(static_cast<gr::Layer>(k)).builds, 0);

  // The rotation layer needs a reference.
  gr::Scene no_reference;
  const auto& c = gt::bending_case();
  no_reference.update(gr::make_snapshot(c.after, &c.boundary, &c.rve, nullptr), everything());
  EXPECT_FALSE(no_reference.is_built(gr::Layer::Rotation));
  EXPECT_TRUE(no_reference.is_built(gr::Layer::Particles));
}

TEST(Scene, HiddenOverlaysLeaveNoPixelsOfTheirColour) {
  const gr::Snapshot s = bending_snapshot();
  gr::FrameRenderer frames(400, 400);
  const gr::RgbaImage all = frames.render(s, everything());
  write_png(all, output_dir / "scene_everything.png");

  struct Case {
    const char* name;
    gr::Rgb8 colour;
    bool gr::SceneOptions::*flag;
  };
  const Case cases[] = {
      {"rve through centres", gr::palette::rve_through_centres, &gr::SceneOptions::rve_through_centres},
      {"rve encompassing", gr::palette::rve_encompassing, &gr::SceneOptions::rve_encompassing},
      {"flexible chain", gr::palette::flexible_chain, &gr::SceneOptions::flexible_chain},
      {"orientation", gr::palette::orientation, &gr::SceneOptions::orientation},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(k.name);
    EXPECT_GT(gt::count_colour(all, k.colour), 40u);
    gr::SceneOptions o = everything();
    o.*k.flag = false;
    const gr::RgbaImage hidden = frames.render(s, o);
    EXPECT_EQ(gt::count_colour(hidden, k.colour), 0u);
  }

  // Force chains: the colours of the strongest contact and of a sliding contact.
  std::size_t strongest = 0;
  bool sliding = false;
  for (std::size_t k = 0; k < s.contacts.size(); ++k) {
    if (s.contacts[k].fn > s.contacts[strongest].fn) strongest = k;
    sliding = sliding || s.contacts[k].sliding;
  }
  const gr::Rgb8 strong = gr::map_colour(gr::ColourMap::Force, 1.0);
  EXPECT_GT(gt::count_colour(all, strong, 3), 10u);
  if (sliding) {
    EXPECT_GT(gt::count_colour(all, gr::palette::sliding_contact), 5u);
  }
  gr::SceneOptions no_forces = everything();
  no_forces.force_chains = false;
  const gr::RgbaImage without = frames.render(s, no_forces);
  EXPECT_EQ(gt::count_colour(without, strong, 3), 0u);
  EXPECT_EQ(gt::count_colour(without, gr::palette::sliding_contact), 0u);

  // Rotation: the colour of the most turned particle's core.
  double most = 0.0;
  for (const gr::SnapshotParticle& p : s.particles) most = std::max(most, std::abs(p.rotation));
  ASSERT_GT(most, 0.0);
  const gr::Rgb8 saturated_warm = gr::map_colour(gr::ColourMap::CoolWarm, 1.0);
  const gr::Rgb8 saturated_cool = gr::map_colour(gr::ColourMap::CoolWarm, 0.0);
  EXPECT_GT(gt::count_colour(all, saturated_warm) + gt::count_colour(all, saturated_cool), 20u);
  gr::SceneOptions no_rotation = everything();
  no_rotation.rotation = false;
  const gr::RgbaImage unrotated = frames.render(s, no_rotation);
  EXPECT_EQ(gt::count_colour(unrotated, saturated_warm) + gt::count_colour(unrotated, saturated_cool), 0u);

  // Particles off: none of the role colours.
  gr::SceneOptions no_particles = everything();
  no_particles.particles = false;
  no_particles.rotation = false;
  const gr::RgbaImage bare = frames.render(s, no_particles);
  EXPECT_GT(gt::count_colour(all, gr::palette::role_rve_peripheral), 100u);
  EXPECT_EQ(gt::count_colour(bare, gr::palette::role_rve_peripheral), 0u);
  EXPECT_EQ(gt::count_colour(bare, gr::palette::particle_edge), 0u);
}

// Issue 14: a sliding contact was drawn in the sliding colour instead of by force, so a stage in
// which most contacts slide (every contact of the frictionless packing counted) showed no force
// network. Now every band is coloured by force and sliding contacts get a square on top.
TEST(Scene, ForceNetworkStaysWhenEveryContactSlides) {
  gr::Snapshot s = bending_snapshot();
  ASSERT_GT(s.contacts.size(), 20u);
  for (gr::SnapshotContact& c : s.contacts) c.sliding = true;
  gr::SceneOptions o = everything();
  o.particles = false;  // the bands and squares alone
  o.rotation = o.orientation = o.rve_through_centres = o.rve_encompassing = o.flexible_chain = false;
  gr::FrameRenderer frames(400, 400);
  const gr::RgbaImage image = frames.render(s, o);
  gr::write_png(image, output_dir / "all_sliding.png");
  // Pixels of the force colour map (any force), and of the sliding colour.
  std::vector<gr::Rgb8> map;
  for (int k = 0; k <= 50; ++k) map.push_back(gr::map_colour(gr::ColourMap::Force, k / 50.0));
  std::size_t force_coloured = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      force_coloured += std::any_of(map.begin(), map.end(), [&](const gr::Rgb8& c) { return gt::near_rgb(image.at(x, y), c, 4); });
  const std::size_t sliding = gt::count_colour(image, gr::palette::sliding_contact);
  // The strongest contacts' colour is there: with sliding drawn instead of force, none was.
  EXPECT_GT(gt::count_colour(image, gr::map_colour(gr::ColourMap::Force, 1.0), 3), 10u);
  EXPECT_GT(sliding, 5u * s.contacts.size() / 2);  // a square per contact (some overlap)
  EXPECT_GT(force_coloured, 2 * sliding);         // the squares mark the bands, they do not hide them
}

TEST(Snapshot, NoContactSlidesWithoutFriction) {
  World w = gt::bending_case().after;
  ASSERT_GT(w.contacts.size(), 20u);
  for (auto& c : w.contacts) c.sliding = true;  // as collide() marks them at a Coulomb limit of 0
  w.params.law.mu = 0.0;
  for (const gr::SnapshotContact& c : gr::make_snapshot(w, nullptr, nullptr, nullptr, {}).contacts) EXPECT_FALSE(c.sliding);
  w.params.law.mu = 0.5;
  std::size_t sliding = 0;
  for (const gr::SnapshotContact& c : gr::make_snapshot(w, nullptr, nullptr, nullptr, {}).contacts) sliding += c.sliding;
  EXPECT_GT(sliding, 20u);  // with friction the engine's flag is kept (contacts with fn > 0)
}

TEST(Scene, FrameIsNotBlank) {
  const gr::Snapshot s = bending_snapshot();
  gr::SceneOptions o;
  o.text = true;
  const gr::RgbaImage image = gr::render_frame(s, o, 300, 240);
  write_png(image, output_dir / "scene_not_blank_300x240.png");
  ASSERT_EQ(image.width, 300);
  ASSERT_EQ(image.height, 240);
  std::set<std::uint32_t> colours;
  std::size_t background = 0;
  for (std::size_t i = 0; i + 3 < image.pixels.size(); i += 4) {
    colours.insert(std::uint32_t{image.pixels[i]} << 16 | std::uint32_t{image.pixels[i + 1]} << 8 | image.pixels[i + 2]);
    background += gt::near_rgb({image.pixels[i], image.pixels[i + 1], image.pixels[i + 2], 255}, gr::palette::background, 0);
  }
  EXPECT_GT(colours.size(), 30u);
  const double covered = 1.0 - static_cast<double>(background) / (300.0 * 240.0);
  EXPECT_GT(covered, 0.25);
  // Dark text pixels in the top strip.
  std::size_t text = 0;
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 200; ++x) text += gt::near_rgb(image.at(x, y), gr::palette::text, 60) ? 1 : 0;
  EXPECT_GT(text, 50u);
}

TEST(Scene, RveColourLiesAlongTheRvePolygon) {
  const gr::Snapshot s = bending_snapshot();
  for (bool through_centres : {true, false}) {
    SCOPED_TRACE(through_centres ? "through centres" : "encompassing");
    gr::SceneOptions o = everything();
    o.rve_through_centres = through_centres;
    o.rve_encompassing = !through_centres;
    gr::FrameRenderer frames(400, 400);
    const gr::RgbaImage image = frames.render(s, o);
    const std::vector<Vec2>& poly = through_centres ? s.rve_through_centres : s.rve_encompassing;
    const gr::Rgb8 colour = through_centres ? gr::palette::rve_through_centres : gr::palette::rve_encompassing;
    ASSERT_GE(poly.size(), 3u);
    // Along every edge (sampled; the encompassing polygon is dashed, so per edge at least one sample).
    int edges_hit = 0;
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const Vec2 a = poly[k], b = poly[(k + 1) % poly.size()];
      int hits = 0;
      for (int t = 1; t < 8; ++t) {
        const auto [x, y] = pixel(frames.scene(), a + (b - a) * (t / 8.0));
        hits += gt::colour_near(image, x, y, colour, 1) ? 1 : 0;
      }
      const double length_px = (b - a).norm() / frames.scene().world_per_pixel();
      edges_hit += (hits > 0 || length_px < 12.0) ? 1 : 0;
    }
    EXPECT_GE(edges_hit, static_cast<int>(poly.size()) - 1);
    // And nowhere else: every pixel of that colour is within 3 pixels of the polygon.
    std::size_t total = 0, off = 0;
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x) {
        if (!gt::near_rgb(image.at(x, y), colour)) continue;
        ++total;
        const Vec2 w = frames.scene().pixel_to_world({x + 0.5, y + 0.5});
        double best = 1e300;
        for (std::size_t k = 0; k < poly.size(); ++k) {
          const Vec2 a = poly[k], b = poly[(k + 1) % poly.size()];
          const double t = std::clamp((w - a).dot(b - a) / std::max((b - a).squaredNorm(), 1e-300), 0.0, 1.0);
          best = std::min(best, (w - (a + t * (b - a))).norm());
        }
        off += best / frames.scene().world_per_pixel() > 3.0 ? 1 : 0;
      }
    }
    EXPECT_GT(total, 100u);
    EXPECT_EQ(off, 0u);
  }
}

TEST(Scene, ForceChainColourLiesBetweenContactingCentres) {
  // Two circles, one contact: the band between the centres has the colour of the largest force.
  {
    const gr::Snapshot s = gr::make_snapshot(gt::two_circles(), nullptr, nullptr, nullptr);
    ASSERT_EQ(s.contacts.size(), 1u);
    gr::FrameRenderer frames(200, 200);
    const gr::RgbaImage image = frames.render(s, everything());
    write_png(image, output_dir / "scene_two_circles.png");
    const gr::Rgb8 colour = gr::map_colour(gr::ColourMap::Force, 1.0);
    for (double t : {0.3, 0.5, 0.7}) {
      const auto [x, y] = pixel(frames.scene(), s.contacts[0].a + t * (s.contacts[0].b - s.contacts[0].a));
      EXPECT_TRUE(gt::near_rgb(image.at(x, y), colour, 3)) << t;
    }
    // Away from the line between the centres: no force colour.
    const auto [x, y] = pixel(frames.scene(), s.particles[1].position + Vec2(0.0, 0.3));
    EXPECT_FALSE(gt::near_rgb(image.at(x, y), colour, 3));
  }
  // The cluster: every contact's colour (by fn / max fn) between its centres.
  const gr::Snapshot s = gr::make_snapshot(gt::circle_cluster(), nullptr, nullptr, nullptr);
  gr::FrameRenderer frames(400, 400);
  gr::SceneOptions o = everything();
  o.orientation = false;
  const gr::RgbaImage image = frames.render(s, o);
  int found = 0;
  for (const gr::SnapshotContact& c : s.contacts) {
    const gr::Rgb8 colour = gr::map_colour(gr::ColourMap::Force, c.fn / s.max_fn);
    const auto [x, y] = pixel(frames.scene(), 0.5 * (c.a + c.b));
    found += gt::colour_near(image, x, y, colour, 1, 3) ? 1 : 0;
  }
  EXPECT_EQ(found, static_cast<int>(s.contacts.size()));
}

// A mark runs from a particle's centre along its orientation: the mean of the mark's pixels, seen
// from the centre, points along the angle. Four separate ovals at angles in every quadrant, so a
// mark drawn backwards, mirrored in x or y, or left out fails.
TEST(Scene, OrientationMarksPointAlongEachParticlesAngle) {
  granbend::ShapeSpec oval;
  oval.kind = granbend::ShapeKind::Oval;
  oval.oval.aspect_ratio = 1.3;
  const double angles[4] = {0.3, 1.9, -2.4, -0.8};
  std::vector<gt::Placed> bodies;
  for (int k = 0; k < 4; ++k) bodies.push_back({oval, 1.0, {3.0 * (k % 2), 3.0 * (k / 2)}, angles[k]});
  const gr::Snapshot s = gr::make_snapshot(gt::place(bodies), nullptr, nullptr, nullptr);
  ASSERT_TRUE(s.contacts.empty());
  gr::FrameRenderer frames(400, 400);
  gr::SceneOptions o;
  o.orientation = true;
  o.force_chains = o.keys = o.text = o.particle_edges = false;
  const gr::RgbaImage image = frames.render(s, o);
  write_png(image, output_dir / "scene_orientation_marks.png");
  const double reach_pixels = (frames.scene().world_to_pixel(Vec2(0.8, 0.0)) - frames.scene().world_to_pixel(Vec2::Zero())).norm();
  for (std::size_t k = 0; k < s.particles.size(); ++k) {
    SCOPED_TRACE(k);
    const Vec2 c = frames.scene().world_to_pixel(s.particles[k].position);
    Vec2 sum = Vec2::Zero();
    int n = 0;
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x) {
        const Vec2 d(x + 0.5 - c.x(), c.y() - (y + 0.5));  // rows run down, world y up
        if (d.norm() < reach_pixels && gt::near_rgb(image.at(x, y), gr::palette::orientation, 2)) {
          sum += d;
          ++n;
        }
      }
    ASSERT_GT(n, 10);
    const double error = std::remainder(std::atan2(sum.y(), sum.x()) - angles[k], 2.0 * granbend::kPi);
    EXPECT_LT(std::abs(error), 0.01);  // measured: up to 0.0011 rad (78-102 pixels per mark)
  }
}

TEST(Scene, CameraFitsTheAssemblyWithAMargin) {
  const gr::Snapshot s = bending_snapshot();
  for (auto [w, h] : {std::pair{400, 400}, {640, 360}, {300, 500}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
    gr::Scene scene;
    scene.set_viewport_size(w, h);
    gr::SceneOptions o;  // keys on the right, text at the top
    scene.update(s, o);
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const Vec2& q : s.outline_points) {
      const Vec2 p = scene.world_to_pixel(q);
      x0 = std::min(x0, p.x());
      x1 = std::max(x1, p.x());
      y0 = std::min(y0, p.y());
      y1 = std::max(y1, p.y());
    }
    EXPECT_GE(x0, 1.0);
    EXPECT_GE(y0, 1.0);
    EXPECT_LE(x1, w - 1.0);
    EXPECT_LE(y1, h - 1.0);
    // Fills the free region (left of the keys, below the text) in one direction, with a margin.
    const double free_w = w - scene.key_strip_width();
    EXPECT_GT(scene.key_strip_width(), 0);
    EXPECT_GT(scene.text_strip_height(), 0);
    const double used = std::max((x1 - x0) / free_w, (y1 - y0) / (h - scene.text_strip_height()));
    EXPECT_GT(used, 0.85);
    EXPECT_LT(used, 1.0);
    EXPECT_LE(x1, free_w + 1.0);  // clear of the keys
  }
}

TEST(Scene, KeysAndTextFitSmallFrames) {
  // Labels used to run off the right edge at 640 pixels and below: the key strip is now as wide
  // as its widest label (fonts shrink on small frames), so the last columns stay background.
  const gr::Snapshot s = bending_snapshot();
  for (auto [w, h] : {std::pair{300, 240}, {480, 400}, {640, 640}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
    const gr::RgbaImage image = gr::render_frame(s, everything(), w, h);
    std::size_t edge = 0, key_ink = 0;
    for (int y = 0; y < h; ++y) {
      for (int x = w - 3; x < w; ++x) edge += gt::near_rgb(image.at(x, y), gr::palette::background, 8) ? 0 : 1;
      for (int x = w / 2; x < w - 3; ++x) key_ink += gt::near_rgb(image.at(x, y), gr::palette::text, 60) ? 1 : 0;
    }
    EXPECT_EQ(edge, 0u);
    EXPECT_GT(key_ink, 100u);  // the keys are there
  }
}

TEST(Scene, UpdatesInPlaceWhileTheTopologyStays) {
  World w = gt::circle_cluster();
  gr::FrameRenderer frames(240, 240);
  gr::SceneOptions o = everything();
  const gr::Snapshot s0 = gr::make_snapshot(w, nullptr, nullptr, nullptr);
  frames.render(s0, o);
  vtkPolyData* particles = frames.scene().layer_geometry(gr::Layer::Particles);
  vtkPolyData* forces = frames.scene().layer_geometry(gr::Layer::ForceChains);
  ASSERT_NE(particles, nullptr);
  ASSERT_NE(forces, nullptr);
  EXPECT_EQ(frames.scene().stats(gr::Layer::Particles).builds, 1);
  EXPECT_EQ(frames.scene().stats(gr::Layer::Particles).updates, 0);

  // The same contacts, everything moved and turned: points and colours are rewritten in place.
  for (std::size_t k = 0; k < w.particles.count(); ++k) {
    w.particles.x[k] = 1.02 * w.particles.x[k] + 0.1;
    w.particles.y[k] = 1.01 * w.particles.y[k] - 0.05;
    w.particles.theta[k] += 0.3;
  }
  evaluate_contacts(w);
  const gr::Snapshot s1 = gr::make_snapshot(w, nullptr, nullptr, nullptr);
  ASSERT_EQ(s1.contacts.size(), s0.contacts.size());
  const gr::RgbaImage updated = frames.render(s1, o);
  EXPECT_EQ(frames.scene().stats(gr::Layer::Particles).builds, 1);
  EXPECT_EQ(frames.scene().stats(gr::Layer::Particles).updates, 1);
  EXPECT_EQ(frames.scene().stats(gr::Layer::ForceChains).builds, 1);
  EXPECT_EQ(frames.scene().stats(gr::Layer::ForceChains).updates, 1);
  EXPECT_EQ(frames.scene().stats(gr::Layer::Orientation).builds, 1);
  EXPECT_EQ(frames.scene().stats(gr::Layer::Orientation).updates, 1);
  EXPECT_EQ(frames.scene().layer_geometry(gr::Layer::Particles), particles);
  EXPECT_EQ(frames.scene().layer_geometry(gr::Layer::ForceChains), forces);

  // ... and give the same picture as a scene built afresh from that snapshot.
  const gr::RgbaImage fresh = gr::render_frame(s1, o, 240, 240);
  EXPECT_TRUE(updated == fresh);
  const gr::RgbaImage first = gr::render_frame(s0, o, 240, 240);
  EXPECT_FALSE(updated == first);

  // Switching the colouring is an in-place update too.
  o.colour_by = gr::ParticleColouring::Coordination;
  frames.render(s1, o);
  EXPECT_EQ(frames.scene().stats(gr::Layer::Particles).builds, 1);
  EXPECT_EQ(frames.scene().stats(gr::Layer::Particles).updates, 2);

  // Topology changes: a particle less rebuilds the particles; a lost contact rebuilds the chains.
  std::vector<bool> keep(w.particles.count(), true);
  keep.back() = false;
  World fewer = w;
  granbend::remove_particles(fewer, keep);
  evaluate_contacts(fewer);
  frames.render(gr::make_snapshot(fewer, nullptr, nullptr, nullptr), o);
  EXPECT_EQ(frames.scene().stats(gr::Layer::Particles).builds, 2);
  EXPECT_EQ(frames.scene().stats(gr::Layer::ForceChains).builds, 2);

  // The force threshold changes which contacts show: a rebuild of the chains only.
  o.force_threshold = 1.0;
  frames.render(gr::make_snapshot(fewer, nullptr, nullptr, nullptr), o);
  EXPECT_EQ(frames.scene().stats(gr::Layer::Particles).builds, 2);
  EXPECT_EQ(frames.scene().stats(gr::Layer::ForceChains).builds, 3);
}

TEST(Scene, SeveralUpdatesAlongAProbeKeepTheLayers) {
  // Frames along a short run of the engine (the snapshot is copied, the engine steps on).
  const auto& c = gt::bending_case();
  World w = c.after;
  granbend::FlexibleBoundary b = c.boundary;
  gr::FrameRenderer frames(200, 200);
  gr::SceneOptions o = everything();
  for (int frame = 0; frame < 4; ++frame) {
    const gr::Snapshot s = gr::make_snapshot(w, &b, &c.rve, &c.reference);
    const gr::RgbaImage& image = frames.render(s, o);
    EXPECT_GT(gt::count_colour(image, gr::palette::rve_through_centres), 20u);
    for (int k = 0; k < 20; ++k) granbend::step_flexible(w, b);
  }
  const gr::LayerStats p = frames.scene().stats(gr::Layer::Particles);
  EXPECT_EQ(p.builds + p.updates, 4);
  EXPECT_EQ(p.builds, 1);
}

TEST(Scene, ParticleEdgesOnlyWhenParticlesAreLargeEnoughOnScreen) {
  const gr::Snapshot s = bending_snapshot();
  gr::SceneOptions o;
  o.force_chains = false;
  o.rve_through_centres = o.rve_encompassing = o.flexible_chain = false;
  o.keys = o.text = false;
  auto edge_pixels = [&](int size, double min_pixels) {
    o.particle_edges_min_pixels = min_pixels;
    return gt::count_colour(gr::render_frame(s, o, size, size), gr::palette::particle_edge, 10);
  };
  // ~48 particles: about 6 px across at 64 x 64, about 50 px at 512 x 512.
  EXPECT_EQ(edge_pixels(64, 12.0), 0u);
  EXPECT_GT(edge_pixels(64, 0.0), 50u);
  EXPECT_GT(edge_pixels(512, 12.0), 1000u);
  EXPECT_EQ(edge_pixels(512, 1000.0), 0u);
}

TEST(Scene, EveryColouringDraws) {
  const gr::Snapshot s = bending_snapshot();
  gr::FrameRenderer frames(200, 200);
  for (gr::ParticleColouring c : {gr::ParticleColouring::Role, gr::ParticleColouring::Shape, gr::ParticleColouring::Size,
                                  gr::ParticleColouring::Rotation, gr::ParticleColouring::Displacement,
                                  gr::ParticleColouring::Coordination, gr::ParticleColouring::MobilisedFriction}) {
    SCOPED_TRACE(std::string(gr::to_string(c)));
    gr::SceneOptions o;
    o.colour_by = c;
    o.force_chains = false;
    o.particle_edges_min_pixels = 0.0;  // edges at any size (particles are ~10 px here)
    const gr::RgbaImage& image = frames.render(s, o);
    EXPECT_GT(frames.scene().key_items(), 0);
    std::size_t background = gt::count_colour(image, gr::palette::background, 0);
    EXPECT_LT(background, 200u * 200u * 3 / 4);
  }
  // A fixed range: the largest value saturates to the top of viridis.
  gr::SceneOptions o;
  o.colour_by = gr::ParticleColouring::Coordination;
  o.scalar_min = 0.0;
  o.scalar_max = 1.0;
  o.keys = false;
  o.force_chains = false;
  o.text = false;
  const gr::RgbaImage& image = frames.render(s, o);
  EXPECT_GT(gt::count_colour(image, gr::map_colour(gr::ColourMap::Viridis, 1.0)), 500u);
}
