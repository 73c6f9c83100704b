// Quasi-static probes by the tangent stiffness of the contact network (engine/stiffness.hpp):
// on a hexagonal lattice the moduli are the lattice's Young's modulus (physics.md, "lattice
// checks"), the solution is in equilibrium (every free particle's force increment vanishes), and
// on a random packing they agree with the relaxed dynamic probes; the active set matters.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "engine/biaxial_loading.hpp"
#include "engine/packing.hpp"
#include "engine/probe.hpp"
#include "engine/probe_checks.hpp"
#include "engine/stiffness.hpp"
#include "engine/stress.hpp"

using namespace granbend;

namespace {

RelaxCriterion tight() {
  RelaxCriterion c;
  c.force_ratio = c.moment_ratio = 1e-6;
  return c;
}

// A hexagonal lattice converted to flexible boundaries and relaxed with its sides held.
struct LatticeState {
  World world;
  PreparedState prepared;
};
LatticeState lattice_state(double kt_over_kn, double overlap, double kn = 1.0) {
  WorldParams params;
  params.law.kn = kn;
  params.law.kt = kt_over_kn * kn;
  params.law.mu = 100.0;  // no sliding
  World w = make_hex_lattice(20, 18, 1.0, overlap, params);
  step(w);
  const double p0 = pressure(cell_stress(w));
  ProbeParams prm;
  prm.style = ProbeStyle::Relaxed;
  PreparedState s = prepare_probe_state(w, p0, prm, tight());
  return {std::move(w), std::move(s)};
}

// 2D Young's modulus of the hexagonal lattice of equal disks, nearest-neighbour springs kn, kt,
// over kn (physics.md): E / kn = 2 sqrt3 (kn + kt) / (3 kn + kt).
double lattice_modulus(double kt_over_kn) { return 2.0 * std::sqrt(3.0) * (1.0 + kt_over_kn) / (3.0 + kt_over_kn); }

}  // namespace

// 2D hexagonal lattice's Poisson ratio under uniaxial stress: nu = (kn - kt) / (3 kn + kt).
double lattice_poisson(double kt_over_kn) { return (1.0 - kt_over_kn) / (3.0 + kt_over_kn); }

TEST(Stiffness, LatticeCompressionIsTheAffineUniaxialField) {
  // The homogeneous field u_1 = eps x_1, u_2 = -nu eps x_2 (+ a rigid vertical translation, which
  // the free sides and the membrane leave open), theta = 0 is the exact increment of a uniform
  // lattice with its sides prescribed by Eq. (1) and the membrane's force constant.
  for (double ratio : {1.0, 0.5}) {
    LatticeState s = lattice_state(ratio, 1e-4);
    const FlexibleBoundary& b = s.prepared.boundary;
    const double eps = 1e-6, nu = lattice_poisson(ratio);
    const StiffnessSolution sol = solve_stiffness_increment(s.world, b, eps, 0.0);
    EXPECT_TRUE(sol.converged);
    EXPECT_LT(sol.residual, 1e-12);  // measured 1e-15
    const Particles& p = s.world.particles;
    // The vertical translation: the mean of u_2 + nu eps x_2 over the particles.
    double shift = 0.0;
    for (std::size_t k = 0; k < p.count(); ++k) shift += sol.uy[k] + nu * eps * (p.y[k] - b.origin.y());
    shift /= static_cast<double>(p.count());
    double worst = 0.0;
    for (std::size_t k = 0; k < p.count(); ++k) {
      const double x1 = p.x[k] - b.origin.x(), x2 = p.y[k] - b.origin.y();
      worst = std::max({worst, std::abs(sol.ux[k] - eps * x1), std::abs(sol.uy[k] - shift + nu * eps * x2),
                        std::abs(sol.rotation[k])});
    }
    // Measured 8e-11 (kt/kn = 1) and 1.1e-10 (0.5) against displacements up to 1e-5: the
    // regularisation's and the factorisation's round-off.
    EXPECT_LT(worst, 1e-9) << "kt/kn " << ratio;
  }
}

TEST(Stiffness, LatticeModuliAreTheLatticeYoungsModulus) {
  // K_eps (compression and extension alike: no contact slides) and K_psi of the encompassing RVE
  // against E / kn = 2 sqrt3 (kn + kt) / (3 kn + kt); K_theta = 0 (no contact moments, a lattice
  // without rotation gradient response). The remaining difference is the RVE's: its boundary
  // forces over the area of its polygon for a 17 x 15 particle patch; it does not depend on the
  // solver (measured at overlaps 1e-3, 1e-4, 1e-5: K_eps +0.09 % at the smallest, K_psi +0.25 %,
  // both converging linearly in the overlap, i.e. in the pressure).
  const int enc = static_cast<int>(RveBoundary::Encompassing);
  for (double ratio : {1.0, 0.5}) {
    for (double kn : {1.0, 3.0}) {
      LatticeState s = lattice_state(ratio, 1e-5, kn);
      ProbeParams prm;
      const ProbeResult c = run_stiffness_probe(s.world, s.prepared.boundary, s.prepared.rve, ProbeKind::Compression, prm);
      const ProbeResult e = run_stiffness_probe(s.world, s.prepared.boundary, s.prepared.rve, ProbeKind::Extension, prm);
      const ProbeResult b = run_stiffness_probe(s.world, s.prepared.boundary, s.prepared.rve, ProbeKind::Bending, prm);
      const double theory = lattice_modulus(ratio);
      EXPECT_NEAR(c.k_eps[enc].imposed, theory, 2e-3 * theory) << "kt/kn " << ratio << " kn " << kn;
      // Second order in the applied 1e-8 of strain (probe.cpp, kLinear): measured 3.5e-8.
      EXPECT_NEAR(e.k_eps[enc].imposed, c.k_eps[enc].imposed, 2e-7);
      EXPECT_NEAR(c.k_eps[enc].measured, c.k_eps[enc].imposed, 1e-6);  // the RVE strains as imposed
      EXPECT_NEAR(b.k_psi[enc].imposed, theory, 4e-3 * theory) << "kt/kn " << ratio << " kn " << kn;
      EXPECT_LT(std::abs(b.k_theta[enc].imposed), 1e-9);
      EXPECT_TRUE(std::isfinite(b.k_psi[enc].measured));
    }
  }
}

namespace {

// A 256-circle state with flexible boundaries, relaxed with its sides held: at rest (0 %) or
// from the initial biaxial loading at `strain` (a fast 5e-5 loading: many contacts at the limit).
struct RandomState {
  World world;
  PreparedState prepared;
};
RandomState random_state(std::uint64_t seed, double strain) {
  PackingParams pp;
  pp.count = 256;
  pp.seed = seed;
  pp.relax.force_ratio = 1e-3;
  World w = make_isotropic_packing(pp, WorldParams{});
  if (strain > 0.0) {
    BiaxialLoadingParams bp;
    bp.strain_rate = 5e-5;
    bp.save_strains = {strain};
    World state;
    run_biaxial_loading(w, bp, [&](double, const World& s) { state = s; });
    w = state;
  }
  ProbeParams prm;
  prm.style = ProbeStyle::Relaxed;
  PreparedState s = prepare_probe_state(w, 1e-3, prm, tight());
  return {std::move(w), std::move(s)};
}

// The relative displacement at each contact from the solution (u_j + theta_j e3 x r_j - u_i -
// theta_i e3 x r_i), written out again here as the check's own kinematics.
Vec2 contact_delta(const World& w, const Contact& c, const StiffnessSolution& s) {
  const Vec2 xi(w.particles.x[c.i], w.particles.y[c.i]);
  const Vec2 ri = c.point - xi, rj = c.point - (xi + c.branch);
  const Vec2 ui = Vec2(s.ux[c.i], s.uy[c.i]) + cross(s.rotation[c.i], ri);
  const Vec2 uj = Vec2(s.ux[c.j], s.uy[c.j]) + cross(s.rotation[c.j], rj);
  return uj - ui;
}

}  // namespace

TEST(Stiffness, FreeParticlesAreInEquilibriumAndContactsFollowTheirLaw) {
  // Every free degree of freedom's force increment, summed from the contacts' d f_n, d f_t, is
  // zero; each contact's increment is its spring law for the solved displacements.
  RandomState s = random_state(1, 0.01);
  const World& w = s.world;
  const ContactLaw& law = w.params.law;
  for (const auto& [d_eps, d_psi] : {std::pair{-1e-6, 0.0}, std::pair{1e-6, 0.0}, std::pair{0.0, 1e-7}}) {
    const StiffnessSolution sol = solve_stiffness_increment(w, s.prepared.boundary, d_eps, d_psi);
    ASSERT_TRUE(sol.converged);
    std::vector<Vec2> force(w.particles.count(), Vec2::Zero());
    std::vector<double> moment(w.particles.count(), 0.0);
    double scale = 0.0, law_error = 0.0;
    for (std::size_t k = 0; k < w.contacts.size(); ++k) {
      const Contact& c = w.contacts[k];
      const Vec2 n = c.normal, t = perp(n);
      const Vec2 df = sol.dfn[k] * n + sol.dft[k] * t;  // on j
      const Vec2 xi(w.particles.x[c.i], w.particles.y[c.i]);
      force[c.j] += df;
      force[c.i] -= df;
      moment[c.j] += cross(c.point - (xi + c.branch), df);
      moment[c.i] -= cross(c.point - xi, df);
      scale = std::max(scale, df.norm());
      const Vec2 delta = contact_delta(w, c, sol);
      const double dfn = -law.kn * delta.dot(n);  // d f_n = -kn delta_n
      const double dft = sol.sliding[k] ? law.mu * (c.ft >= 0.0 ? 1.0 : -1.0) * dfn : -law.kt * delta.dot(t);
      law_error = std::max({law_error, std::abs(sol.dfn[k] - dfn), std::abs(sol.dft[k] - dft)});
    }
    double worst = 0.0;
    for (std::size_t k = 0; k < w.particles.count(); ++k) {
      const std::uint8_t dof = w.particles.dof[k];
      if (!(dof & kPrescribedX)) worst = std::max(worst, std::abs(force[k].x()));
      worst = std::max(worst, std::abs(force[k].y()));
      if (!(dof & kPrescribedRotation)) worst = std::max(worst, std::abs(moment[k]));
    }
    // Measured 2e-9 to 3.5e-9 of the largest contact force increment (1e-6): the regularisation's
    // kRegularization kn times displacements up to 1e-5.
    EXPECT_LT(worst, 3e-8 * scale);
    EXPECT_LT(law_error, 1e-12 * scale);
  }
}

TEST(Stiffness, ActiveSetIsConsistent) {
  // At a loaded state many contacts are at the Coulomb limit. In the solution, a contact at the
  // limit slides exactly when its trial (sticking) increment would push the tangential force past
  // the cap's own increment, s d f_t,trial > mu d f_n, for loading and unloading alike; so
  // unloading is stiffer than loading. Measured at this state: 15 contacts at the limit; 6 slide in
  // compression, 11 in extension, after 3 solves each.
  RandomState s = random_state(1, 0.01);
  const World& w = s.world;
  const ContactLaw& law = w.params.law;
  std::size_t slide[2] = {0, 0};
  int solves[2] = {0, 0};
  for (int load = 0; load < 2; ++load) {
    const auto t0 = std::chrono::steady_clock::now();
    const StiffnessSolution sol = solve_stiffness_increment(w, s.prepared.boundary, load ? -1e-6 : 1e-6, 0.0);
    std::printf("stiffness solve: %zu free dofs, %d solves, %.1f ms\n", sol.free_dofs, sol.iterations,
                1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    ASSERT_TRUE(sol.converged);
    solves[load] = sol.iterations;
    slide[load] = sol.sliding_contacts;
    std::size_t limit = 0;
    for (std::size_t k = 0; k < w.contacts.size(); ++k) {
      const Contact& c = w.contacts[k];
      if (!(c.fn > 0.0 && std::abs(c.ft) >= law.mu * c.fn * (1.0 - 1e-9))) {
        EXPECT_FALSE(sol.sliding[k]);  // below the limit: sticks
        continue;
      }
      ++limit;
      const Vec2 delta = contact_delta(w, c, sol);
      const double sgn = c.ft >= 0.0 ? 1.0 : -1.0;
      const double trial = -law.kt * delta.dot(perp(c.normal)), dfn = -law.kn * delta.dot(c.normal);
      EXPECT_EQ(static_cast<bool>(sol.sliding[k]), sgn * trial > law.mu * dfn) << "contact " << k << " load " << load;
    }
    EXPECT_GT(limit, 5u);
  }
  EXPECT_GT(solves[0] + solves[1], 2);  // the first guess (every contact at the limit slides) was wrong
  EXPECT_NE(slide[0], slide[1]);
  ProbeParams prm;
  const int tc = static_cast<int>(RveBoundary::ThroughCenters);
  const double k_load = run_stiffness_probe(w, s.prepared.boundary, s.prepared.rve, ProbeKind::Compression, prm).k_eps[tc].imposed;
  const double k_unload = run_stiffness_probe(w, s.prepared.boundary, s.prepared.rve, ProbeKind::Extension, prm).k_eps[tc].imposed;
  EXPECT_GT(k_unload, k_load * 1.02);  // measured 0.418 against 0.383
}

TEST(Stiffness, RelaxedProbesConvergeToTheTangent) {
  // A random 256-circle packing at 0 % (no contact at the limit): the relaxed dynamic probes
  // approach the stiffness probes as their increment shrinks (secant to tangent). Measured,
  // seed 2, compression / extension / bending, stiffness 0.8270 / 0.8270 / 0.7031: dynamic at
  // 1e-4 (force ratio 1e-5) 0.786 / 0.799 / 0.659, at 1e-6 (1e-7) 0.816 / 0.817 / 0.690, within
  // 1.2-1.9 % (the missing geometric terms are O(p / k) = 1e-3, the rest is the relaxation's).
  RandomState s = random_state(2, 0.0);
  const int tc = static_cast<int>(RveBoundary::ThroughCenters);
  ProbeParams prm;
  prm.style = ProbeStyle::Relaxed;
  prm.strain_increment = 1e-6;
  prm.relax.force_ratio = prm.relax.moment_ratio = 1e-7;
  for (ProbeKind kind : {ProbeKind::Compression, ProbeKind::Extension, ProbeKind::Bending}) {
    const ProbeResult st = run_stiffness_probe(s.world, s.prepared.boundary, s.prepared.rve, kind, prm);
    World v = s.world;
    FlexibleBoundary b = s.prepared.boundary;
    const ProbeResult dy = run_probe(v, b, s.prepared.rve, kind, prm);
    const bool bend = kind == ProbeKind::Bending;
    const double ks = bend ? st.k_psi[tc].imposed : st.k_eps[tc].imposed;
    const double kd = bend ? dy.k_psi[tc].imposed : dy.k_eps[tc].imposed;
    EXPECT_NEAR(kd, ks, 0.03 * ks) << to_string(kind);
    EXPECT_LT(kd, ks) << to_string(kind);  // a secant of a softening response
  }
}

TEST(Stiffness, ACyclingActiveSetIsFlagged) {
  ProbeResult r;
  r.kind = ProbeKind::Compression;
  r.style = ProbeStyle::Stiffness;
  r.strain_ratio = 1.0;
  r.voigt_modulus = 2.0;
  r.k_eps[0].imposed = 0.5;
  EXPECT_TRUE(probe_flags(r, nullptr, ProbeLimits{}).empty());
  r.active_set_converged = false;
  const std::vector<std::string> f = probe_flags(r, nullptr, ProbeLimits{});
  EXPECT_EQ(f, std::vector<std::string>{"active_set"});
}
