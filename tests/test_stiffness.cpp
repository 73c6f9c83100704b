// Quasi-static probes by the tangent stiffness of the contact network (engine/stiffness.hpp):
// on a hexagonal lattice the moduli are the lattice's Young's modulus (physics.md, "lattice
// checks"), the solution is in equilibrium (every free particle's force increment vanishes), and
// on a random packing they agree with the relaxed dynamic probes; the active set matters.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <Eigen/Dense>
#include <map>
#include <tuple>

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
    LatticeState s = lattice_state(ratio, 1e-6);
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
    // The geometric terms make the field non-affine by a relative O(overlap) (at overlap 1e-4,
    // 1.2e-9 against displacements up to 1e-5): at 1e-6 measured 1.0e-11 (kt/kn = 1) and 1.2e-11
    // (0.5), the geometric terms' 1e-6 and the factorisation's round-off.
    EXPECT_LT(worst, 1e-10) << "kt/kn " << ratio;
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
RandomState random_state(std::uint64_t seed, double strain, ShapeKind kind) {
  PackingParams pp;
  pp.count = 256;
  pp.shape.kind = kind;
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
RandomState random_state(std::uint64_t seed, double strain) { return random_state(seed, strain, ShapeKind::Circle); }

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

namespace {

// The engine's own generalised forces (contacts, membrane and side loads) on every degree of
// freedom after moving the world by h times the solution: positions moved, the contact law run
// once with velocities h u / dt (collide.cpp: the tangential springs change by -kt v_t dt, the
// Coulomb cap applies, the normals and contact points are the narrow phase's at the new
// positions), the membrane's loads at the new positions. An independent reference for the
// tangent: none of the stiffness code is used.
struct EngineForces {
  std::vector<double> g;
  ContactList contacts;
};
EngineForces engine_forces(World w, const FlexibleBoundary& b, const StiffnessSolution& s, double h) {
  Particles& p = w.particles;
  w.params.law.normal_damping_ratio = w.params.law.tangential_damping_ratio = 0.0;
  w.energy.enabled = false;
  for (std::size_t k = 0; k < p.count(); ++k) {
    p.x[k] += h * s.ux[k];
    p.y[k] += h * s.uy[k];
    p.theta[k] += h * s.rotation[k];
    p.vx[k] = h * s.ux[k] / w.dt;
    p.vy[k] = h * s.uy[k] / w.dt;
    p.w[k] = h * s.rotation[k] / w.dt;
  }
  update_geometry(w);
  collide(w);
  apply_flexible_boundary(w, b);
  EngineForces out;
  out.g.resize(3 * p.count());
  for (std::size_t k = 0; k < p.count(); ++k) {
    out.g[3 * k] = p.fx[k] + p.fx_ext[k];
    out.g[3 * k + 1] = p.fy[k] + p.fy_ext[k];
    out.g[3 * k + 2] = p.tz[k] + p.tz_ext[k];
  }
  out.contacts = w.contacts.list();
  return out;
}

struct EquilibriumError {
  double worst = 0.0;          // over the particles away from contact events, relative
  std::size_t excluded = 0;    // particles at a contact event
};

// Largest change of a free degree of freedom's force between the world and the world moved by
// h times the solution, over h, relative to the largest contact force increment of the solution.
// A tangent holds up to the next event: a contact that opens or closes, or starts or stops
// sliding, within the difference's step (a dense packing has some at any step: contacts at 1e-9 of
// the Coulomb limit, gaps of 1e-9 D). The particles of such contacts, as the engine's own contact
// list tells them (a contact gone or new, or its sliding other than the active set's), are left out
// and counted.
EquilibriumError equilibrium_error(const World& w, const FlexibleBoundary& b, const StiffnessSolution& s, double h) {
  const EngineForces e0 = engine_forces(w, b, s, 0.0), e1 = engine_forces(w, b, s, h);
  const std::size_t n = w.particles.count();
  std::vector<bool> touching(n, false), event(n, false);
  for (const Contact& c : w.contacts) touching[c.i] = touching[c.j] = true;
  auto key = [](const Contact& c) { return std::tuple(c.i, c.j, c.group_i, c.group_j); };
  std::map<std::tuple<std::uint32_t, std::uint32_t, std::int16_t, std::int16_t>, std::size_t> base;
  for (std::size_t k = 0; k < w.contacts.size(); ++k) base[key(w.contacts[k])] = k;
  std::vector<bool> seen(w.contacts.size(), false);
  for (const Contact& c : e1.contacts) {
    const auto it = base.find(key(c));
    if (it == base.end() || c.sliding != static_cast<bool>(s.sliding[it->second])) event[c.i] = event[c.j] = true;
    if (it != base.end()) seen[it->second] = true;
  }
  for (std::size_t k = 0; k < w.contacts.size(); ++k)
    if (!seen[k]) event[w.contacts[k].i] = event[w.contacts[k].j] = true;
  EquilibriumError out;
  for (std::size_t k = 0; k < n; ++k) {
    if (!touching[k]) continue;
    if (event[k]) {
      ++out.excluded;
      continue;
    }
    const std::uint8_t dof = w.particles.dof[k];
    for (int a = 0; a < 3; ++a)
      if (!(dof & (1u << a))) out.worst = std::max(out.worst, std::abs(e1.g[3 * k + a] - e0.g[3 * k + a]) / h);
  }
  double scale = 0.0;
  for (std::size_t c = 0; c < s.dfn.size(); ++c) scale = std::max({scale, std::abs(s.dfn[c]), std::abs(s.dft[c])});
  out.worst /= scale;
  return out;
}

// A 256-particle state of each shape at 1 % of the initial loading (many contacts at the limit).
RandomState random_state(std::uint64_t seed, double strain, ShapeKind kind);

}  // namespace

TEST(Stiffness, IncrementIsAnEquilibriumOfTheEnginesOwnForces) {
  // Moving the world by h times the solved increment leaves every free degree of freedom's force
  // unchanged to first order in h, the contact law and the membrane evaluated by the engine itself.
  // The tangent's terms all show here: without the geometric terms the error is O(f / (k rho)), the
  // relative 1e-3 of the presets' pressure; without the membrane's load stiffness, the strip loads'
  // p d(width) on the top and bottom particles; with a wrong active set, a sliding contact's spring.
  for (ShapeKind kind : {ShapeKind::Circle, ShapeKind::Oval, ShapeKind::Nobby}) {
    RandomState s = random_state(1, 0.01, kind);
    // The reference is the undamped law: the contacts' forces and springs made its own (the last
    // step's dashpots put a relaxed contact's f_n up to a relative 1e-6 off kn overlap, so that one
    // capped at mu f_n with them is not at the undamped limit, and the forward difference's
    // 1e-8 D of motion would see it stick).
    s.world.params.law.normal_damping_ratio = s.world.params.law.tangential_damping_ratio = 0.0;
    update_geometry(s.world);
    const double dt = s.world.dt;
    s.world.dt = 0.0;
    collide(s.world);
    s.world.dt = dt;
    const World& w = s.world;
    const FlexibleBoundary& b = s.prepared.boundary;
    for (const auto& [d_eps, d_psi] : {std::pair{-1e-6, 0.0}, std::pair{1e-6, 0.0}, std::pair{0.0, 1e-7}}) {
      SCOPED_TRACE(std::string(to_string(kind)) + " d_eps " + std::to_string(d_eps) + " d_psi " + std::to_string(d_psi));
      const StiffnessSolution sol = solve_stiffness_increment(w, b, d_eps, d_psi);
      ASSERT_TRUE(sol.converged);
      StiffnessParams material;
      material.geometric_terms = false;
      StiffnessParams dead_membrane;
      dead_membrane.membrane_load_stiffness = false;
      // The step moves particles by up to 1e-9 D: below it the positions' round-off (1e-15 at
      // 10 D from the origin) shows, above it more contact events.
      constexpr double h = 1e-4;
      const EquilibriumError full = equilibrium_error(w, b, sol, h);
      const EquilibriumError no_geometric = equilibrium_error(w, b, solve_stiffness_increment(w, b, d_eps, d_psi, material), h);
      const EquilibriumError no_membrane = equilibrium_error(w, b, solve_stiffness_increment(w, b, d_eps, d_psi, dead_membrane), h);
      std::printf("%s (%g, %g): equilibrium error %.2e (%zu particles at events), without geometric terms %.2e, "
                  "without membrane load %.2e\n",
                  std::string(to_string(kind)).c_str(), d_eps, d_psi, full.worst, full.excluded, no_geometric.worst,
                  no_membrane.worst);
      EXPECT_LT(full.worst, 2.5e-4);  // measured 1.0e-5 to 4.9e-5; without the membrane's load stiffness 9.6e-4 and more
      EXPECT_LT(full.excluded, w.particles.count() / 20);
    }
  }
}

TEST(Stiffness, ContactIncrementsFollowTheirLaw) {
  // Each contact's d f_n, d f_t is its spring law for the solved displacements (kinematics
  // written out again here), or the Coulomb cap's increment when it slides.
  RandomState s = random_state(1, 0.01);
  const World& w = s.world;
  const ContactLaw& law = w.params.law;
  for (const auto& [d_eps, d_psi] : {std::pair{-1e-6, 0.0}, std::pair{1e-6, 0.0}, std::pair{0.0, 1e-7}}) {
    const StiffnessSolution sol = solve_stiffness_increment(w, s.prepared.boundary, d_eps, d_psi);
    ASSERT_TRUE(sol.converged);
    double scale = 0.0, law_error = 0.0;
    for (std::size_t k = 0; k < w.contacts.size(); ++k) {
      const Contact& c = w.contacts[k];
      const Vec2 n = c.normal, t = perp(n);
      const Vec2 delta = contact_delta(w, c, sol);
      const double dfn = -law.kn * delta.dot(n);  // d f_n = -kn delta_n
      const double dft = sol.sliding[k] ? law.mu * (c.ft >= 0.0 ? 1.0 : -1.0) * dfn : -law.kt * delta.dot(t);
      scale = std::max({scale, std::abs(dfn), std::abs(dft)});
      law_error = std::max({law_error, std::abs(sol.dfn[k] - dfn), std::abs(sol.dft[k] - dft)});
    }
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
      if (!(c.fn > 0.0 && (c.sliding || std::abs(c.ft) >= law.mu * c.fn * (1.0 - 1e-9)))) {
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
  std::printf("stiffness K_eps load %.4f unload %.4f\n", k_load, k_unload);
  EXPECT_GT(k_unload, k_load * 1.02);  // measured 0.384 against 0.342 (0.418 and 0.383 without the geometric terms)
}

TEST(Stiffness, LowRankUpdatesEqualFactorisingEverySet) {
  // One system shared by the three kinds (its factors and columns reused), against every active
  // set factorised anew: the same sets and increments, for the updates as they run, with a new
  // factorised set wherever one column is missing, and with every result re-solved from its own
  // factors. Measured at this state (15 contacts at the limit): the sets identical, the
  // increments as below.
  RandomState s = random_state(1, 0.01);
  const FlexibleBoundary& b = s.prepared.boundary;
  StiffnessParams direct;
  direct.low_rank_updates = false;
  StiffnessParams eager;
  eager.columns_per_factorisation = 0;
  StiffnessParams resolved;
  resolved.update_residual_limit = 0.0;
  const double h = rve_half_height(s.world, s.prepared.rve);
  const std::array<std::pair<double, double>, 3> increments{{{1e-6, 0.0}, {-1e-6, 0.0}, {0.0, 1e-6 / h}}};
  for (const StiffnessParams& params : {StiffnessParams{}, eager, resolved}) {
    StiffnessSystem system(s.world, b, params);
    int factorisations = 0;
    for (const auto& [d_eps, d_psi] : increments) {
      const StiffnessSolution ref = solve_stiffness_increment(s.world, b, d_eps, d_psi, direct);
      const StiffnessSolution sol = system.solve(d_eps, d_psi);
      ASSERT_TRUE(ref.converged && sol.converged);
      EXPECT_EQ(sol.sliding, ref.sliding) << "d_eps " << d_eps << " d_psi " << d_psi;
      EXPECT_EQ(sol.iterations, ref.iterations);
      EXPECT_EQ(sol.refactorised, params.update_residual_limit == 0.0);
      double largest = 0.0, worst = 0.0;
      for (std::size_t k = 0; k < sol.ux.size(); ++k) {
        largest = std::max({largest, std::abs(ref.ux[k]), std::abs(ref.uy[k])});
        worst = std::max({worst, std::abs(sol.ux[k] - ref.ux[k]), std::abs(sol.uy[k] - ref.uy[k]),
                          std::abs(sol.rotation[k] - ref.rotation[k])});
      }
      // Updates from a set whose sliding contacts leave mechanisms (closed only by the 1e-10 kn
      // shift) lose digits: measured 1.5e-11..6.1e-10 of the largest increment (residual up to
      // 1.8e-10, the direct solves' 1.4e-15); from the exact set's own factors 2.9e-14.
      const bool exact = params.columns_per_factorisation == 0 || params.update_residual_limit == 0.0;
      EXPECT_LT(worst, (exact ? 1e-12 : 1e-8) * largest) << "d_eps " << d_eps << " d_psi " << d_psi;
      EXPECT_LE(sol.residual, exact ? 1e-13 : params.update_residual_limit);
      factorisations += sol.factorisations;
    }
    // The default shares one factorisation among the kinds; the eager one factorises the sets it
    // cannot reach from those it has.
    if (params.columns_per_factorisation == 0) EXPECT_GT(factorisations, 1);
    if (params.update_residual_limit > 0.0 && params.columns_per_factorisation > 0) EXPECT_EQ(factorisations, 1);
  }
}

TEST(Stiffness, RelaxedProbesConvergeToTheTangent) {
  // A random 256-circle packing at 0 % (no contact at the limit): the relaxed dynamic probes
  // approach the stiffness probes as their increment shrinks (secant to tangent). Measured,
  // seed 2, compression / extension / bending, stiffness 0.8245 / 0.8245 / 0.6980 (0.8270 / 0.8270 /
  // 0.7031 without the geometric terms): dynamic at 1e-4 (force ratio 1e-5) 0.786 / 0.799 / 0.659,
  // at 1e-6 (1e-7) 0.8162 / 0.8172 / 0.6899, within 0.9-1.2 %; at 1e-7 (1e-9, bench/stiffness)
  // the dynamic probes meet the tangent where no contact slips within the ramp.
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
    std::printf("%s: stiffness %.4f, relaxed dynamic at 1e-6 %.4f\n", std::string(to_string(kind)).c_str(), ks, kd);
    EXPECT_NEAR(kd, ks, 0.02 * ks) << to_string(kind);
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

namespace {

// Generalised forces (fx, fy, tz of i, then of j) of a two-body world moved by h dq with velocities
// h dq / dt: one run of the engine's contact law (collide.cpp), no damping.
std::array<double, 6> pair_forces(World w, const std::array<double, 6>& dq, double h) {
  Particles& p = w.particles;
  w.params.law.normal_damping_ratio = w.params.law.tangential_damping_ratio = 0.0;
  w.energy.enabled = false;
  for (int b = 0; b < 2; ++b) {
    p.x[b] += h * dq[3 * b];
    p.y[b] += h * dq[3 * b + 1];
    p.theta[b] += h * dq[3 * b + 2];
    p.vx[b] = h * dq[3 * b] / w.dt;
    p.vy[b] = h * dq[3 * b + 1] / w.dt;
    p.w[b] = h * dq[3 * b + 2] / w.dt;
  }
  update_geometry(w);
  collide(w);
  return {p.fx[0], p.fy[0], p.tz[0], p.fx[1], p.fy[1], p.tz[1]};
}

}  // namespace

TEST(Stiffness, ContactTangentIsTheDerivativeOfTheContactLaw) {
  // K_c = -dG/dq of one contact against a forward difference of the engine's own contact law, for
  // a disk on a disk, an oval's arcs and a nobby's satellites, sticking (a tangential spring at 40 %
  // of the Coulomb limit) and sliding (at the limit). The overlaps are deep (1-2 % of the size) so
  // that the geometric terms (O(f / (k rho)) = the overlap over the radius) stand far above the
  // difference's error.
  ShapeSpec disk, oval, nobby;
  oval.kind = ShapeKind::Oval;
  nobby.kind = ShapeKind::Nobby;
  struct Case {
    const char* name;
    ShapeSpec a, b;
    double angle_a, angle_b;
    Vec2 direction;
  };
  const Case cases[] = {{"disk-disk", disk, disk, 0.3, -1.0, Vec2(0.8, 0.6)},
                        {"oval-disk", oval, disk, 0.7, 0.0, Vec2(0.6, -0.8)},
                        {"oval-oval", oval, oval, 1.1, -0.4, Vec2(1.0, 0.2)},
                        {"nobby-nobby", nobby, nobby, 0.2, 0.9, Vec2(0.3, 1.0)}};
  for (const Case& k : cases) {
    for (bool sliding : {false, true}) {
      SCOPED_TRACE(std::string(k.name) + (sliding ? " sliding" : " sticking"));
      // Bring b along the direction until the two just overlap by 1.5 % of the size.
      const Vec2 u = k.direction.normalized();
      World w;
      w.cell.periodic = false;
      w.params.law.kn = 2.0;
      w.params.law.kt = 0.7;
      w.params.overlap_limit = 10.0;  // the search below passes through deep overlaps
      const int sa = find_or_add_shape(w, k.a), sb = find_or_add_shape(w, k.b);
      add_particle(w, sa, 1.0, Vec2::Zero(), k.angle_a);
      add_particle(w, sb, 0.9, 2.0 * u, k.angle_b);
      update_time_step(w);
      double lo = 0.3, hi = 2.0;  // the centre distance at which the overlap is 0.015
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        w.particles.x[1] = mid * u.x();
        w.particles.y[1] = mid * u.y();
        evaluate_contacts(w);
        double deepest = 0.0;
        for (const Contact& c : w.contacts) deepest = std::max(deepest, c.overlap);
        (deepest > 0.015 ? lo : hi) = mid;
      }
      evaluate_contacts(w);
      ASSERT_EQ(w.contacts.size(), 1u);
      // The tangential spring: 40 % of the limit, or at it (a sliding contact in the last step).
      const double mu = w.params.law.mu;
      const double spring = (sliding ? 1.0 : 0.4) * mu * w.contacts[0].fn;
      NeighborPair& pair = w.pair_list.pairs[0];
      pair.slot_count = 1;
      pair.slots[0] = ContactSlot{w.contacts[0].group_i, w.contacts[0].group_j, kNoCircleHint, kNoCircleHint, spring};
      evaluate_contacts(w);
      const Contact& c = w.contacts[0];
      ASSERT_NEAR(c.ft, spring, 1e-15);
      const PairTangent kc = contact_tangent(w, c, sliding);
      const PairTangent material = contact_tangent(w, c, sliding, false);
      const std::array<double, 6> g0 = pair_forces(w, {}, 0.0);
      double worst = 0.0, geometric = 0.0, scale = kc.cwiseAbs().maxCoeff();
      for (int b = 0; b < 6; ++b) {
        std::array<double, 6> dq{};
        dq[b] = 1.0;
        // A sliding contact differentiated along the slip it already has: its spring loads it on
        // (the trial exceeds the cap) for one sign of each column; take the side that slides.
        double h = 1e-7;
        if (sliding) {
          // The contact slides for +h if its tangential trial increment has the sign of f_t.
          const Vec2 xi(w.particles.x[0], w.particles.y[0]);
          const Vec2 ri = c.point - xi, rj = c.point - (xi + c.branch);
          const Vec2 dui(dq[0], dq[1]), duj(dq[3], dq[4]);
          const Vec2 delta = (duj + cross(dq[5], rj)) - (dui + cross(dq[2], ri));
          const double trial = -w.params.law.kt * delta.dot(perp(c.normal)), dfn = -w.params.law.kn * delta.dot(c.normal);
          if (!(trial > mu * dfn)) h = -h;  // f_t > 0: slides when the trial outgrows mu d f_n
        }
        const std::array<double, 6> g1 = pair_forces(w, dq, h);
        for (int a = 0; a < 6; ++a) {
          const double fd = -(g1[a] - g0[a]) / h;
          worst = std::max(worst, std::abs(fd - kc(a, b)));
          geometric = std::max(geometric, std::abs(kc(a, b) - material(a, b)));
        }
      }
      std::printf("%s %s: |K - FD| %.2e, geometric part %.2e, |K| %.2e\n", k.name, sliding ? "sliding" : "sticking", worst,
                  geometric, scale);
      EXPECT_LT(worst, 1e-5 * scale);
      EXPECT_GT(geometric, 100.0 * worst);  // the geometric terms are seen, not lost in the difference's error
    }
  }
}

TEST(Stiffness, StabilityModeIsTheSmallestEigenpair) {
  // The smallest eigenvalue of the symmetric stiffness and its mode against a dense eigensolver of
  // the matrix assembled here from the contacts' tangents (contact_tangent, checked against the
  // engine's law above), with the same rules written out again: every contact at the limit slides,
  // particles with fewer than two contacts pruned in turn, rotations in units of the mean size, the
  // free vertical translation pushed out of the way (+1e3 e e^T). Negative eigenvalues (the inertia
  // of the factors) come with a negative smallest one; the mode is orthogonal to the vertical
  // translation; the same state gives the same mode. Measured (256 particles, seed 1): circles at
  // 0 % -8.0e-3 and at 1 % -5.6e-2 (2 and 8 negative): disks roll on each other at no material cost
  // and the compressed contacts' geometric terms make that unstable (Kuhn & Chang 2006); ovals 1.4e-3,
  // nobbies 5.6e-3 at 1 %, none negative: their rolling changes the overlaps.
  const std::pair<ShapeKind, double> states[] = {
      {ShapeKind::Circle, 0.0}, {ShapeKind::Circle, 0.01}, {ShapeKind::Oval, 0.01}, {ShapeKind::Nobby, 0.01}};
  for (const auto& [kind, strain] : states) {
    SCOPED_TRACE(std::string(to_string(kind)) + " at " + std::to_string(strain));
    RandomState s = random_state(1, strain, kind);
    const World& w = s.world;
    const Particles& p = w.particles;
    const std::size_t n = p.count();
    const StabilityMode m = smallest_stability_mode(w, s.prepared.boundary);
    ASSERT_TRUE(m.converged);
    EXPECT_EQ(m.eigenvalue < 0.0, m.negative_eigenvalues > 0);
    const StabilityMode again = smallest_stability_mode(w, s.prepared.boundary);
    EXPECT_EQ(again.eigenvalue, m.eigenvalue);
    EXPECT_EQ(again.ux, m.ux);
    // The reference.
    std::vector<int> count(n, 0);
    std::vector<bool> keep(w.contacts.size(), true), active(n);
    for (const Contact& c : w.contacts) ++count[c.i], ++count[c.j];
    for (std::size_t k = 0; k < n; ++k) active[k] = count[k] >= 2;
    for (bool changed = true; changed;) {
      changed = false;
      for (std::size_t c = 0; c < w.contacts.size(); ++c) {
        const Contact& k = w.contacts[c];
        if (keep[c] && !(active[k.i] && active[k.j])) {
          keep[c] = false;
          for (std::uint32_t q : {k.i, k.j})
            if (--count[q] < 2 && active[q]) active[q] = false, changed = true;
        }
      }
    }
    std::vector<int> index(3 * n, -1);
    int nf = 0;
    for (std::size_t k = 0; k < n; ++k)
      for (int a = 0; a < 3; ++a)
        if (active[k] && !(p.dof[k] & (1u << a))) index[3 * k + static_cast<std::size_t>(a)] = nf++;
    ASSERT_EQ(static_cast<std::size_t>(nf), m.free_dofs);
    double mean_size = 0.0;
    for (double d : p.size) mean_size += d;
    mean_size /= static_cast<double>(n);
    Eigen::MatrixXd sym = Eigen::MatrixXd::Zero(nf, nf);
    for (std::size_t c = 0; c < w.contacts.size(); ++c) {
      if (!keep[c]) continue;
      const Contact& k = w.contacts[c];
      const bool limit = k.fn > 0.0 && (k.sliding || std::abs(k.ft) >= w.params.law.mu * k.fn * (1.0 - 1e-9));
      const PairTangent kc = contact_tangent(w, k, limit);
      const std::size_t dof[6] = {3 * k.i, 3 * k.i + 1, 3 * k.i + 2, 3 * k.j, 3 * k.j + 1, 3 * k.j + 2};
      for (int a = 0; a < 6; ++a)
        for (int b = 0; b < 6; ++b) {
          const int r = index[dof[a]], col = index[dof[b]];
          if (r < 0 || col < 0) continue;
          const double sa = a % 3 == 2 ? 1.0 / mean_size : 1.0, sb = b % 3 == 2 ? 1.0 / mean_size : 1.0;
          sym(r, col) += 0.5 * sa * sb * kc(a, b) / w.params.law.kn;
          sym(col, r) += 0.5 * sa * sb * kc(a, b) / w.params.law.kn;
        }
    }
    Eigen::VectorXd e = Eigen::VectorXd::Zero(nf), x = Eigen::VectorXd::Zero(nf);
    for (std::size_t k = 0; k < n; ++k) {
      if (index[3 * k + 1] >= 0) e[index[3 * k + 1]] = 1.0;
      if (index[3 * k] >= 0) x[index[3 * k]] = m.ux[k];
      if (index[3 * k + 1] >= 0) x[index[3 * k + 1]] = m.uy[k];
      if (index[3 * k + 2] >= 0) x[index[3 * k + 2]] = mean_size * m.rotation[k];
    }
    e.normalize();
    EXPECT_LT(std::abs(e.dot(x)), 1e-8 * x.norm());
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> dense(sym + 1e3 * e * e.transpose(), Eigen::EigenvaluesOnly);
    const double smallest = dense.eigenvalues()[0];
    std::size_t negative = 0;
    for (Eigen::Index k = 0; k < nf; ++k) negative += dense.eigenvalues()[k] < 0.0;
    std::printf("%s %.2f: lambda %.6e (%zu negative, %zu dofs, %zu pruned, %d iterations), dense %.6e (%zu negative), "
                "Rayleigh quotient %.6e\n",
                std::string(to_string(kind)).c_str(), strain, m.eigenvalue, m.negative_eigenvalues, m.free_dofs,
                m.pruned_particles, m.iterations, smallest, negative, x.dot(sym * x) / x.squaredNorm());
    EXPECT_NEAR(m.eigenvalue, smallest, 1e-6 * std::abs(smallest));
    EXPECT_NEAR(x.dot(sym * x) / x.squaredNorm(), smallest, 1e-6 * std::abs(smallest));
    EXPECT_EQ(m.negative_eigenvalues, negative);
  }
}

TEST(Stiffness, MembraneLoadIncrementKeepsEachStripWithItsParticle) {
  // Four disks: sides L (x = 0) and R (x = 3, radius 0.7), top particles A (radius 0.6, x = 1) and
  // B (radius 0.5, x = 1.9); three strips of width 1 between the sides' ends, centred at 0.5, 1.5,
  // 2.5. Over the centre 1.5, A reaches higher than B, and their arcs cross 1e-8 to the right of it. Moving R by h moves that centre by h / 2, so a difference with h > 2e-8 hands the
  // strip to B and jumps by p w / h. The increment is the derivative with every strip kept: each
  // winner's p w grows by p / 3 per unit of R's motion (A holds two strips, R one).
  World w;
  w.cell.periodic = false;
  const ShapeSpec disk{};
  const int shape = find_or_add_shape(w, disk);
  const double ha = std::sqrt(0.36 - 0.25), hb = std::sqrt(0.25 - 0.16);  // heights over x = 1.5
  const double slope = 0.5 / ha + 0.4 / hb;  // d(h_A - h_B)/dx at 1.5, in magnitude
  add_particle(w, shape, 1.0, {0.0, 0.0}, 0.0);                                 // L
  add_particle(w, shape, 1.2, {1.0, 0.0}, 0.0);                                 // A
  add_particle(w, shape, 1.0, {1.9, ha - hb - slope * 1e-8}, 0.0);             // B
  add_particle(w, shape, 1.4, {3.0, 0.0}, 0.0);                                 // R (its shadow covers 2.5 with room)
  w.particles.dof[0] = w.particles.dof[3] = kPrescribedX | kPrescribedRotation;
  update_geometry(w);
  FlexibleBoundary b;
  b.pressure = 1e-3;
  b.origin = Vec2(1.5, -10.0);  // every particle above it: all top
  b.chain = {0, 1, 2, 3};
  b.left = {0};
  b.right = {3};
  b.strip_width = 1.01;  // three strips of width 1 (a width of 1 would make the count jump to 4)
  b.load_bearing.assign(4, 1);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(12);
  q[9] = 1.0;  // R's u_1
  std::vector<double> dfx, dfy;
  membrane_load_increment(w, b, q, dfx, dfy);
  const double p3 = b.pressure / 3.0;
  const double expected[4] = {0.0, -2.0 * p3, 0.0, -p3};  // downward on the top's strips
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(dfy[static_cast<std::size_t>(k)], expected[k], 1e-6 * b.pressure) << "particle " << k;
    EXPECT_EQ(dfx[static_cast<std::size_t>(k)], 0.0);
  }
}
