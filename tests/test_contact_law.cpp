// The linear-frictional contact law (Section 2) one force evaluation at a time, with kn != kt != 1:
// normal force kn delta at the point midway in the overlap, the incremental tangential spring
// against the slip of the surfaces (spins included), the Coulomb cap and the spring it leaves, the
// springs' energies 1/2 kn delta^2 and 1/2 ft^2 / kt; and the measures built on contacts: the cell
// servo's Voigt stiffness against the hexagonal lattice's lambda + 2 mu, the equilibrium ratios,
// polygon moments of a rectangle.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/cell_control.hpp"
#include "engine/energy_budget.hpp"
#include "engine/equilibrium.hpp"
#include "engine/packing.hpp"
#include "engine/polygon.hpp"

using namespace granbend;

namespace {

// Disk 0 (size 1) at the origin, disk 1 (size 1.6) along n overlapping it by delta, open space.
struct Pair {
  World w;
  Vec2 n;
  double delta;
};

Pair pressed_pair(const ContactLaw& law, double delta) {
  Pair s{{}, Vec2(0.6, 0.8), delta};
  s.w.params.law = law;
  s.w.params.damping = DampingStyle::None;
  s.w.cell.periodic = false;
  const int disk = add_shape(s.w, ShapeSpec{});
  add_particle(s.w, disk, 1.0, {0.0, 0.0}, 0.0);
  add_particle(s.w, disk, 1.6, (1.3 - delta) * s.n, 0.0);
  update_time_step(s.w);
  return s;
}

void evaluate(World& w) {
  update_pairs(w);
  update_geometry(w);
  collide(w);
}

ContactLaw law(double kn, double kt, double mu) {
  ContactLaw l;
  l.kn = kn;
  l.kt = kt;
  l.mu = mu;
  return l;
}

}  // namespace

TEST(ContactLaw, NormalForceAtTheMidpointOfTheOverlap) {
  Pair s = pressed_pair(law(2.5, 0.7, 0.5), 2e-3);
  evaluate(s.w);
  ASSERT_EQ(s.w.contacts.size(), 1u);
  const Contact& c = s.w.contacts[0];
  // f_n = kn delta (the overlap from the centres' distance: round-off 3e-13 of delta)
  EXPECT_NEAR(c.fn, 2.5 * 2e-3, 2e-12 * 2.5 * 2e-3);
  EXPECT_NEAR((c.normal - s.n).norm(), 0.0, 1e-15);
  // The point midway between the two surfaces: r_0 - delta / 2 from disk 0's centre.
  EXPECT_NEAR((c.point - (0.5 - 1e-3) * s.n).norm(), 0.0, 1e-15);
  const Particles& p = s.w.particles;
  EXPECT_NEAR(p.fx[1], c.fn * s.n.x(), 1e-15);  // pushes disk 1 away along n ...
  EXPECT_NEAR(p.fy[1], c.fn * s.n.y(), 1e-15);
  EXPECT_NEAR(p.fx[0], -c.fn * s.n.x(), 1e-15);  // ... and disk 0 the other way
  EXPECT_NEAR(p.fy[0], -c.fn * s.n.y(), 1e-15);
  EXPECT_EQ(p.tz[0], 0.0);  // a central force
  double en = 0.0, et = 0.0;
  contact_elastic_energy(s.w, en, et);
  EXPECT_NEAR(en, 0.5 * 2.5 * 2e-3 * 2e-3, 4e-12 * 0.5 * 2.5 * 2e-3 * 2e-3);  // 1/2 kn delta^2
}

TEST(ContactLaw, TangentialSpringOpposesTheSlipOfTheSurfaces) {
  // One step with disk 1 moving along t = e3 x n at v and disk 0 spinning at w: the surfaces slip
  // at v_t = v - (r_0 w + r_1 * 0) (Section 2's incremental spring), so f_t on disk 1 is
  // -kt v_t dt, and the torques are r x f on each.
  const double kt = 0.7, v = 3e-3, spin = 2e-3;
  Pair s = pressed_pair(law(2.5, kt, 0.5), 2e-3);
  const Vec2 t = perp(s.n);
  Particles& p = s.w.particles;
  p.vx[1] = v * t.x();
  p.vy[1] = v * t.y();
  p.w[0] = spin;
  evaluate(s.w);
  const Contact& c = s.w.contacts[0];
  const double r0 = 0.5 - 1e-3, r1 = 0.8 - 1e-3;  // centres to the contact point
  const double vt = v - r0 * spin;
  EXPECT_NEAR(c.ft, -kt * vt * s.w.dt, 1e-18);
  EXPECT_FALSE(c.sliding);
  EXPECT_NEAR(p.tz[1], -r1 * c.ft, 1e-18);  // lever -r1 n, force ft t: torque -r1 ft
  EXPECT_NEAR(p.tz[0], -r0 * c.ft, 1e-18);  // lever r0 n, force -ft t
  double en = 0.0, et = 0.0;
  contact_elastic_energy(s.w, en, et);
  EXPECT_NEAR(et, 0.5 * c.ft * c.ft / kt, 1e-24);  // 1/2 kt u_t^2 = 1/2 f_t^2 / kt
}

TEST(ContactLaw, SlidingStopsAtTheCoulombLimitAndUnloadsFromIt) {
  // A slip far beyond mu fn / kt in one step: |f_t| = mu fn against the slip, and the spring is
  // left at the cap, so a small reversed slip unloads it at once by kt times that slip.
  const double kn = 2.5, kt = 0.7, mu = 0.3, delta = 2e-3;
  Pair s = pressed_pair(law(kn, kt, mu), delta);
  const Vec2 t = perp(s.n);
  Particles& p = s.w.particles;
  const double v = 10.0 * mu * kn * delta / (kt * s.w.dt);
  p.vx[1] = v * t.x();
  p.vy[1] = v * t.y();
  evaluate(s.w);
  EXPECT_TRUE(s.w.contacts[0].sliding);
  EXPECT_NEAR(s.w.contacts[0].ft, -mu * kn * delta, 1e-15);
  const double back = -0.1 * mu * kn * delta / (kt * s.w.dt);  // a reversed slip of a tenth of the cap
  p.vx[1] = back * t.x();
  p.vy[1] = back * t.y();
  evaluate(s.w);
  EXPECT_FALSE(s.w.contacts[0].sliding);
  EXPECT_NEAR(s.w.contacts[0].ft, -0.9 * mu * kn * delta, 1e-15);
}

TEST(CellControl, VoigtStiffnessOfTheHexLatticeIsLambdaPlusTwoMu) {
  // The servo's axis stiffness (1/A) sum (kn n_a^2 + kt t_a^2) l_a^2 over a hexagonal lattice is its
  // affine C_1111 = C_2222 = lambda + 2 mu = (sqrt3/4)(3 kn + kt) (physics.md), for any spacing.
  WorldParams params;
  params.law.kn = 2.0;
  params.law.kt = 0.5;
  World w = make_hex_lattice(8, 10, 1.3, 1e-3, params);
  evaluate(w);
  const Vec2 k = cell_axis_stiffness(w);
  const double c11 = std::sqrt(3.0) / 4.0 * (3.0 * 2.0 + 0.5);
  EXPECT_NEAR(k.x(), c11, 1e-12 * c11);
  EXPECT_NEAR(k.y(), c11, 1e-12 * c11);
}

TEST(Equilibrium, ForceRatioCountsOnlyFreeDegreesOfFreedom) {
  // Disk 0 held (its contact force is a reaction, not an imbalance); disk 1 free with an external
  // load balancing the contact: static equilibrium, force ratio 0. Then spin alone: its kinetic
  // energy 1/2 I w^2 over the contact's elastic energy.
  Pair s = pressed_pair(law(2.5, 0.7, 0.5), 2e-3);
  Particles& p = s.w.particles;
  p.dof[0] = kPrescribedX | kPrescribedY | kPrescribedRotation;
  p.fx_ext[1] = -2.5 * 2e-3 * s.n.x();
  p.fy_ext[1] = -2.5 * 2e-3 * s.n.y();
  evaluate(s.w);
  const EquilibriumMeasure m = measure_equilibrium(s.w);
  EXPECT_NEAR(m.force_ratio, 0.0, 1e-12);
  EXPECT_EQ(m.mean_normal_force, s.w.contacts[0].fn);
  // An imbalance dF on disk 1, a torque dT on it, and a third disk far away at rest: the ratios are
  // means over the free degrees of freedom, force_ratio = |dF| / 2 / fn (two free particles),
  // moment_ratio = |dT| / 2 / (fn * mean radius) (two free rotations; radii 0.5, 0.8, 0.6).
  add_particle(s.w, 0, 1.2, {10.0, 0.0}, 0.0);
  p.fx_ext[1] += 3e-4;
  p.tz_ext[1] = 2e-4;
  evaluate(s.w);
  const EquilibriumMeasure u = measure_equilibrium(s.w);
  const double fn = s.w.contacts[0].fn;
  EXPECT_NEAR(u.force_ratio, 3e-4 / 2.0 / fn, 1e-12);
  EXPECT_NEAR(u.moment_ratio, 2e-4 / 2.0 / (fn * (0.5 + 0.8 + 0.6) / 3.0), 1e-12);
  p.w[1] = 1e-3;
  const double elastic = 0.5 * 2.5 * 2e-3 * 2e-3;
  EXPECT_NEAR(kinetic_ratio_of(s.w, {0, 1}), 0.5 * p.inertia[1] * 1e-6 / elastic, 1e-12);
}

TEST(Polygon, RectangleMomentsAboutItsCentroid) {
  // b x h rectangle away from the origin: area b h, centroid its centre, I about the centroid's
  // horizontal axis b h^3 / 12 and vertical axis h b^3 / 12 (textbook).
  const double x0 = 2.0, y0 = -3.0, b = 4.0, h = 1.5;
  const std::vector<Vec2> r{{x0, y0}, {x0 + b, y0}, {x0 + b, y0 + h}, {x0, y0 + h}};
  const PolygonMoments m = polygon_moments(r);
  EXPECT_NEAR(m.area, b * h, 1e-14);
  EXPECT_NEAR((m.centroid - Vec2(x0 + b / 2, y0 + h / 2)).norm(), 0.0, 1e-14);
  EXPECT_NEAR(m.iyy, b * h * h * h / 12.0, 1e-13);
  EXPECT_NEAR(m.ixx, h * b * b * b / 12.0, 1e-13);
}
