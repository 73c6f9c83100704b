// Narrow-phase geometry against exact and brute-force answers: the overlap,
// normal, contact point, history groups and torques that collide() reports for
// ovals (convex four-arc outlines, one contact per pair) and nobbies (clumps of
// whole circles, up to three contacts per pair), alone and mixed with circles.
//
// Exact cases derive the expected overlap from the template's circles
// (shape.cpp's layouts: oval circles 0 right end, 1 top side, 2 left end,
// 3 bottom side; nobby circle 0 central, k = 1..n satellite k-1 at angle
// 2 pi (k-1) / n). General oval poses are checked against an independent
// brute force on the template's arcs: for convex A and B, the signed
// penetration  g = min_n [h_A(n) + h_B(-n)]  (h = support function, positions
// included) is the depth when they overlap and minus the distance when apart;
// the minimising n is the contact normal.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "engine/world.hpp"

using namespace granbend;

namespace {

constexpr double kDelta = 1e-4;  // the small overlap of the exact cases

ShapeSpec circle_spec() { return ShapeSpec{}; }
ShapeSpec oval_spec() {
  ShapeSpec s;
  s.kind = ShapeKind::Oval;
  return s;
}
ShapeSpec nobby_spec() {
  ShapeSpec s;
  s.kind = ShapeKind::Nobby;
  return s;
}

Vec2 unit(double angle) { return {std::cos(angle), std::sin(angle)}; }

struct Body {
  ShapeSpec spec;
  Vec2 pos = Vec2::Zero();
  double angle = 0.0;
  double size = 1.0;
};

// A world of the given bodies (in order: particle k is bodies[k]) with one
// force evaluation done; all velocities are zero, so the forces are the
// normal springs fn = kn * overlap alone.
World evaluate(const std::vector<Body>& bodies) {
  World w;
  w.cell.periodic = false;
  for (const Body& b : bodies) add_particle(w, find_or_add_shape(w, b.spec), b.size, b.pos, b.angle);
  update_time_step(w);
  update_pairs(w);
  update_geometry(w);
  collide(w);
  return w;
}

// Oval dimensions at unit size from the template's circles: the right end
// circle is centred at (a - r1, 0) with radius r1, the top side circle at
// (0, -(r2 - b)) with radius r2; the end/side junctions lie on the line from
// the side centre through the end centre, at angle phi.
struct OvalDims {
  double a, b, r1, r2, phi;
  Vec2 end_center, side_center;
};
OvalDims oval_dims(const ShapeTemplate& t) {
  const OutlineCircle& e = t.circles[0];
  const OutlineCircle& s = t.circles[1];
  OvalDims d;
  d.r1 = e.radius;
  d.r2 = s.radius;
  d.a = e.center.x() + e.radius;
  d.b = s.center.y() + s.radius;
  d.phi = std::atan2(-s.center.y(), e.center.x());
  d.end_center = e.center;
  d.side_center = s.center;
  return d;
}

// Nobby dimensions at unit size: central radius R, satellites of radius rho at
// distance d, n of them.
struct NobbyDims {
  double R, rho, d;
  int n;
};
NobbyDims nobby_dims(const ShapeTemplate& t) {
  return {t.circles[0].radius, t.circles[1].radius, t.circles[1].center.norm(), static_cast<int>(t.circles.size()) - 1};
}

// --- Brute force on the template's arcs (independent of collide()) ---------

struct Placed {
  ShapeTemplate shape;
  Vec2 pos = Vec2::Zero();
  double angle = 0.0;
  double size = 1.0;
};

// Support value max_{x in outline} x . n of a convex arc chain, world frame;
// `where` receives the supporting outline point.
double support(const Placed& b, const Vec2& n, Vec2* where = nullptr) {
  const Vec2 nb = rotate(n, -b.angle);  // body-frame direction
  const double dir = std::atan2(nb.y(), nb.x());
  double best = -std::numeric_limits<double>::infinity();
  Vec2 best_point = Vec2::Zero();
  auto consider = [&](const Vec2& p) {
    if (p.dot(nb) > best) {
      best = p.dot(nb);
      best_point = p;
    }
  };
  for (const OutlineArc& arc : b.shape.arcs) {
    const OutlineCircle& c = b.shape.circles[static_cast<std::size_t>(arc.circle)];
    consider(c.center + c.radius * unit(arc.start));
    consider(c.center + c.radius * unit(arc.start + arc.span));
    if (arc_contains_direction(arc, dir)) consider(c.center + c.radius * nb);
  }
  if (where) *where = b.pos + rotate(b.size * best_point, b.angle);
  return b.pos.dot(n) + b.size * best;
}

struct Penetration {
  double depth;  // > 0 overlapping, < 0 minus the gap
  Vec2 normal;   // from A towards B
  Vec2 point;    // midway between the supporting points of A and B
};

// g = min over directions of h_A(n) + h_B(-n): 720 samples, then golden section
// about the best (f is smooth: the outlines are G1 chains of arcs).
Penetration penetration(const Placed& a, const Placed& b) {
  auto f = [&](double th) {
    const Vec2 n = unit(th);
    return support(a, n) + support(b, -n);
  };
  constexpr int kSamples = 720;
  const double h = 2.0 * kPi / kSamples;
  double th_best = 0.0, f_best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < kSamples; ++k) {
    const double v = f(k * h);
    if (v < f_best) {
      f_best = v;
      th_best = k * h;
    }
  }
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double lo = th_best - h, hi = th_best + h;
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
    const double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
    if (f(m1) < f(m2)) hi = m2; else lo = m1;
  }
  const double th = 0.5 * (lo + hi);
  const Vec2 n = unit(th);
  Vec2 pa, pb;
  const double depth = support(a, n, &pa) + support(b, -n, &pb);
  return {depth, n, 0.5 * (pa + pb)};
}

// Distance s along the unit direction u from A's centre at which B (at
// a.pos + s u) has signed penetration `target` (bisection; g(0) > target).
double place_along(const Placed& a, Placed b, const Vec2& u, double target) {
  double lo = 0.0, hi = (a.shape.bounding_radius * a.size + b.shape.bounding_radius * b.size) + 1.0;
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
    const double mid = 0.5 * (lo + hi);
    b.pos = a.pos + mid * u;
    if (penetration(a, b).depth > target) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}

// Minimum distance between the finely sampled outlines (polygons with
// vertices on the outline), a second independent measure of a gap: each
// polygon's vertices against the other's edges (vertex-to-vertex distances
// would be off by up to h^2 / (8 gap) for a vertex spacing h).
double sampled_gap(const Placed& a, const Placed& b) {
  auto world_outline = [](const Placed& p) {
    std::vector<Vec2> pts;
    for (const Vec2& q : outline_polygon(p.shape, 2000.0)) pts.push_back(p.pos + rotate(p.size * q, p.angle));
    return pts;
  };
  auto reach = [](const Placed& p) { return p.shape.bounding_radius * p.size + 0.01; };
  // Vertices of X near Y against the edges of Y near X (nearest points of two
  // bodies a small gap apart lie within the other's bounding circle).
  auto one_way = [&](const std::vector<Vec2>& vx, const Placed& x, const std::vector<Vec2>& vy, const Placed& y) {
    std::vector<Vec2> close;
    for (const Vec2& v : vx)
      if ((v - y.pos).norm() < reach(y)) close.push_back(v);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < vy.size(); ++k) {
      const Vec2& p0 = vy[k];
      const Vec2& p1 = vy[(k + 1) % vy.size()];
      if ((p0 - x.pos).norm() > reach(x) + 0.01) continue;
      const Vec2 e = p1 - p0;
      for (const Vec2& v : close) {
        const double s = std::clamp((v - p0).dot(e) / e.squaredNorm(), 0.0, 1.0);
        best = std::min(best, (v - p0 - s * e).norm());
      }
    }
    return best;
  };
  const std::vector<Vec2> pa = world_outline(a), pb = world_outline(b);
  return std::min(one_way(pa, a, pb, b), one_way(pb, b, pa, a));
}

// Distance from a world point to a body's outline (its exposed arcs): to the
// arc's circle where the point's direction from the centre lies on the arc,
// else to the arc's end points.
double outline_distance(const Placed& b, const Vec2& x) {
  const Vec2 q = rotate(x - b.pos, -b.angle) / b.size;
  double best = std::numeric_limits<double>::infinity();
  for (const OutlineArc& arc : b.shape.arcs) {
    const OutlineCircle& c = b.shape.circles[static_cast<std::size_t>(arc.circle)];
    const Vec2 v = q - c.center;
    if (arc_contains_direction(arc, std::atan2(v.y(), v.x()))) best = std::min(best, std::abs(v.norm() - c.radius));
    best = std::min({best, (q - c.center - c.radius * unit(arc.start)).norm(),
                     (q - c.center - c.radius * unit(arc.start + arc.span)).norm()});
  }
  return best * b.size;
}

// Checks the reported forces against the contacts: the force on j is
// fn n (no tangential force at rest), i receives its negative, and each
// body's torque is r x F about its centre with r to the contact point.
void expect_forces_match_contacts(const World& w) {
  const Particles& p = w.particles;
  std::vector<double> fx(p.count(), 0.0), fy(p.count(), 0.0), tz(p.count(), 0.0);
  for (const Contact& c : w.contacts) {
    EXPECT_NEAR(c.fn, w.params.law.kn * c.overlap, 1e-15);
    EXPECT_EQ(c.ft, 0.0);
    const Vec2 f = c.force_on_j();
    const Vec2 ri = c.point - Vec2(p.x[c.i], p.y[c.i]), rj = c.point - Vec2(p.x[c.j], p.y[c.j]);
    fx[c.j] += f.x();
    fy[c.j] += f.y();
    tz[c.j] += cross(rj, f);
    fx[c.i] -= f.x();
    fy[c.i] -= f.y();
    tz[c.i] -= cross(ri, f);
  }
  for (std::size_t k = 0; k < p.count(); ++k) {
    EXPECT_NEAR(p.fx[k], fx[k], 1e-15) << "particle " << k;
    EXPECT_NEAR(p.fy[k], fy[k], 1e-15) << "particle " << k;
    EXPECT_NEAR(p.tz[k], tz[k], 1e-15) << "particle " << k;
  }
}

}  // namespace

// ---------------------------------------------------------------------------
// Ovals
// ---------------------------------------------------------------------------

TEST(ContactGeometry, OvalDimensionsFromTemplateAreConsistent) {
  const ShapeTemplate t = make_oval();
  const OvalDims d = oval_dims(t);
  EXPECT_NEAR(d.a, t.bounding_radius, 1e-12);  // the tips are the farthest points
  EXPECT_NEAR(d.a / d.b, OvalParams{}.aspect_ratio, 1e-12);
  // The outline passes through (a, 0) and (0, b).
  EXPECT_TRUE(contains(t, {d.a - 1e-9, 0.0}));
  EXPECT_FALSE(contains(t, {d.a + 1e-9, 0.0}));
  EXPECT_TRUE(contains(t, {0.0, d.b - 1e-9}));
  EXPECT_FALSE(contains(t, {0.0, d.b + 1e-9}));
  // Internal tangency of end and side circles: |C_end - C_side| = r2 - r1.
  EXPECT_NEAR((d.end_center - d.side_center).norm(), d.r2 - d.r1, 1e-12);
}

// Centres 2a - delta apart along x: A's right end circle (centre a - r1) and
// B's left end circle (centre 2a - delta - (a - r1)) are 2 r1 - delta apart,
// so the overlap is delta, along +x (mid-direction of both end arcs), with the
// contact point midway, (a - delta/2, 0); the force is central: no torque.
TEST(ContactGeometry, OvalTipToTip) {
  const OvalDims d = oval_dims(make_oval());
  const World w = evaluate({{oval_spec(), {0, 0}, 0.0}, {oval_spec(), {2 * d.a - kDelta, 0}, 0.0}});
  ASSERT_EQ(w.contacts.size(), 1u);
  const Contact& c = w.contacts[0];
  EXPECT_NEAR(c.overlap, kDelta, 1e-12);
  EXPECT_NEAR(c.normal.x(), 1.0, 1e-15);
  EXPECT_NEAR(c.normal.y(), 0.0, 1e-15);
  EXPECT_NEAR(c.point.x(), d.a - 0.5 * kDelta, 1e-12);
  EXPECT_NEAR(c.point.y(), 0.0, 1e-15);
  EXPECT_NEAR(w.particles.fx[1], kDelta, 1e-15);
  EXPECT_NEAR(w.particles.fx[0], -kDelta, 1e-15);
  EXPECT_NEAR(w.particles.tz[0], 0.0, 1e-18);
  EXPECT_NEAR(w.particles.tz[1], 0.0, 1e-18);
  expect_forces_match_contacts(w);
}

// Stacked along y at 2b - delta: A's top side circle (centre -(r2 - b)) and
// B's bottom side circle (centre 2b - delta + (r2 - b)) are 2 r2 - delta apart.
TEST(ContactGeometry, OvalSideToSide) {
  const OvalDims d = oval_dims(make_oval());
  const World w = evaluate({{oval_spec(), {0, 0}, 0.0}, {oval_spec(), {0, 2 * d.b - kDelta}, 0.0}});
  ASSERT_EQ(w.contacts.size(), 1u);
  const Contact& c = w.contacts[0];
  EXPECT_NEAR(c.overlap, kDelta, 1e-12);
  EXPECT_NEAR(c.normal.x(), 0.0, 1e-15);
  EXPECT_NEAR(c.normal.y(), 1.0, 1e-15);
  EXPECT_NEAR(c.point.y(), d.b - 0.5 * kDelta, 1e-12);
  EXPECT_NEAR(w.particles.tz[0], 0.0, 1e-18);
  EXPECT_NEAR(w.particles.tz[1], 0.0, 1e-18);
  expect_forces_match_contacts(w);
}

// T: B turned by pi/2 presents its side to A's tip. B's top side circle
// (body centre (0, -(r2 - b))) lands at x_B + (r2 - b) with its arc facing -x;
// with x_B = a + b - delta it is r1 + r2 - delta from A's end centre a - r1.
TEST(ContactGeometry, OvalTipToSideMatchesExactAndBruteForce) {
  const ShapeTemplate t = make_oval();
  const OvalDims d = oval_dims(t);
  const Vec2 xb(d.a + d.b - kDelta, 0.0);
  const World w = evaluate({{oval_spec(), {0, 0}, 0.0}, {oval_spec(), xb, kPi / 2}});
  ASSERT_EQ(w.contacts.size(), 1u);
  const Contact& c = w.contacts[0];
  EXPECT_NEAR(c.overlap, kDelta, 1e-12);
  EXPECT_NEAR(c.normal.x(), 1.0, 1e-15);
  EXPECT_NEAR(c.normal.y(), 0.0, 1e-12);
  EXPECT_NEAR(c.point.x(), d.a - 0.5 * kDelta, 1e-12);
  const Penetration pen = penetration({t, {0, 0}, 0.0}, {t, xb, kPi / 2});
  EXPECT_NEAR(pen.depth, kDelta, 1e-12);  // the brute force agrees with the derivation
  EXPECT_NEAR(c.overlap, pen.depth, 1e-12);
  expect_forces_match_contacts(w);
}

// General poses: B placed (by bisection on the brute force) along a direction
// u at signed penetration +delta, -1e-3 (a gap) and +1e-3. The engine must
// report exactly one contact with the brute-force depth, normal and midpoint
// when they overlap and none across the gap; the gap is confirmed by the
// distance between finely sampled outlines.
TEST(ContactGeometry, OvalGeneralPosesMatchBruteForce) {
  const ShapeTemplate t = make_oval();
  struct Pose {
    double angle_a, angle_b, dir, size_b;
  };
  const Pose poses[] = {{0.3, 1.1, 0.7, 1.0},  {0.0, 0.0, 0.45, 1.0}, {-0.8, 2.0, 2.5, 1.4},
                        {1.2, -0.4, -1.9, 0.6}, {0.1, 0.9, 0.62, 1.0}, {2.7, 0.35, 4.0, 1.7}};
  for (const Pose& pose : poses) {
    SCOPED_TRACE(testing::Message() << "angles " << pose.angle_a << ", " << pose.angle_b << ", direction "
                                    << pose.dir << ", size " << pose.size_b);
    const Placed a{t, {0.2, -0.1}, pose.angle_a, 1.0};
    Placed b{t, {0, 0}, pose.angle_b, pose.size_b};
    const Vec2 u = unit(pose.dir);
    for (double target : {kDelta, -1e-3, 1e-3}) {
      b.pos = a.pos + place_along(a, b, u, target) * u;
      const Penetration pen = penetration(a, b);
      ASSERT_NEAR(pen.depth, target, 1e-12);
      const World w = evaluate({{oval_spec(), a.pos, a.angle, a.size}, {oval_spec(), b.pos, b.angle, b.size}});
      if (target < 0.0) {
        EXPECT_EQ(w.contacts.size(), 0u) << "separated by " << -target;
        EXPECT_NEAR(sampled_gap(a, b), -target, 1e-6);
        continue;
      }
      ASSERT_EQ(w.contacts.size(), 1u) << "overlap " << target;
      const Contact& c = w.contacts[0];
      EXPECT_NEAR(c.overlap, pen.depth, 1e-11);
      EXPECT_NEAR(c.normal.x(), pen.normal.x(), 1e-6);
      EXPECT_NEAR(c.normal.y(), pen.normal.y(), 1e-6);
      EXPECT_NEAR((c.point - pen.point).norm(), 0.0, 1e-6);
      EXPECT_EQ(c.group_i, 0);
      EXPECT_EQ(c.group_j, 0);
      expect_forces_match_contacts(w);
    }
  }
}

// Random poses (fixed seed) of an oval against an oval or a circle of random
// size in the 0.56-1.7 range, at a random signed penetration in
// [-2e-3, 2e-3]: one contact with the brute-force depth when they overlap,
// none when apart.
TEST(ContactGeometry, OvalRandomPosesMatchBruteForce) {
  const ShapeTemplate oval = make_oval(), circle = make_circle();
  std::mt19937 rng(20240611);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int trial = 0; trial < 24; ++trial) {
    const bool with_circle = trial % 3 == 2;
    const Placed a{oval, {0, 0}, 2 * kPi * uniform(rng), 1.0};
    Placed b{with_circle ? circle : oval, {0, 0}, 2 * kPi * uniform(rng), 0.56 + 1.14 * uniform(rng)};
    const Vec2 u = unit(2 * kPi * uniform(rng));
    const double target = 2e-3 * (2 * uniform(rng) - 1);
    b.pos = place_along(a, b, u, target) * u;
    const Penetration pen = penetration(a, b);
    SCOPED_TRACE(testing::Message() << "trial " << trial << ": angles " << a.angle << ", " << b.angle << ", size "
                                    << b.size << ", depth " << pen.depth);
    const World w =
        evaluate({{oval_spec(), a.pos, a.angle}, {with_circle ? circle_spec() : oval_spec(), b.pos, b.angle, b.size}});
    ASSERT_EQ(w.contacts.size(), pen.depth > 0 ? 1u : 0u);
    if (pen.depth > 0) {
      EXPECT_NEAR(w.contacts[0].overlap, pen.depth, 1e-11);
      EXPECT_NEAR(w.contacts[0].normal.dot(pen.normal), 1.0, 1e-10);
    }
  }
}

// Ovals of higher aspect ratios stacked side by side (near-parallel). With
// b = 1, r1 = 1/a and r2 = a (a + 1) / 2 (the tangency condition), so r2 > 2b
// once a > (sqrt(17) - 1) / 2 = 1.56. Then, besides the true pair (A's top
// side circle vs B's bottom side circle), A's bottom side circle (centre
// (0, r2 - b)) and B's top side circle (centre y_B - (r2 - b)) overlap by
// about 4b (centres 2 r2 - 4b apart for y_B = 2b), and their normal, -y, lies
// on both of their arcs although these arcs are on the far sides of the two
// bodies. That far-side pair must not become a contact: the engine must give
// the brute-force answer (one contact of the true depth, or none across a
// gap) and must not throw NumericalBlowup (the far-side overlap exceeds
// overlap_limit * r2 up to aspect ~5; beyond, it would pass silently as a
// contact ~4b deep).
TEST(ContactGeometry, HighAspectOvalsSideBySideHaveNoFarSideContact) {
  for (double aspect : {1.6, 2.0, 3.0, 6.0}) {
    ShapeSpec spec = oval_spec();
    spec.oval.aspect_ratio = aspect;
    const ShapeTemplate t = make_shape(spec);
    const OvalDims d = oval_dims(t);
    ASSERT_GT(d.r2, 2 * d.b);
    struct Pose {
      double angle_b, dir;
    };
    for (const Pose& pose : {Pose{0.0, kPi / 2}, Pose{0.0, kPi / 2 - 0.05}, Pose{0.1, kPi / 2 + 0.05},
                             Pose{-0.2, kPi / 2 - 0.1}}) {
      for (double target : {kDelta, -1e-3}) {
        SCOPED_TRACE(testing::Message() << "aspect " << aspect << ", angle " << pose.angle_b << ", direction "
                                        << pose.dir << ", penetration " << target);
        const Placed a{t, {0, 0}, 0.0, 1.0};
        Placed b{t, {0, 0}, pose.angle_b, 1.0};
        const Vec2 u = unit(pose.dir);
        b.pos = place_along(a, b, u, target) * u;
        World w;
        EXPECT_NO_THROW(w = evaluate({{spec, a.pos, a.angle}, {spec, b.pos, b.angle}}));
        EXPECT_EQ(w.contacts.size(), target > 0 ? 1u : 0u);
        if (target > 0 && w.contacts.size() == 1) {
          EXPECT_NEAR(w.contacts[0].overlap, target, 1e-11);
        }
      }
    }
  }
}

// A circle (radius rc = 0.2) held at constant overlap delta while its normal
// direction alpha sweeps across A's end/side junction at phi: the outline
// point is C_end + r1 n(alpha) for alpha < phi and C_side + r2 n(alpha) beyond
// (the normal is continuous at the G1 junction), the circle's centre is that
// point + (rc - delta) n. Then a straight pass along the junction's tangent:
// the overlap varies continuously, agrees with the brute force, and there is
// always exactly one contact. (Both grids step over the exact junction
// direction, which OvalCircleExactlyAtArcJunction tests on its own.)
TEST(ContactGeometry, OvalCircleAcrossEndSideJunction) {
  const ShapeTemplate t = make_oval();
  const OvalDims d = oval_dims(t);
  const double rc = 0.2, delta = 1e-3;
  for (int k = -100; k < 100; ++k) {
    const double alpha = d.phi + 0.05 * (k + 0.5) / 100.0;
    const Vec2 n = unit(alpha);
    const Vec2 outline = alpha < d.phi ? Vec2(d.end_center + d.r1 * n) : Vec2(d.side_center + d.r2 * n);
    const World w = evaluate({{oval_spec(), {0, 0}, 0.0}, {circle_spec(), outline + (rc - delta) * n, 0.0, 2 * rc}});
    ASSERT_EQ(w.contacts.size(), 1u) << "alpha - phi = " << alpha - d.phi;
    EXPECT_NEAR(w.contacts[0].overlap, delta, 1e-12) << "alpha - phi = " << alpha - d.phi;
    EXPECT_NEAR(w.contacts[0].normal.x(), n.x(), 1e-12);
    EXPECT_NEAR(w.contacts[0].normal.y(), n.y(), 1e-12);
  }

  const Vec2 nj = unit(d.phi), tj = perp(nj);
  const Vec2 junction = d.end_center + d.r1 * nj;
  EXPECT_NEAR((junction - d.side_center).norm(), d.r2, 1e-12);  // the junction is on both circles
  const Placed a{t, {0, 0}, 0.0, 1.0};
  const Placed probe_shape{make_circle(), {0, 0}, 0.0, 2 * rc};
  double previous = -1.0;
  for (int k = -200; k < 200; ++k) {
    const double s = 0.01 * (k + 0.5) / 200.0;  // step 5e-5 along the tangent
    Placed probe = probe_shape;
    probe.pos = junction + (rc - delta) * nj + s * tj;
    const World w = evaluate({{oval_spec(), {0, 0}, 0.0}, {circle_spec(), probe.pos, 0.0, 2 * rc}});
    ASSERT_EQ(w.contacts.size(), 1u) << "s = " << s;
    const double overlap = w.contacts[0].overlap;
    EXPECT_NEAR(overlap, penetration(a, probe).depth, 1e-11) << "s = " << s;
    EXPECT_LE(overlap, delta + 1e-12);
    // |d overlap / ds| = |s| / (effective radius) < 0.1 here: steps change it by < 5e-6.
    if (previous >= 0.0) {
      EXPECT_NEAR(overlap, previous, 1e-5) << "jump at s = " << s;
    }
    previous = overlap;
  }
}

// The same circle with its normal exactly along the junction direction phi
// (centre on the line through the side and end centres): both candidate
// circle pairs (end circle and top side circle of A vs the circle) overlap by
// delta and the junction belongs to both arcs (closed spans), so there must
// be one contact, although rounding can put n . mid an ulp below cos_half for
// both arcs.
TEST(ContactGeometry, OvalCircleExactlyAtArcJunction) {
  const OvalDims d = oval_dims(make_oval());
  const double rc = 0.2, delta = 1e-3;
  const Vec2 n = unit(d.phi);
  const char* names[2] = {"junction from the end circle", "junction from the side circle"};
  const Vec2 outlines[2] = {d.end_center + d.r1 * n, d.side_center + d.r2 * n};
  for (int k = 0; k < 2; ++k) {
    const World w = evaluate({{oval_spec(), {0, 0}, 0.0}, {circle_spec(), outlines[k] + (rc - delta) * n, 0.0, 2 * rc}});
    EXPECT_EQ(w.contacts.size(), 1u) << names[k] << ": junction contact lost";
    if (w.contacts.size() == 1) {
      EXPECT_NEAR(w.contacts[0].overlap, delta, 1e-12) << names[k];
    }
  }
}

// A circle pressing on A's top side off the centre line, at direction alpha
// from the side circle's centre C = (0, -(r2 - b)): the normal passes through
// C, not through A's centre, so the force fn n applied at the contact point P
// gives A the torque  (P x (-fn n))_z = -fn (C x n)_z = -fn (r2 - b) n_x,
// and the circle (lever arm along n) none.
TEST(ContactGeometry, OffCentreNormalForceOnOvalGivesTorqueRxF) {
  const OvalDims d = oval_dims(make_oval());
  const double rc = 0.25, alpha = kPi / 2 - 0.25;  // inside the side arc (phi < alpha < pi - phi)
  ASSERT_GT(alpha, d.phi);
  const Vec2 n = unit(alpha);
  const Vec2 xc = d.side_center + (d.r2 + rc - kDelta) * n;
  const World w = evaluate({{oval_spec(), {0, 0}, 0.0}, {circle_spec(), xc, 0.0, 2 * rc}});
  ASSERT_EQ(w.contacts.size(), 1u);
  const Contact& c = w.contacts[0];
  EXPECT_NEAR(c.overlap, kDelta, 1e-12);
  EXPECT_NEAR(c.normal.x(), n.x(), 1e-12);
  EXPECT_NEAR(c.normal.y(), n.y(), 1e-12);
  const Vec2 f = c.force_on_j();
  const Particles& p = w.particles;
  EXPECT_NEAR(p.tz[0], cross(c.point, -f), 1e-16);
  EXPECT_NEAR(p.tz[0], -c.fn * (d.r2 - d.b) * n.x(), 1e-15);
  EXPECT_LT(p.tz[0], -1e-6);  // clockwise: pushed down right of the centre
  EXPECT_NEAR(p.tz[1], 0.0, 1e-18);
  EXPECT_NEAR(p.fx[0], -f.x(), 1e-16);
  EXPECT_NEAR(p.fy[0], -f.y(), 1e-16);
}

// ---------------------------------------------------------------------------
// Nobbies
// ---------------------------------------------------------------------------

// A's satellite 0 points along +x; B at angle pi/5 has satellite 2 at
// 4 pi/5 + pi/5 = pi, pointing at A. With x_B = 2 (d + rho) - delta the two
// satellite centres are 2 rho - delta apart; the central circles (2(d + rho)
// - delta > 2R) and all other pairs are clear.
TEST(ContactGeometry, NobbyOnePointTipToTip) {
  const NobbyDims nd = nobby_dims(make_nobby());
  const double xb = 2 * (nd.d + nd.rho) - kDelta;
  const World w = evaluate({{nobby_spec(), {0, 0}, 0.0}, {nobby_spec(), {xb, 0}, kPi / 5}});
  ASSERT_EQ(w.contacts.size(), 1u);
  const Contact& c = w.contacts[0];
  EXPECT_NEAR(c.overlap, kDelta, 1e-12);
  EXPECT_NEAR(c.normal.x(), 1.0, 1e-15);
  EXPECT_NEAR(c.normal.y(), 0.0, 1e-12);
  EXPECT_NEAR(c.point.x(), nd.d + nd.rho - 0.5 * kDelta, 1e-12);
  EXPECT_EQ(c.group_i, 1);  // A's satellite 0 = circle 1
  EXPECT_EQ(c.group_j, 3);  // B's satellite 2 = circle 3
  EXPECT_NEAR(w.particles.tz[0], 0.0, 1e-15);
  EXPECT_NEAR(w.particles.tz[1], 0.0, 1e-15);
  expect_forces_match_contacts(w);
}

// B's satellite 3 (at 6 pi/5 = pi + pi/5 for angle 0) sits in A's notch
// between satellites 0 and 1, on the bisector u = n(pi/5), pointing at A.
// Its centre t u is at distance D from each of A's satellite centres where
//   D^2 = t^2 - 2 t d cos(pi/5) + d^2,
// so D = 2 rho - delta at  t = d cos(pi/5) + sqrt((2 rho - delta)^2 - d^2 sin^2(pi/5)).
// With the default ratios the notch is too narrow for the satellite to reach
// A's central circle (t > R + rho); B's centre is at (t + d) u.
TEST(ContactGeometry, NobbyTwoPointSatelliteInNotch) {
  const NobbyDims nd = nobby_dims(make_nobby());
  ASSERT_EQ(nd.n, 5);
  const double s = std::sin(kPi / 5), co = std::cos(kPi / 5);
  const double t = nd.d * co + std::sqrt(std::pow(2 * nd.rho - kDelta, 2) - nd.d * nd.d * s * s);
  ASSERT_GT(t, nd.R + nd.rho);  // the satellite stays off A's central circle
  const Vec2 u = unit(kPi / 5);
  const World w = evaluate({{nobby_spec(), {0, 0}, 0.0}, {nobby_spec(), (t + nd.d) * u, 0.0}});
  ASSERT_EQ(w.contacts.size(), 2u);
  std::set<std::pair<int, int>> groups;
  for (const Contact& c : w.contacts) {
    EXPECT_NEAR(c.overlap, kDelta, 1e-12);
    EXPECT_EQ(c.group_j, 4);  // B's satellite 3
    groups.insert({c.group_i, c.group_j});
  }
  EXPECT_EQ(groups, (std::set<std::pair<int, int>>{{1, 4}, {2, 4}}));  // A's satellites 0 and 1
  EXPECT_NEAR(w.contacts[0].fn, w.contacts[1].fn, 1e-15);
  // Mirror-symmetric normals about u: the net force on B is along u, and both
  // bodies' torques cancel (each force passes through a satellite centre that
  // the mirror maps onto the other's).
  const Particles& p = w.particles;
  const Vec2 f(p.fx[1], p.fy[1]);
  EXPECT_GT(f.dot(u), 1.5 * kDelta);
  EXPECT_NEAR(cross(u, f), 0.0, 1e-15);
  EXPECT_NEAR(p.fx[0], -p.fx[1], 1e-18);
  EXPECT_NEAR(p.fy[0], -p.fy[1], 1e-18);
  EXPECT_NEAR(p.tz[0], 0.0, 1e-15);
  EXPECT_NEAR(p.tz[1], 0.0, 1e-15);
  expect_forces_match_contacts(w);
}

// Three-point nobby contact. Found offline: keep B's satellite 3 touching A's
// satellites 0 and 1 (its centre at t0 u, t0 = d cos(pi/5) + sqrt(4 rho^2 -
// d^2 sin^2(pi/5)), the delta = 0 notch position) and turn B about that
// centre by beta; at beta ~ 0.625 B's satellite 2 reaches A's satellite 1
// first, while every other circle pair stays >= 0.08 R apart. The test then
// solves (Newton, 3 equations in x_B, y_B, theta_B) for the pose where these
// three pairs overlap by 1e-4, 2e-4 and 1.5e-4.
TEST(ContactGeometry, NobbyThreePoint) {
  const ShapeTemplate t = make_nobby();
  const NobbyDims nd = nobby_dims(t);
  ASSERT_EQ(nd.n, 5);
  struct Pair {
    int a, b;  // circle indices in A and B
    double overlap;
  };
  const Pair pairs[3] = {{1, 4, 1e-4}, {2, 4, 2e-4}, {2, 3, 1.5e-4}};
  const double s = std::sin(kPi / 5), co = std::cos(kPi / 5);
  const double t0 = nd.d * co + std::sqrt(4 * nd.rho * nd.rho - nd.d * nd.d * s * s);
  const double beta = 0.625;
  Vec2 xb = t0 * unit(kPi / 5) + nd.d * unit(kPi / 5 + beta);
  double th = beta;
  auto residuals = [&](const Vec2& x, double angle, double jac[3][3], double r[3]) {
    for (int k = 0; k < 3; ++k) {
      const OutlineCircle& ca = t.circles[static_cast<std::size_t>(pairs[k].a)];
      const OutlineCircle& cb = t.circles[static_cast<std::size_t>(pairs[k].b)];
      const Vec2 arm = rotate(cb.center, angle);
      const Vec2 e = x + arm - ca.center;
      const double dist = e.norm();
      r[k] = dist - (ca.radius + cb.radius - pairs[k].overlap);
      const Vec2 eh = e / dist;
      jac[k][0] = eh.x();
      jac[k][1] = eh.y();
      jac[k][2] = eh.dot(perp(arm));
    }
  };
  double r[3], j[3][3];
  for (int it = 0; it < 50; ++it) {
    residuals(xb, th, j, r);
    // Cramer's rule for J dx = -r.
    auto det3 = [](const double m[3][3]) {
      return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
             m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    };
    const double det = det3(j);
    ASSERT_GT(std::abs(det), 1e-6);
    double dx[3];
    for (int col = 0; col < 3; ++col) {
      double m[3][3];
      for (int row = 0; row < 3; ++row)
        for (int c = 0; c < 3; ++c) m[row][c] = c == col ? -r[row] : j[row][c];
      dx[col] = det3(m) / det;
    }
    xb += Vec2(dx[0], dx[1]);
    th += dx[2];
  }
  residuals(xb, th, j, r);
  for (double v : r) ASSERT_NEAR(v, 0.0, 1e-14);
  EXPECT_NEAR(th, beta, 0.05);  // converged to the configuration found offline
  // Every other circle pair is clear.
  for (std::size_t ia = 0; ia < t.circles.size(); ++ia) {
    for (std::size_t ib = 0; ib < t.circles.size(); ++ib) {
      const bool listed = std::any_of(std::begin(pairs), std::end(pairs), [&](const Pair& q) {
        return q.a == static_cast<int>(ia) && q.b == static_cast<int>(ib);
      });
      if (listed) continue;
      const double gap = (xb + rotate(t.circles[ib].center, th) - t.circles[ia].center).norm() -
                         t.circles[ia].radius - t.circles[ib].radius;
      EXPECT_GT(gap, 0.05 * nd.R) << "circles " << ia << ", " << ib;
    }
  }

  const World w = evaluate({{nobby_spec(), {0, 0}, 0.0}, {nobby_spec(), xb, th}});
  ASSERT_EQ(w.contacts.size(), 3u);
  const Placed a{t, {0, 0}, 0.0, 1.0}, b{t, xb, th, 1.0};
  std::set<std::pair<int, int>> groups;
  for (const Contact& c : w.contacts) {
    groups.insert({c.group_i, c.group_j});
    const Pair* expected = nullptr;
    for (const Pair& q : pairs)
      if (q.a == c.group_i && q.b == c.group_j) expected = &q;  // a nobby circle's group is its index
    ASSERT_NE(expected, nullptr) << "unexpected groups " << c.group_i << ", " << c.group_j;
    EXPECT_NEAR(c.overlap, expected->overlap, 1e-12);
    // The point lies midway: overlap/2 inside each body, near both outlines.
    const double da = outline_distance(a, c.point), db = outline_distance(b, c.point);
    EXPECT_LT(da, c.overlap);
    EXPECT_LT(db, c.overlap);
    EXPECT_NEAR(da, 0.5 * c.overlap, 1e-12);
    EXPECT_NEAR(db, 0.5 * c.overlap, 1e-12);
  }
  EXPECT_EQ(groups.size(), 3u);  // distinct history group pairs
  expect_forces_match_contacts(w);
}

// History groups: each nobby circle is its own group (its index), ovals and
// circles have the single group 0.
TEST(ContactGeometry, HistoryGroups) {
  const ShapeTemplate nobby = make_nobby();
  for (std::size_t k = 0; k < nobby.circles.size(); ++k) EXPECT_EQ(nobby.circles[k].history_group, static_cast<int>(k));
  EXPECT_EQ(nobby.history_groups, static_cast<int>(nobby.circles.size()));
  const ShapeTemplate oval = make_oval();
  for (const OutlineCircle& c : oval.circles) EXPECT_EQ(c.history_group, 0);

  // Ovals tip to side (several of their circles overlap the neighbour's
  // circles): the one contact is (0, 0).
  const OvalDims d = oval_dims(oval);
  const World w = evaluate({{oval_spec(), {0, 0}, 0.0}, {oval_spec(), {d.a + d.b - kDelta, 0}, kPi / 2}});
  ASSERT_EQ(w.contacts.size(), 1u);
  EXPECT_EQ(w.contacts[0].group_i, 0);
  EXPECT_EQ(w.contacts[0].group_j, 0);

  // Nobby notch: two contacts, distinct group pairs sharing B's satellite.
  const NobbyDims nd = nobby_dims(nobby);
  const double t = nd.d * std::cos(kPi / 5) +
                   std::sqrt(std::pow(2 * nd.rho - kDelta, 2) - std::pow(nd.d * std::sin(kPi / 5), 2));
  const World wn = evaluate({{nobby_spec(), {0, 0}, 0.0}, {nobby_spec(), (t + nd.d) * unit(kPi / 5), 0.0}});
  ASSERT_EQ(wn.contacts.size(), 2u);
  EXPECT_NE(std::make_pair(wn.contacts[0].group_i, wn.contacts[0].group_j),
            std::make_pair(wn.contacts[1].group_i, wn.contacts[1].group_j));
  for (const Contact& c : wn.contacts) {
    EXPECT_GE(c.group_i, 1);  // satellites, not the central circle
    EXPECT_GE(c.group_j, 1);
  }
}

// ---------------------------------------------------------------------------
// Mixed pairs, aligned along x, overlap delta each:
//  oval (0) - circle (1) at x = a + rc - delta: end circle a - r1, r1 vs rc;
//  nobby (0) - circle (1) at x = d + rho + rc - delta: satellite 0 vs circle;
//  oval (0) - nobby (1) at angle pi (satellite 0 pointing at -x), centre
//  a + d + rho - delta: end circle vs satellite, r1 + rho - delta apart.
// ---------------------------------------------------------------------------

TEST(ContactGeometry, MixedPairsAligned) {
  const OvalDims d = oval_dims(make_oval());
  const NobbyDims nd = nobby_dims(make_nobby());
  const double rc = 0.3;
  struct Case {
    const char* name;
    std::vector<Body> bodies;
    int group_i, group_j;
    double point_x;
  };
  const Case cases[] = {
      {"oval-circle", {{oval_spec(), {0, 0}, 0.0}, {circle_spec(), {d.a + rc - kDelta, 0}, 0.0, 2 * rc}}, 0, 0,
       d.a - 0.5 * kDelta},
      {"circle-oval", {{circle_spec(), {-d.a - rc + kDelta, 0}, 0.0, 2 * rc}, {oval_spec(), {0, 0}, 0.0}}, 0, 0,
       -d.a + 0.5 * kDelta},
      {"nobby-circle",
       {{nobby_spec(), {0, 0}, 0.0}, {circle_spec(), {nd.d + nd.rho + rc - kDelta, 0}, 0.0, 2 * rc}}, 1, 0,
       nd.d + nd.rho - 0.5 * kDelta},
      {"oval-nobby", {{oval_spec(), {0, 0}, 0.0}, {nobby_spec(), {d.a + nd.d + nd.rho - kDelta, 0}, kPi}}, 0, 1,
       d.a - 0.5 * kDelta},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(k.name);
    const World w = evaluate(k.bodies);
    ASSERT_EQ(w.contacts.size(), 1u);
    const Contact& c = w.contacts[0];
    EXPECT_NEAR(c.overlap, kDelta, 1e-12);
    EXPECT_NEAR(c.normal.x(), 1.0, 1e-15);
    EXPECT_NEAR(c.normal.y(), 0.0, 1e-12);
    EXPECT_NEAR(c.point.x(), k.point_x, 1e-12);
    EXPECT_NEAR(c.point.y(), 0.0, 1e-12);
    EXPECT_EQ(c.group_i, k.group_i);
    EXPECT_EQ(c.group_j, k.group_j);
    EXPECT_NEAR(w.particles.tz[0], 0.0, 1e-15);
    EXPECT_NEAR(w.particles.tz[1], 0.0, 1e-15);
    expect_forces_match_contacts(w);
  }
}
