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
  // A relaxed bending probe of psi on an elastic lattice (E = sqrt3 k, physics.md): the
  // Euler-Bernoulli stress sigma_11 = E psi x2 over the sample's height H makes the sides hold the
  // bending moment E psi H^3 / 12 about the origin, +M on the left and -M on the right
  // (side_reactions: the moment of the horizontal reactions, -x2 f_1, plus the spin reactions).
  // The discrete rows fall short of the continuum by O(D / H): measured 1 - M_side / M = 0.0834,
  // 0.0501, 0.0358 for 12, 20, 28 rows (1 / rows); tolerance 1.5 / rows.
  World w = lattice(5e-4);
  ProbeParams prm;
  prm.strain_increment = 2e-4;
  RelaxCriterion relax;
  relax.force_ratio = relax.moment_ratio = 1e-7;
  prm.relax = relax;
  PreparedState s = prepare_probe_state(w, pressure(cell_stress(w)), prm, relax);
  const ProbeResult r = run_probe(w, s.boundary, s.rve, ProbeKind::Bending, prm);
  ASSERT_TRUE(r.relax.converged);
  const int rows = 12;
  const double h = rows * std::sqrt(3.0) / 2.0 * (1.0 - 5e-4);
  const double m = std::sqrt(3.0) * r.d_psi * h * h * h / 12.0;
  const double left = r.reactions_after.moment_left - r.reactions_before.moment_left;
  const double right = r.reactions_after.moment_right - r.reactions_before.moment_right;
  EXPECT_NEAR(left / m, 1.0, 1.5 / rows);
  EXPECT_NEAR(right / m, -1.0, 1.5 / rows);
}
