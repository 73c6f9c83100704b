// The isotropic packing: its density set by the compaction's friction.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "engine/energy_budget.hpp"
#include "engine/equilibrium.hpp"
#include "engine/fire.hpp"
#include "engine/packing.hpp"
#include "engine/random.hpp"
#include "engine/stress.hpp"

using namespace granbend;

namespace {
PackingReport pack(double compaction_friction, ShapeKind kind,
                   PackingRelaxation relaxation = PackingRelaxation::Damped, World* out = nullptr) {
  PackingParams pp;
  pp.count = 200;
  pp.seed = 5;
  pp.shape.kind = kind;
  pp.compaction_friction = compaction_friction;
  pp.relaxation = relaxation;
  pp.relax.force_ratio = 1e-3;
  PackingReport report;
  World w = make_isotropic_packing(pp, WorldParams{}, &report);
  EXPECT_TRUE(report.converged);
  EXPECT_EQ(w.params.law.mu, WorldParams{}.law.mu);  // the final state has the contacts' friction
  EXPECT_EQ(w.params.damping, WorldParams{}.damping);  // FIRE hands the world's damping back
  EXPECT_FALSE(w.fire.active);
  if (out) *out = std::move(w);
  return report;
}

// Twelve overlapping disks of mixed sizes in a periodic cell, with their contact forces.
World squeezed_disks() {
  World w;
  w.cell.periodic = true;
  w.cell.lx = 4.4;
  w.cell.ly = 3.45;
  const int disk = add_shape(w, ShapeSpec{});
  Random rng(7);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      add_particle(w, disk, rng.uniform(1.1, 1.2), {1.1 * c + 0.55 + rng.uniform(-0.02, 0.02), 1.15 * r + 0.6}, 0.0);
  update_time_step(w);
  update_pairs(w);
  update_geometry(w);
  collide(w);
  return w;
}

double kinetic(const World& w) {  // (no mean flow here: the plain kinetic energy)
  double k = 0.0;
  for (std::size_t i = 0; i < w.particles.count(); ++i) k += relative_kinetic_energy(w, i);
  return k;
}
}  // namespace

// Frictionless compaction jams at random close packing with an isostatic network (z -> 4 in 2D
// for disks, rattlers aside); friction during the compaction lets the network jam looser and with
// fewer contacts (random loose packing: Silbert, Soft Matter 6, 2918, 2010; Agnolin & Roux,
// Phys. Rev. E 76, 061302, 2007).
TEST(Packing, FrictionDuringTheCompactionJamsLooser) {
  for (ShapeKind kind : {ShapeKind::Circle, ShapeKind::Oval}) {
    const PackingReport dense = pack(0.0, kind), loose = pack(0.5, kind);
    // Measured (200 particles, seed 5): circles 0.851 / 0.799, z 3.87 / 2.73; ovals 0.893 / 0.810,
    // z 5.35 / 2.97.
    EXPECT_LT(loose.solid_fraction, dense.solid_fraction - 0.04) << static_cast<int>(kind);
    EXPECT_LT(loose.coordination, dense.coordination - 0.9) << static_cast<int>(kind);
    if (kind == ShapeKind::Circle) {
      EXPECT_GT(dense.coordination, 3.6);  // near the isostatic 2d = 4 of frictionless disks ...
      EXPECT_LT(dense.coordination, 4.1);  // ... which it cannot exceed by much
      EXPECT_GT(loose.coordination, 2.5);  // frictional jamming: z -> d + 1 = 3 (rattlers counted)
    }
  }
}

// assembly.numbering "spatial" numbers the same placements in row-major bins: the same particles at the
// same places (compared early in the free compression, before contacts can make the two runs
// differ by more than round-off), and consecutive particles near each other.
TEST(Packing, SpatialNumberingRenumbersTheSamePlacements) {
  struct Early {
    std::vector<std::array<double, 4>> particles;  // x, y, size, angle; sorted
    double mean_step = 0.0;                         // mean distance of particle k to k + 1
  };
  auto early = [](PackingNumbering numbering) {
    PackingParams pp;
    pp.count = 300;
    pp.seed = 9;
    pp.shape.kind = ShapeKind::Oval;
    pp.numbering = numbering;
    Early e;
    make_isotropic_packing(pp, WorldParams{}, nullptr, [&](const World& w) {
      if (!e.particles.empty()) return false;  // (the servo stages observe too)
      const Particles& p = w.particles;
      for (std::size_t k = 0; k < p.count(); ++k) {
        e.particles.push_back({p.x[k], p.y[k], p.size[k], p.theta[k]});
        if (k + 1 < p.count()) {
          double dx = p.x[k + 1] - p.x[k], dy = p.y[k + 1] - p.y[k];
          dx -= w.cell.lx * std::round(dx / w.cell.lx);
          dy -= w.cell.ly * std::round(dy / w.cell.ly);
          e.mean_step += std::hypot(dx, dy) / static_cast<double>(p.count() - 1);
        }
      }
      std::sort(e.particles.begin(), e.particles.end());
      return false;  // the first observation (step 500) is all this needs
    });
    return e;
  };
  const Early placed = early(PackingNumbering::Placement), binned = early(PackingNumbering::Spatial);
  ASSERT_EQ(placed.particles.size(), 300u);
  ASSERT_EQ(binned.particles.size(), 300u);
  for (std::size_t k = 0; k < 300; ++k)
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(binned.particles[k][c], placed.particles[k][c], 1e-9) << k << ' ' << c;
  // Random places: 0.38 of the side apart on average (uniform points on a torus; the side is about
  // 28 here); row-major bins one interaction range wide: a few particle sizes. Measured: 10.7 and 2.0.
  EXPECT_LT(binned.mean_step, 0.3 * placed.mean_step) << placed.mean_step << " " << binned.mean_step;
}

TEST(Packing, CompactionFrictionMustBeANumberAtLeastZero) {
  PackingParams pp;
  pp.count = 20;
  pp.compaction_friction = -0.1;
  EXPECT_THROW(make_isotropic_packing(pp, WorldParams{}), std::invalid_argument);
}

// FIRE's velocity update (Bitzek et al. 2006) in mass-weighted coordinates: downhill (P > 0) the
// velocities turn towards the accelerations, |v|_M kept or lowered, and the step grows after
// N_min such steps; uphill every free velocity stops and the step shrinks by f_dec.
TEST(Fire, TurnsDownhillVelocitiesTowardsTheForcesAndStopsUphill) {
  World w = squeezed_disks();
  const auto& p = w.particles;
  double f2 = 0.0;
  for (std::size_t i = 0; i < p.count(); ++i) f2 += p.fx[i] * p.fx[i] + p.fy[i] * p.fy[i];
  ASSERT_GT(f2, 0.0);
  Random rng(3);
  auto set_velocities = [&](double along) {  // along * F / m plus a random part
    for (std::size_t i = 0; i < p.count(); ++i) {
      w.particles.vx[i] = along * p.fx[i] * p.inv_mass[i] + rng.uniform(-1e-4, 1e-4);
      w.particles.vy[i] = along * p.fy[i] * p.inv_mass[i] + rng.uniform(-1e-4, 1e-4);
      w.particles.w[i] = rng.uniform(-1e-4, 1e-4);
    }
  };
  auto cosine_to_forces = [&] {
    double fv = 0.0, vv = 0.0, ff = 0.0;  // mass-weighted: v . (F/m) m
    for (std::size_t i = 0; i < p.count(); ++i) {
      fv += p.fx[i] * p.vx[i] + p.fy[i] * p.vy[i];
      vv += p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
      ff += (p.fx[i] * p.fx[i] + p.fy[i] * p.fy[i]) * p.inv_mass[i];
    }
    return fv / std::sqrt(vv * ff);
  };
  const FireParams fp;
  const double dt0 = w.dt;
  begin_fire(w, fp);

  set_velocities(+0.5);
  const double k0 = kinetic(w), c0 = cosine_to_forces();
  ASSERT_GT(c0, 0.0);
  for (int s = 0; s < fp.n_min + 1; ++s) fire_stage(w);
  EXPECT_LE(kinetic(w), k0 * (1.0 + 1e-12));
  EXPECT_GT(cosine_to_forces(), c0);  // turned towards the forces
  EXPECT_DOUBLE_EQ(w.dt, dt0 * fp.f_inc);  // one growth, after N_min downhill steps
  EXPECT_DOUBLE_EQ(w.fire.alpha, fp.alpha_start * fp.f_alpha);
  EXPECT_EQ(w.fire.restarts, 0u);

  set_velocities(-0.5);
  fire_stage(w);
  EXPECT_EQ(kinetic(w), 0.0);
  EXPECT_DOUBLE_EQ(w.dt, dt0 * fp.f_inc * fp.f_dec);
  EXPECT_EQ(w.fire.alpha, fp.alpha_start);
  EXPECT_EQ(w.fire.restarts, 1u);
}

// FIRE reaches the packing that local damping reaches, in a fraction of the steps: the same
// pressure (the servo's criterion), solid fraction and coordination within the spread between
// seeds (256 circles, seeds 1-3: solid fraction 0.848-0.850 either way, coordination 3.81-3.99),
// and an energy budget that still closes (what FIRE takes out counted as damping: 1.1e-3 of the
// work here, against 5e-5 with local damping; 1.8e-2 without the staggered-K~ terms of fire.cpp).
TEST(Fire, PacksLikeLocalDampingInFewerSteps) {
  World damped_world, fire_world;
  const PackingReport damped = pack(0.0, ShapeKind::Circle, PackingRelaxation::Damped, &damped_world);
  const PackingReport fire = pack(0.0, ShapeKind::Circle, PackingRelaxation::Fire, &fire_world);
  EXPECT_LT(fire.steps, damped.steps / 2);
  EXPECT_NEAR(fire.solid_fraction, damped.solid_fraction, 0.005);
  EXPECT_NEAR(fire.coordination, damped.coordination, 0.25);
  EXPECT_NEAR(pressure(cell_stress(fire_world)), 1e-3, 1e-6);
  EXPECT_LT(energy_budget(fire_world).relative_error(), 2e-3);
  EXPECT_EQ(fire_world.dt, damped_world.dt);  // the world's own dt back
}
