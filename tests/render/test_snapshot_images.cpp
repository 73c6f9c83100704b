// Reference-image tests of the scene (tests/snapshots/*.png): each shape, each overlay, both RVE
// variants, a bending rotation field and increment field. Headless (DISPLAY unset). Tolerant
// comparison, diff image on failure. The packing scenes come from the states saved in
// tests/snapshots/bending_case/ (made by the engine: isotropic packing, flexible boundary,
// relaxation, RVE, bending probe), so the images depend on the rendering only. Regenerate states and images with
//   GRANBEND_UPDATE_SNAPSHOTS=1 ./build/release/tests/render/granbend_render_tests --gtest_filter='SnapshotImage.*'
// and look at every image before keeping it.
#include <gtest/gtest.h>

#include <cstdlib>

#include "tests/render/render_test_env.hpp"
#include "engine/flexible_boundary.hpp"
#include "engine/rve.hpp"
#include "render/frames.hpp"
#include "render/increment_field.hpp"
#include "render/snapshot.hpp"
#include "tests/render/image_compare.hpp"
#include "tests/render/scene_fixtures.hpp"

namespace gr = granbend::render;
namespace gt = granbend::test;
using granbend::World;

namespace {

constexpr int kSize = 512;

gr::SceneOptions overlays_off() {
  gr::SceneOptions o;
  o.force_chains = false;
  o.rve_through_centres = false;
  o.rve_encompassing = false;
  o.flexible_chain = false;
  o.periodic_cell = false;
  o.text = false;
  return o;
}

void check(const gr::Snapshot& s, const gr::SceneOptions& o, const std::string& name, int w = kSize, int h = kSize) {
  ASSERT_TRUE(granbend::test::display_unset);
  const gr::RgbaImage image = gr::render_frame(s, o, w, h);
  gt::expect_matches_snapshot(image, name);
}

// The bending case as saved next to the reference images.
const gt::BendingCase& bending() {
  return gt::frozen_bending_case(std::filesystem::path(GRANBEND_SNAPSHOT_DIR) / "bending_case");
}

gr::SnapshotText text(const std::string& stage, const gt::BendingCase* c = nullptr) {
  gr::SnapshotText t;
  t.preset = "snapshot-test";
  t.stage = stage;
  if (c != nullptr) t.strain = c->probe.d_psi;
  return t;
}

}  // namespace

TEST(SnapshotImage, Circles) {
  const World w = gt::circle_cluster();
  gr::SceneOptions o;
  o.orientation = true;
  o.colour_by = gr::ParticleColouring::Size;
  check(gr::make_snapshot(w, nullptr, nullptr, nullptr, {"circles.json", "hand placed", {}, {}}), o, "shape_circles");
}

TEST(SnapshotImage, Ovals) {
  const World w = gt::oval_cluster();
  gr::SceneOptions o;
  o.orientation = true;
  o.colour_by = gr::ParticleColouring::Shape;
  check(gr::make_snapshot(w, nullptr, nullptr, nullptr, {"ovals.json", "hand placed", {}, {}}), o, "shape_ovals");
}

TEST(SnapshotImage, Nobbies) {
  const World w = gt::nobby_cluster();
  gr::SceneOptions o;
  o.orientation = true;
  o.colour_by = gr::ParticleColouring::Shape;
  check(gr::make_snapshot(w, nullptr, nullptr, nullptr, {"nobbies.json", "hand placed", {}, {}}), o, "shape_nobbies");
}

TEST(SnapshotImage, PeriodicPackingByCoordination) {
  const auto& c = bending();
  gr::SceneOptions o;
  o.colour_by = gr::ParticleColouring::Coordination;
  check(gr::make_snapshot(c.periodic, nullptr, nullptr, nullptr, text("isotropic packing")), o, "overlay_periodic_cell");
}

TEST(SnapshotImage, FlexibleBoundaryRolesAndForceChains) {
  const auto& c = bending();
  gr::SceneOptions o;
  o.rve_through_centres = false;
  o.rve_encompassing = false;
  check(gr::make_snapshot(c.before, &c.boundary, nullptr, nullptr, text("relaxed, flexible")), o,
        "overlay_flexible_roles");
}

TEST(SnapshotImage, RveThroughCentres) {
  const auto& c = bending();
  gr::SceneOptions o = overlays_off();
  o.rve_through_centres = true;
  check(gr::make_snapshot(c.before, &c.boundary, &c.rve, nullptr, {}), o, "rve_through_centres");
}

TEST(SnapshotImage, RveEncompassing) {
  const auto& c = bending();
  gr::SceneOptions o = overlays_off();
  o.rve_encompassing = true;
  check(gr::make_snapshot(c.before, &c.boundary, &c.rve, nullptr, {}), o, "rve_encompassing");
}

TEST(SnapshotImage, AllOverlays) {
  const auto& c = bending();
  gr::SceneOptions o;
  o.orientation = true;
  check(gr::make_snapshot(c.after, &c.boundary, &c.rve, &c.reference, text("bending probe", &c)), o,
        "overlay_all");
}

TEST(SnapshotImage, BendingRotationField) {
  const auto& c = bending();
  gr::SceneOptions o;
  o.rotation = true;
  o.force_chains = false;
  o.rve_encompassing = false;
  check(gr::make_snapshot(c.after, &c.boundary, &c.rve, &c.reference, text("bending probe", &c)), o,
        "bending_rotation");
}

// The bending probe's increment: arrows along each particle's displacement over disks coloured by
// its rotation (the particles by role under them, the RVE through centres over them).
TEST(SnapshotImage, BendingIncrementField) {
  const auto& c = bending();
  gr::SceneOptions o;
  o.increment_field = true;
  o.force_chains = false;
  o.rve_encompassing = false;
  gr::Snapshot s = gr::make_snapshot(c.after, &c.boundary, &c.rve, &c.reference, text("bending probe", &c));
  s.increment = gr::increment_between(c.reference, granbend::snapshot_configuration(c.after), gr::kProbeIncrementLabel);
  check(s, o, "bending_increment_field");
}

TEST(SnapshotImage, MobilisedFrictionAndSliding) {
  const auto& c = bending();
  gr::SceneOptions o;
  o.colour_by = gr::ParticleColouring::MobilisedFriction;
  o.rve_encompassing = false;
  o.rve_through_centres = false;
  check(gr::make_snapshot(c.after, &c.boundary, &c.rve, &c.reference, text("bending probe", &c)), o,
        "particles_mobilised_friction");
}

TEST(SnapshotImage, ForceThresholdWideFrame) {
  const auto& c = bending();
  gr::SceneOptions o;
  o.force_threshold = 1.0;
  o.particles = true;
  o.colour_by = gr::ParticleColouring::Displacement;
  o.rve_encompassing = false;
  check(gr::make_snapshot(c.after, &c.boundary, &c.rve, &c.reference, text("bending probe", &c)), o,
        "force_threshold_wide", 640, 400);
}

TEST(SnapshotCompare, ToleratesSmallDifferencesAndMarksLargeOnes) {
  gr::RgbaImage a;
  a.width = 40;
  a.height = 30;
  a.pixels.assign(40 * 30 * 4, 200);
  gr::RgbaImage b = a;
  for (int i = 0; i < 40 * 30; ++i) b.pixels[4 * static_cast<std::size_t>(i)] = 210;  // within tolerance everywhere
  EXPECT_EQ(gt::compare_images(a, b, 40).differing, 0u);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 6; ++x) b.pixels[4 * static_cast<std::size_t>(y * 40 + x) + 1] = 0;  // 30 pixels far off
  gr::RgbaImage diff;
  const gt::ImageDifference d = gt::compare_images(b, a, 40, &diff);
  EXPECT_EQ(d.differing, 30u);
  EXPECT_NEAR(d.fraction(), 30.0 / 1200.0, 1e-12);
  EXPECT_EQ(d.max_channel, 200);
  EXPECT_EQ(diff.at(2, 2), (gr::RgbaImage::Pixel{255, 0, 0, 255}));
  EXPECT_NE(diff.at(20, 20)[1], 0);
  gr::RgbaImage other = a;
  other.width = 30;
  other.height = 40;
  EXPECT_EQ(gt::compare_images(a, other, 40).fraction(), 1.0);
}
