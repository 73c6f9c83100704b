// The separation certificate (engine/separation.hpp): two ovals apart along their centres by their
// support functions are never found touching by collide's search, and the gap is the ovals' own.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/random.hpp"
#include "engine/separation.hpp"
#include "engine/world.hpp"

using namespace granbend;

namespace {

// h(u) of particle `body` in the world direction (ux, uy), its circles seen through the offset
// (ox, oy): the largest w_k . u + r_k over its circles whose arc's span holds u (one arc each), or
// -infinity when no span holds u (or u is not finite).
double single_arc_support(const Particles& p, const Circles& c, const Arcs& arcs, std::uint32_t body, double ux,
                          double uy, double ox, double oy) {
  const double cs = p.cos_theta[body], sn = p.sin_theta[body];
  const double bx = cs * ux + sn * uy, by = -sn * ux + cs * uy;  // u in the body's frame
  double h = -std::numeric_limits<double>::infinity();
  const std::uint32_t k0 = p.circle_begin[body], k1 = k0 + p.circle_count[body];
  for (std::uint32_t k = k0; k < k1; ++k) {
    const std::uint32_t a = c.arc_begin[k];
    if (bx * arcs.mid_x[a] + by * arcs.mid_y[a] >= arcs.cos_half[a])
      h = std::max(h, (c.wx[k] + ox) * ux + (c.wy[k] + oy) * uy + c.radius[k]);
  }
  return h;
}

// gap(u) for u along the centres, (dx, dy) = j's image centre minus i's (j's circles at
// w + (ox, oy)); -infinity when a support function is not known there, NaN for non-finite input.
// (The reference form, with the root and the largest over the spans: single_arc_bodies_apart, in the
// engine, decides without the root, from the first arc found.)
double single_arc_gap_along_centres(const Particles& p, const Circles& c, const Arcs& arcs, std::uint32_t i,
                                    std::uint32_t j, double ox, double oy, double dx, double dy) {
  const double d = std::sqrt(dx * dx + dy * dy);
  const double ux = dx / d, uy = dy / d;
  const double h_i = single_arc_support(p, c, arcs, i, ux, uy, 0.0, 0.0);
  const double h_j = single_arc_support(p, c, arcs, j, -ux, -uy, ox, oy);
  return -h_j - h_i;
}

// Two particles of one oval shape in an open plane, the pair list and the geometry made.
World two_ovals(double aspect, double size_a, double size_b, Vec2 at_b, double theta_a, double theta_b) {
  World w;
  w.cell.periodic = false;
  ShapeSpec spec;
  spec.kind = ShapeKind::Oval;
  spec.oval.aspect_ratio = aspect;
  const int shape = find_or_add_shape(w, spec);
  add_particle(w, shape, size_a, Vec2::Zero(), theta_a);
  add_particle(w, shape, size_b, at_b, theta_b);
  update_time_step(w);
  update_pairs(w);
  update_geometry(w);
  return w;
}

double gap_of(const World& w) {
  const Vec2 d{w.particles.x[1] - w.particles.x[0], w.particles.y[1] - w.particles.y[0]};
  return single_arc_gap_along_centres(w.particles, w.circles, w.arcs, 0, 1, 0.0, 0.0, d.x(), d.y());
}

bool apart(const World& w) {
  const Vec2 d{w.particles.x[1] - w.particles.x[0], w.particles.y[1] - w.particles.y[0]};
  return single_arc_bodies_apart(w.particles, w.circles, w.arcs, 0, 1, 0.0, 0.0, d.x(), d.y());
}

// Half-length and half-width of particle k (shape.cpp's layout: circle 0 the right end, 1 the top side
// centred below the centre).
double half_length(const World& w, std::uint32_t k) {
  const std::uint32_t c0 = w.particles.circle_begin[k];
  return w.circles.bx[c0] + w.circles.radius[c0];
}
double half_width(const World& w, std::uint32_t k) {
  const std::uint32_t c1 = w.particles.circle_begin[k] + 1;
  return w.circles.by[c1] + w.circles.radius[c1];
}

}  // namespace

// The paper's ovals qualify (convex, common tangents, radii within a factor 2: 1.94); a bent arc
// or a longer oval (radii 2.6 apart) does not.
TEST(Separation, OnlyConvexOutlinesOfNearRadiiQualify) {
  World w = two_ovals(1.3, 1.0, 1.0, {3.0, 0.0}, 0.0, 0.0);
  EXPECT_TRUE(w.pair_list.separation_certificates);
  EXPECT_TRUE(single_arcs_join_convexly(w.particles, w.circles, w.arcs, 0));
  World bent = w;
  bent.arcs.cos_half[w.circles.arc_begin[0]] *= 1.0 + 1e-9;  // the end arc a little shorter: a gap at its ends
  EXPECT_FALSE(single_arcs_join_convexly(bent.particles, bent.circles, bent.arcs, 0));
  World moved = w;
  moved.circles.bx[0] += 1e-9;  // the end circle off its junctions
  EXPECT_FALSE(single_arcs_join_convexly(moved.particles, moved.circles, moved.arcs, 0));
  const World longer = two_ovals(1.6, 1.0, 1.0, {3.0, 0.0}, 0.0, 0.0);
  const double ratio = longer.circles.radius[1] / longer.circles.radius[0];
  ASSERT_GE(ratio, 2.0);
  EXPECT_TRUE(single_arcs_join_convexly(longer.particles, longer.circles, longer.arcs, 0));
  EXPECT_FALSE(longer.pair_list.separation_certificates);
}

// Tip to tip and side by side, also turned: the gap is d - a_A - a_B (or the half-widths), and the
// certificate holds beyond the margin only.
TEST(Separation, GapsAlongTheAxesAreTheOvalsOwn) {
  for (double g : {0.3, 1e-6, 1e-12, 0.0, -1e-6, -0.05}) {
    {  // tip to tip along x
      World w = two_ovals(1.3, 1.0, 1.4, {0.0, 0.0}, 0.0, 0.0);
      const double d = half_length(w, 0) + half_length(w, 1) + g;
      w = two_ovals(1.3, 1.0, 1.4, {d, 0.0}, 0.0, 0.0);
      EXPECT_NEAR(gap_of(w), g, 1e-14) << "tips, gap " << g;
      EXPECT_EQ(apart(w), g > 1e-8) << "tips, gap " << g;
    }
    {  // side by side along y, both turned by pi (the same outline)
      World w = two_ovals(1.3, 0.8, 1.2, {0.0, 0.0}, kPi, kPi);
      const double d = half_width(w, 0) + half_width(w, 1) + g;
      w = two_ovals(1.3, 0.8, 1.2, {0.0, -d}, kPi, kPi);
      EXPECT_NEAR(gap_of(w), g, 1e-14) << "sides, gap " << g;
      EXPECT_EQ(apart(w), g > 1e-8) << "sides, gap " << g;
    }
    {  // A's tip against B's side: A along x, B turned by pi/2 (its side faces -x)
      World w = two_ovals(1.3, 1.1, 0.9, {0.0, 0.0}, 0.0, 0.5 * kPi);
      const double d = half_length(w, 0) + half_width(w, 1) + g;
      w = two_ovals(1.3, 1.1, 0.9, {d, 0.0}, 0.0, 0.5 * kPi);
      EXPECT_NEAR(gap_of(w), g, 1e-14) << "tip to side, gap " << g;
      EXPECT_EQ(apart(w), g > 1e-8) << "tip to side, gap " << g;
    }
  }
}

// Random pairs around touching: whenever the certificate holds, collide finds no contact; it holds
// exactly where the reference gap (with its root) exceeds the margin; and it holds for many of the
// pairs apart.
TEST(Separation, OvalsCertifiedApartNeverTouch) {
  Random rng(20261225);
  int certified = 0, without_contact = 0, with_contact = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const double size_a = rng.uniform(0.56, 1.7), size_b = rng.uniform(0.56, 1.7);
    const double phi = rng.uniform(0.0, 2.0 * kPi);
    const double theta_a = rng.uniform(0.0, 2.0 * kPi), theta_b = rng.uniform(0.0, 2.0 * kPi);
    // centres from half the sum of the half-widths to the sum of the bounding radii
    const World probe = two_ovals(1.3, size_a, size_b, {3.0 * (size_a + size_b), 0.0}, theta_a, theta_b);
    const double lo = 0.5 * (half_width(probe, 0) + half_width(probe, 1));
    const double hi = probe.particles.bound_radius[0] + probe.particles.bound_radius[1];
    const double d = rng.uniform(lo, hi);
    World w = two_ovals(1.3, size_a, size_b, {d * std::cos(phi), d * std::sin(phi)}, theta_a, theta_b);
    ASSERT_TRUE(w.pair_list.separation_certificates);
    w.pair_list.separation_certificates = false;  // (collide's own search decides the touch)
    bool touching = false;
    try {
      collide(w);
      touching = !w.contacts.empty();
    } catch (const NumericalBlowup&) {  // (a deep overlap: the search found a touch to name)
      touching = true;
    }
    const bool certificate = apart(w);
    const double gap = gap_of(w);
    const double margin = kSeparationMargin * (w.particles.bound_radius[0] + w.particles.bound_radius[1]);
    if (certificate) {
      ++certified;
      EXPECT_FALSE(touching) << "trial " << trial << ": certified apart by " << gap << " but touching";
    }
    if (std::abs(gap - margin) > 1e-12) EXPECT_EQ(certificate, gap > margin) << "trial " << trial << ", gap " << gap;
    (touching ? with_contact : without_contact)++;
  }
  EXPECT_GT(with_contact, 2000);
  EXPECT_GT(without_contact, 2000);
  // (the centres' line separates 44 % of these pairs without contact, 72 % of those in an oval
  // member's loading, docs/benchmarks.md)
  EXPECT_GT(3 * certified, without_contact);
}
