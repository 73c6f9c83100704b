// The flexible boundary's kinematics and statics on a hexagonal lattice: a continued probe starts
// in the periodic cell's affine motion about the origin, body damping then acts on the motion
// relative to the boundary's flow (Eqs. 1-2 and the cell's vertical rate), and in bending the
// sides hold the Euler-Bernoulli moment.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/equilibrium.hpp"
#include "engine/packing.hpp"
#include "engine/probe.hpp"
#include "engine/stress.hpp"

using namespace granbend;

namespace {

World lattice(double overlap) {
  WorldParams params;
  params.law.mu = 100.0;  // no sliding (physics.md)
  World w = make_hex_lattice(12, 12, 1.0, overlap, params);
  step(w);
  return w;
}

}  // namespace

TEST(FlexibleBoundary, ContinuedMotionIsTheCellsAffineFieldAboutTheOrigin) {
  // The periodic cell deforms at (exx, eyy) = (-2e-5, 1e-5) when it is converted: every particle
  // with contacts gets v += (exx (x - o_x), eyy (y - o_y)) about the boundary's origin.
  World w = lattice(1e-3);
  w.cell.lx_rate = -2e-5 * w.cell.lx;
  w.cell.ly_rate = 1e-5 * w.cell.ly;
  const double p0 = pressure(cell_stress(w));
  FlexibleBoundary b = convert_to_flexible(w, p0);
  EXPECT_EQ(b.cell_strain_rate, Vec2(-2e-5, 1e-5));
  b.origin = Vec2(0.3, -0.4);
  const std::vector<double> vx = w.particles.vx, vy = w.particles.vy;
  continue_cell_motion(w, b);
  const Particles& p = w.particles;
  for (std::size_t k = 0; k < p.count(); ++k) {
    EXPECT_NEAR(p.vx[k] - vx[k], -2e-5 * (p.x[k] - 0.3), 1e-20) << k;
    EXPECT_NEAR(p.vy[k] - vy[k], 1e-5 * (p.y[k] + 0.4), 1e-20) << k;
  }
}

TEST(FlexibleBoundary, DampingActsOnTheMotionRelativeToTheBoundaryFlow) {
  // With damping_follows_flow, a particle moving with the boundary's flow about the origin,
  // v = (exx x1 + psi x1 x2, eyy x2), w = -psi x1 (Eqs. 1-2, and the cell's vertical rate at the
  // conversion), has no kinetic energy relative to it; one at rest has that of the flow.
  World w = lattice(1e-3);
  w.cell.ly_rate = 3e-5 * w.cell.ly;
  FlexibleBoundary b = convert_to_flexible(w, pressure(cell_stress(w)));
  b.origin = Vec2(0.2, 0.1);
  b.eps_rate = -4e-5;
  b.psi_rate = 2e-6;
  b.damping_follows_flow = true;
  apply_flexible_boundary(w, b);
  Particles& p = w.particles;
  const std::size_t k = 7;
  ASSERT_FALSE(p.dof[k] & kPrescribedX);
  const double x1 = p.x[k] - 0.2, x2 = p.y[k] - 0.1;
  const double fx = -4e-5 * x1 + 2e-6 * x1 * x2, fy = 3e-5 * x2, fw = -2e-6 * x1;
  p.vx[k] = fx;
  p.vy[k] = fy;
  p.w[k] = fw;
  EXPECT_NEAR(relative_kinetic_energy(w, k), 0.0, 1e-30);
  p.vx[k] = p.vy[k] = p.w[k] = 0.0;
  const double flow = 0.5 * p.mass[k] * (fx * fx + fy * fy) + 0.5 * p.inertia[k] * fw * fw;
  EXPECT_NEAR(relative_kinetic_energy(w, k), flow, 1e-12 * flow);
}

TEST(FlexibleBoundary, SidesHoldTheBendingMoment) {
  // A relaxed bending probe of psi on an elastic lattice of n rows, kn = kt (E = sqrt3 k,
  // physics.md): the Euler-Bernoulli stress sigma_11 = E psi x2 makes the sides hold the bending
  // moment about the origin, +M on the left and -M on the right (side_reactions: the moment of the
  // horizontal reactions, -x2 f_1, plus the spin reactions). Across a vertical cut the stress
  // passes through the contacts: 2/3 of sigma_11 through the horizontal ones on the n rows
  // (x2 = (r - (n - 1) / 2) h) and 1/3 through the diagonal ones on the n - 1 lines between rows
  // (kn = kt: per particle, kn a^2 e against 2 (kn + 3 kt) a^2 e / 16), so with sum x2^2 = h^2 m (m^2 - 1) / 12
  // over m equally spaced lines, M = E psi h^3 [2/3 n (n^2 - 1) + 1/3 (n - 1)((n - 1)^2 - 1)] / 12.
  // Measured 5.4e-5 off (the spin reactions of disks are 4e-5 of M).
  World w = lattice(5e-4);
  ProbeParams prm;
  prm.strain_increment = 2e-4;
  RelaxCriterion relax;
  relax.force_ratio = relax.moment_ratio = 1e-7;
  prm.relax = relax;
  PreparedState s = prepare_probe_state(w, pressure(cell_stress(w)), prm, relax);
  const ProbeResult r = run_probe(w, s.boundary, s.rve, ProbeKind::Bending, prm);
  ASSERT_TRUE(r.relax.converged);
  const double n = 12.0, h = std::sqrt(3.0) / 2.0 * (1.0 - 5e-4);
  const double m = std::sqrt(3.0) * r.d_psi * h * h * h *
                   (2.0 / 3.0 * n * (n * n - 1.0) + 1.0 / 3.0 * (n - 1.0) * ((n - 1.0) * (n - 1.0) - 1.0)) / 12.0;
  const double left = r.reactions_after.moment_left - r.reactions_before.moment_left;
  const double right = r.reactions_after.moment_right - r.reactions_before.moment_right;
  EXPECT_NEAR(left / m, 1.0, 5e-4);
  EXPECT_NEAR(right / m, -1.0, 5e-4);
}

TEST(FlexibleBoundary, SideReactionsAreWhatHoldsThePrescribedMotion) {
  // Statics of one side particle at (-3, 2) from the origin (prescribed x and rotation, no
  // contacts) under a load F along x and a torque T: the restraint holds it with -F and -T, whose
  // moment about the origin is (x1, x2) x (-F, 0) - T = 2 F - T.
  World w;
  w.cell.periodic = false;
  const int disk = add_shape(w, ShapeSpec{});
  add_particle(w, disk, 1.0, {-2.5, 2.5}, 0.0);
  add_particle(w, disk, 1.0, {4.0, 0.0}, 0.0);
  FlexibleBoundary b;
  b.origin = Vec2(0.5, 0.5);
  b.left = {0};
  b.right = {1};
  Particles& p = w.particles;
  p.dof[0] = p.dof[1] = kPrescribedX | kPrescribedRotation;
  const double force = 3e-4, torque = 5e-5;
  p.fx_ext[0] = force;
  p.tz_ext[0] = torque;
  const SideReactions r = side_reactions(w, b);
  EXPECT_DOUBLE_EQ(r.force_left, -force);
  EXPECT_DOUBLE_EQ(r.moment_left, 2.0 * force - torque);
  EXPECT_EQ(r.force_right, 0.0);
  EXPECT_EQ(r.moment_right, 0.0);
}

TEST(FlexibleBoundary, MembraneStripsGoToTheParticleReachingHighest) {
  // The top membrane presses p on each strip between the sides' top ends, on the ring particle
  // whose bounding circle reaches highest over the strip's centre (flexible_boundary.hpp). Three
  // top particles one apart, radii 0.75, 0.9, 0.75, the middle one raised by 0.3: the circles' tops
  // cross where 0.5 + sqrt(0.9^2 - (x - 2)^2) = 0.2 + sqrt(0.75^2 - (x - 1)^2) (bisection), at x12
  // and, by symmetry, 4 - x12; a strip no particle reaches (x < 0.25, x > 3.75) goes to its
  // neighbour's. So the loads are -p x12, -p (4 - 2 x12), -p x12, to a strip width.
  World w;
  w.cell.periodic = false;
  const int disk = add_shape(w, ShapeSpec{});
  const double r = 0.75, r2 = 0.9;
  add_particle(w, disk, 2 * r, {0.0, 0.0}, 0.0);  // left side
  add_particle(w, disk, 2 * r, {4.0, 0.0}, 0.0);  // right side
  add_particle(w, disk, 2 * r, {1.0, 0.2}, 0.0);
  add_particle(w, disk, 2 * r2, {2.0, 0.5}, 0.0);
  add_particle(w, disk, 2 * r, {3.0, 0.2}, 0.0);
  FlexibleBoundary b;
  b.pressure = 1e-3;
  b.strip_width = 1e-3;
  b.origin = Vec2(2.0, 0.1);
  b.left = {0};
  b.right = {1};
  b.chain = {0, 1, 4, 3, 2};
  b.top = {4, 3, 2};
  w.particles.dof[0] = w.particles.dof[1] = kPrescribedX | kPrescribedRotation;
  apply_flexible_boundary(w, b);
  auto f = [&](double x) { return 0.5 + std::sqrt(r2 * r2 - (x - 2) * (x - 2)) - 0.2 - std::sqrt(r * r - (x - 1) * (x - 1)); };
  double lo = 2.0 - r2, hi = 1.0 + r;  // the overlap of the two shadows
  for (int k = 0; k < 60; ++k) (f(0.5 * (lo + hi)) < 0.0 ? lo : hi) = 0.5 * (lo + hi);
  const double x12 = 0.5 * (lo + hi), p = b.pressure, tol = 1.01 * p * b.strip_width;
  const Particles& q = w.particles;
  EXPECT_NEAR(q.fy_ext[2], -p * x12, tol);
  EXPECT_NEAR(q.fy_ext[3], -p * (4.0 - 2.0 * x12), 2.0 * tol);
  EXPECT_NEAR(q.fy_ext[4], -p * x12, tol);
}
