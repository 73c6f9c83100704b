// Energy budget (engine/energy_budget.hpp): boundary work = kinetic + elastic
// energy + friction, dashpot and damping dissipation. Tolerances follow from
// the integrator: leapfrog with K~ = 1/2 m v_{n-1/2} v_{n+1/2} and trapezoid
// work sums is exact for a linear spring in 1D, and O(dt) otherwise (contacts
// opening within a step, dashpot and friction power at v_{n-1/2}).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/energy_budget.hpp"
#include "engine/flexible_boundary.hpp"
#include "engine/packing.hpp"
#include "engine/probe.hpp"
#include "engine/relax.hpp"
#include "engine/stress.hpp"

using namespace granbend;

namespace {

// Two equal disks, head-on, the right one approaching at speed v.
World head_on(double zeta, double time_step_factor, double v = 1e-2) {
  World w;
  w.params.law.normal_damping_ratio = zeta;
  w.params.damping = DampingStyle::None;
  w.params.time_step_factor = time_step_factor;
  w.cell.periodic = false;
  const int disk = add_shape(w, ShapeSpec{});
  add_particle(w, disk, 1.0, {0.0, 0.0}, 0.0);
  add_particle(w, disk, 1.0, {1.0 + 1e-3, 0.0}, 0.0);
  w.particles.vx[1] = -v;
  update_time_step(w);
  return w;
}

// Steps through the whole collision; returns the largest |residual| / initial energy.
double collide_through(World& w, double* dissipated = nullptr) {
  double worst = 0.0;
  bool touched = false;
  for (int k = 0; k < 1'000'000; ++k) {
    step(w);
    const EnergyBudget b = energy_budget(w);
    worst = std::max(worst, std::abs(b.residual()) / b.initial);
    if (!w.contacts.empty()) touched = true;
    else if (touched) break;
  }
  EXPECT_TRUE(touched);
  if (dissipated) *dissipated = energy_budget(w).contact_damping;
  return worst;
}

}  // namespace

TEST(EnergyBudget, ElasticHeadOnImpactClosesToTheContactsEdges) {
  World w = head_on(0.0, 0.05);
  const double k0 = 0.5 * w.particles.mass[1] * 1e-4;
  const double worst = collide_through(w);
  const EnergyBudget b = energy_budget(w);
  ASSERT_TRUE(b.valid);
  EXPECT_NEAR(b.initial, k0, 1e-12 * k0);
  // Linear spring, 1D: leapfrog's K~ + V is conserved exactly, except at the
  // step the contact closes and opens (an O(dt^2) jump of the potential): measured worst 4.8e-4
  // during the contact, 7.0e-5 after it.
  RecordProperty("worst", std::to_string(worst));
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(std::abs(b.residual()) / k0, 2e-4);
  EXPECT_EQ(b.contact_damping, 0.0);
  EXPECT_EQ(b.friction, 0.0);
}

TEST(EnergyBudget, DashpotDissipationMatchesRestitutionAndErrorFallsWithDt) {
  const double zeta = 0.2;
  // The spring-dashpot's restitution with the no-tension condition (Schwager & Poeschel 2007): the
  // force k delta + c delta' first vanishes where tan(w t) = 2 a w / (a^2 - w^2) (time in 1/w0).
  const double a = zeta, wd = std::sqrt(1.0 - zeta * zeta);
  const double t_end = (kPi + std::atan(2.0 * a * wd / (a * a - wd * wd))) / wd;
  const double e = -std::exp(-a * t_end) * (std::cos(wd * t_end) - (a / wd) * std::sin(wd * t_end));
  double err[2], dissipated[2];
  const double factors[2] = {0.08, 0.02};
  for (int k = 0; k < 2; ++k) {
    World w = head_on(zeta, factors[k]);
    err[k] = collide_through(w, &dissipated[k]);
    const EnergyBudget b = energy_budget(w);
    // After separation all energy is kinetic or dissipated: the dashpot took what the disks lost
    // (measured 7.9e-3 and 1.9e-3 of the impact energy at the two steps: O(dt)).
    EXPECT_NEAR(b.contact_damping, b.initial - b.kinetic, 0.2 * factors[k] * b.initial);
    // Two equal disks, one at rest: the relative speed drops by e, so a fraction 1 - (1 + e^2) / 2 of
    // the energy goes (measured 8.4e-3 and 2.9e-3 off it: O(dt)).
    EXPECT_NEAR(b.contact_damping / b.initial, 1.0 - 0.5 * (1.0 + e * e), 0.3 * factors[k]);
  }
  // O(dt): a 4x smaller step gives a clearly smaller error (ratio ~ 1/4).
  EXPECT_LT(err[1], 0.5 * err[0]);
  RecordProperty("errors", std::to_string(err[0]) + " " + std::to_string(err[1]));
  EXPECT_LT(err[0], 0.05);  // at safety 0.08: measured 2.1e-2 of the impact energy
}

TEST(EnergyBudget, SlidingDiskDissipatesMuFnTimesSlip) {
  // Disk 1 pressed with force F onto disk 0 (held fixed), spinning held at 0,
  // slides along the contact plane at v0 until friction stops it.
  World w;
  w.params.damping = DampingStyle::None;
  w.params.law.mu = 0.4;
  w.params.time_step_factor = 0.02;
  w.cell.periodic = false;
  const int disk = add_shape(w, ShapeSpec{});
  const double force = 1e-3, overlap = force / w.params.law.kn;
  add_particle(w, disk, 1.0, {0.0, 0.0}, 0.0);
  add_particle(w, disk, 1.0, {1.0 - overlap, 0.0}, 0.0);
  Particles& p = w.particles;
  p.dof[0] = kPrescribedX | kPrescribedY | kPrescribedRotation;
  p.dof[1] = kPrescribedRotation;
  p.fx_ext[1] = -force;
  const double v0 = 2e-3;
  p.vy[1] = v0;
  update_time_step(w);
  const double y0 = p.y[1];
  // Sliding lasts v0 / (mu F / m) ~ 4 time units; then the stuck tangential
  // spring rings (undamped, elastic).
  for (int k = 0; k < 3000; ++k) step(w);
  const EnergyBudget b = energy_budget(w);
  const double k0 = 0.5 * p.mass[1] * v0 * v0;
  // Sliding at constant normal force: D = mu F * slip. The slip is the
  // distance minus the spring's stretch (|s| / kt at most mu F / kt).
  // (measured 5.7e-8 apart, against the bound 1.6e-7.)
  const double distance = std::abs(p.y[1] - y0);
  EXPECT_NEAR(b.friction, w.params.law.mu * force * distance, w.params.law.mu * force * (w.params.law.mu * force) + 1e-3 * k0);
  EXPECT_LT(std::abs(b.residual()), 1e-7 * k0);  // measured 1.0e-8 k0
  EXPECT_GT(b.friction, 0.9 * k0);
  RecordProperty("residual_over_k0", std::to_string(b.residual() / k0));
}

namespace {
World small_packing(std::uint64_t seed, double time_step_factor) {
  PackingParams pp;
  pp.count = 40;
  pp.seed = seed;
  pp.relax.force_ratio = 1e-3;
  WorldParams wp;
  wp.time_step_factor = time_step_factor;
  return make_isotropic_packing(pp, wp);
}
}  // namespace

TEST(EnergyBudget, CompressedPeriodicAssemblyBalancesStressPower) {
  double err[2];
  const double factors[2] = {0.2, 0.05};
  for (int k = 0; k < 2; ++k) {
    World w = small_packing(3, factors[k]);
    reset_energy_budget(w);
    CellControl control;
    control.x = strain_rate_axis(2e-4);    // extend x
    control.y = strain_rate_axis(-4e-4);   // compress y
    // Independent check of the cell term: -A sigma:D dt, sigma from stress.hpp.
    const std::uint64_t steps = static_cast<std::uint64_t>(std::llround(40.0 / w.dt));  // same physical time
    double stress_power = 0.0;
    for (std::uint64_t s = 0; s < steps; ++s) {
      advance(w, 1, &control);
      const Mat2 sigma = cell_stress(w);
      if (s > 0) stress_power += w.cell.area() * (sigma(0, 0) * w.cell.strain_rate_x() + sigma(1, 1) * w.cell.strain_rate_y()) * w.dt;
    }
    const EnergyBudget b = energy_budget(w);
    ASSERT_TRUE(b.valid);
    ASSERT_GT(b.boundary_work, 0.0);  // net compression stores energy
    EXPECT_NEAR(b.boundary_work, stress_power, 5e-3 * std::abs(stress_power));  // measured 2.1e-3, 5.4e-4
    EXPECT_GT(b.body_damping, 0.0);
    err[k] = std::abs(b.residual()) / b.boundary_work;
  }
  RecordProperty("errors", std::to_string(err[0]) + " " + std::to_string(err[1]));
  EXPECT_LT(err[0], 1e-4);  // of the boundary work at safety 0.2 (measured 1.6e-5)
  EXPECT_LT(err[1], 0.5 * err[0]);  // O(dt): 4x smaller step, ~4x smaller error
}

TEST(EnergyBudget, FlexibleBendingProbeBalancesMembraneAndSideWork) {
  World w = small_packing(5, 0.1);
  FlexibleBoundary fb = convert_to_flexible(w, 1e-3);
  RelaxCriterion c;
  c.force_ratio = c.moment_ratio = 1e-4;
  relax_flexible(w, fb, c);
  reset_energy_budget(w);
  fb.psi_rate = 1e-6;  // bending, Eqs. (1)-(2)
  fb.eps_rate = -5e-6; // and compression
  for (int s = 0; s < 20000; ++s) step_flexible(w, fb);
  const EnergyBudget b = energy_budget(w);
  ASSERT_TRUE(b.valid);
  const double moved = std::abs(b.boundary_work);
  ASSERT_GT(moved, 0.0);
  RecordProperty("relative_error", std::to_string(b.residual() / moved));
  RecordProperty("boundary_work", std::to_string(b.boundary_work));
  EXPECT_LT(std::abs(b.residual()), 1e-6 * moved);  // of the boundary work (measured 1.0e-7)
}

TEST(EnergyBudget, SwitchedOffLeavesTheTrajectoryUnchanged) {
  World a = small_packing(7, 0.1), b = a;
  b.energy.enabled = false;
  for (int s = 0; s < 500; ++s) {
    step(a);
    step(b);
  }
  for (std::size_t i = 0; i < a.particles.count(); ++i) {
    EXPECT_EQ(a.particles.x[i], b.particles.x[i]);
    EXPECT_EQ(a.particles.w[i], b.particles.w[i]);
  }
  EXPECT_FALSE(energy_budget(b).valid);
  EXPECT_TRUE(energy_budget(a).valid);
}

// A minimiser (fire.hpp) changes dt between steps: the backward halves of the work trapezoids
// must then be taken over the last step's dt. The compressed assembly above with dt growing 3x
// geometrically over the run, as FIRE's does, still closes its budget.
TEST(EnergyBudget, ClosesWhenTheTimeStepGrowsBetweenSteps) {
  World w = small_packing(3, 0.1);
  reset_energy_budget(w);
  CellControl control;
  control.x = strain_rate_axis(2e-4);
  control.y = strain_rate_axis(-4e-4);
  const double dt0 = w.dt;
  const int steps = 500;  // about 50 time units, as above
  const double growth = std::pow(3.0, 1.0 / steps);
  for (int s = 0; s < steps; ++s) {
    advance(w, 1, &control);
    w.dt *= growth;
  }
  EXPECT_NEAR(w.dt, 3.0 * dt0, 1e-9 * dt0);
  const EnergyBudget b = energy_budget(w);
  ASSERT_GT(b.boundary_work, 0.0);
  const double err = std::abs(b.residual()) / b.boundary_work;
  RecordProperty("error", std::to_string(err));
  // Measured 3.3e-4 (the rest is the kick's half in K~ at a changed dt, which fire_stage counts
  // and this hand-made change does not); 7.3e-4 with the backward halves over the current dt.
  EXPECT_LT(err, 4.5e-4);
}
