// The flexible boundaries and the paper's probes (Section 2): the ring is the
// perimeter and no particle is removed, the sides are about one chain each,
// Eqs. (1)-(2) are measured from the RVE's centroid, the RVE's area is the one of
// its definition, the membrane presses with the traction of sigma_22 and no net
// force, continued probes reproduce an elastic lattice's modulus, damping
// relative to the boundary's flow keeps the sums equal in a moving state, a
// particle without contacts stops, a reloaded state gives the same probe bit for
// bit, and the checks flag what they name.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/biaxial_loading.hpp"
#include "engine/equilibrium.hpp"
#include "engine/packing.hpp"
#include "engine/polygon.hpp"
#include "engine/probe.hpp"
#include "engine/probe_checks.hpp"
#include "engine/state_file.hpp"
#include "engine/stress.hpp"

using namespace granbend;

namespace {

World packing(std::size_t count, std::uint64_t seed, ShapeKind kind = ShapeKind::Circle) {
  PackingParams pp;
  pp.count = count;
  pp.seed = seed;
  pp.shape.kind = kind;
  pp.relax.force_ratio = 1e-3;
  return make_isotropic_packing(pp, WorldParams{});
}

// A state of the initial biaxial loading at `strain`, still moving (the continued probes' start).
World loaded(std::size_t count, std::uint64_t seed, double strain, double rate) {
  World w = packing(count, seed);
  BiaxialLoadingParams bp;
  bp.strain_rate = rate;
  bp.save_strains = {strain};
  World state;
  run_biaxial_loading(w, bp, [&](double, const World& s) { state = s; });
  return state;
}

ProbeParams continued(double rate) {
  ProbeParams p;
  p.style = ProbeStyle::Continued;
  p.strain_rate = rate;
  return p;
}

RelaxCriterion tight() {
  RelaxCriterion c;
  c.force_ratio = c.moment_ratio = 1e-5;
  return c;
}

}  // namespace

TEST(FlexibleBoundary, NoParticleIsRemovedAndTheRingIsThePerimeter) {
  for (ShapeKind kind : {ShapeKind::Circle, ShapeKind::Oval, ShapeKind::Nobby}) {
    SCOPED_TRACE(std::string(to_string(kind)));
    World w = packing(256, 7, kind);
    const std::size_t n = w.particles.count();
    ConversionReport rep;
    const FlexibleBoundary b = convert_to_flexible(w, 1e-3, &rep);
    EXPECT_EQ(w.particles.count(), n);
    EXPECT_EQ(rep.removed_particles, 0u);
    // The ring runs round the perimeter: its links are short (neighbours within kRingGap of each
    // other's bounding circles), and every particle but a few loose ones lies inside it.
    const Particles& p = w.particles;
    double mean_size = 0.0;
    for (double d : p.size) mean_size += d;
    mean_size /= static_cast<double>(n);
    for (std::size_t e = 0; e < b.chain.size(); ++e) {
      const std::uint32_t a = b.chain[e], c = b.chain[(e + 1) % b.chain.size()];
      const double gap = std::hypot(p.x[c] - p.x[a], p.y[c] - p.y[a]) - p.bound_radius[a] - p.bound_radius[c];
      EXPECT_LE(gap, kRingGap * mean_size + 1e-12) << "link " << e;
    }
    EXPECT_LE(rep.outside_ring, 3u);
    // About the square root of 4 N particles on the perimeter of a square of N (within 40 %).
    EXPECT_NEAR(static_cast<double>(b.chain.size()), 4.0 * std::sqrt(static_cast<double>(n)),
                0.4 * 4.0 * std::sqrt(static_cast<double>(n)));
    // The RVE is everything inside the ring (the paper: about 180 of 256).
    World ww = w;
    const Rve rve = define_rve(ww, b);
    EXPECT_EQ(rve.members() + b.chain.size() + rep.outside_ring, n);
    EXPECT_GT(rve.members(), 170u);
  }
}

TEST(FlexibleBoundary, SidesAreOneChainEachAndHoldWhatCrossedTheEdges) {
  World periodic = packing(256, 5);
  rebuild_pairs(periodic);
  evaluate_contacts(periodic);
  double transmitted = 0.0;  // the horizontal force across the left/right edge
  for (const Contact& c : periodic.contacts)
    if (c.shift_x != 0) transmitted += c.force_on_j().x() * c.shift_x;
  World w = periodic;
  const FlexibleBoundary b = convert_to_flexible(w, 1e-3);
  const Particles& p = w.particles;
  double top = -1e300, bottom = 1e300, x_min = 1e300, x_max = -1e300;
  for (std::size_t k = 0; k < p.count(); ++k) {
    top = std::max(top, p.y[k]);
    bottom = std::min(bottom, p.y[k]);
    x_min = std::min(x_min, p.x[k]);
    x_max = std::max(x_max, p.x[k]);
  }
  // One chain per side: as many particles as the side is long in mean sizes (within 35 %), all
  // within 1.7 D (the largest size) of that edge of the assembly, all prescribed.
  for (const auto* side : {&b.left, &b.right}) {
    EXPECT_NEAR(static_cast<double>(side->size()), top - bottom, 0.35 * (top - bottom));
    for (std::uint32_t k : *side) {
      EXPECT_LT(side == &b.left ? p.x[k] - x_min : x_max - p.x[k], 1.7) << k;
      EXPECT_EQ(p.dof[k], kPrescribedX | kPrescribedRotation);
    }
  }
  // Held still, the sides carry what crossed the edges: the contacts are those of the periodic
  // state, whose particles are near equilibrium (force ratio 1e-3); what crossed the edge through
  // particles off the sides reaches them through one more contact.
  apply_flexible_boundary(w, b);
  const SideReactions r = side_reactions(w, b);
  std::printf("crossed %.4e, left side %.4e, right side %.4e\n", std::abs(transmitted), r.force_left, -r.force_right);
  EXPECT_NEAR(r.force_left, std::abs(transmitted), 0.05 * std::abs(transmitted));
  EXPECT_NEAR(-r.force_right, std::abs(transmitted), 0.05 * std::abs(transmitted));
}

TEST(FlexibleBoundary, MembraneIsTheTractionOfSigma22WithNoNetForce) {
  // Three rows of equal disks, open: the membrane's strips between the sides' top and bottom ends
  // press p times the width of each top and bottom disk's shadow, inward, and the loads cancel.
  World w;
  w.cell.periodic = false;
  const int sp = add_shape(w, ShapeSpec{});
  const double d = 1.0, p = 2e-3;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 6; ++col) add_particle(w, sp, d, {col * d, row * d}, 0.0);
  FlexibleBoundary b;
  b.pressure = p;
  b.strip_width = 0.01;
  b.origin = Vec2(2.5 * d, 1.0 * d);
  for (int row = 0; row < 3; ++row) {
    b.left.push_back(static_cast<std::uint32_t>(row * 6));
    b.right.push_back(static_cast<std::uint32_t>(row * 6 + 5));
  }
  // The ring, CCW from the bottom-left corner.
  for (int col = 0; col < 6; ++col) b.chain.push_back(static_cast<std::uint32_t>(col));
  b.chain.push_back(11);
  for (int col = 5; col >= 0; --col) b.chain.push_back(static_cast<std::uint32_t>(12 + col));
  b.chain.push_back(6);
  for (std::uint32_t k : b.left) w.particles.dof[k] = kPrescribedX | kPrescribedRotation;
  for (std::uint32_t k : b.right) w.particles.dof[k] = kPrescribedX | kPrescribedRotation;
  apply_flexible_boundary(w, b);
  const Particles& q = w.particles;
  double fy = 0.0, moment = 0.0;
  for (std::size_t k = 0; k < q.count(); ++k) {
    fy += q.fy_ext[k];
    moment += q.fy_ext[k] * q.x[k];
    EXPECT_EQ(q.fx_ext[k], 0.0);  // a vertical pressure
  }
  EXPECT_NEAR(fy, 0.0, 1e-15);
  EXPECT_NEAR(moment, 0.0, 1e-14);
  // The corner disks' shadow between the ends is half a disk; the others a whole one (the strips'
  // ends fall on the disks' centres, so each share is exact to a strip).
  for (int col = 0; col < 6; ++col) {
    const double share = (col == 0 || col == 5 ? 0.5 : 1.0) * p * d;
    EXPECT_NEAR(q.fy_ext[static_cast<std::size_t>(12 + col)], -share, 1e-12) << col;  // top: down
    EXPECT_NEAR(q.fy_ext[static_cast<std::size_t>(col)], share, 1e-12) << col;       // bottom: up
  }
  EXPECT_EQ(q.fy_ext[6], 0.0);  // the middle row: the sides' ends are in line, no share
  // A ring particle without contacts takes no load: its strips go to those that bear (not to the
  // bottom, which reaches them from below), and the top still carries p times its width.
  b.load_bearing.assign(q.count(), 1);
  b.load_bearing[14] = 0;
  apply_flexible_boundary(w, b);
  double top = 0.0;
  for (int col = 0; col < 6; ++col) top += q.fy_ext[static_cast<std::size_t>(12 + col)];
  EXPECT_EQ(q.fy_ext[14], 0.0);
  EXPECT_NEAR(top, -p * 5.0 * d, 1e-12);
  EXPECT_NEAR(q.fy_ext[13], -1.5 * p * d, 1e-12);  // its own shadow is bridged to its neighbours
  EXPECT_NEAR(q.fy_ext[15], -1.5 * p * d, 1e-12);
}

TEST(FlexibleBoundary, EquationsOneAndTwoAreMeasuredFromTheRveCentroid) {
  World w = packing(256, 3);  // at rest: no reloading moves it after the RVE is defined
  const PreparedState s = prepare_probe_state(w, 1e-3, continued(2e-5), tight());
  ASSERT_FALSE(s.reload.loading);
  EXPECT_EQ(s.boundary.origin, s.rve.origin);
  std::vector<Vec2> chain;
  for (std::uint32_t k : s.rve.peripheral) chain.emplace_back(w.particles.x[k], w.particles.y[k]);
  EXPECT_LT((polygon_moments(chain).centroid - s.rve.origin).norm(), 1e-12);
  // The prescribed velocities of a bending probe vanish on the vertical line through the origin.
  FlexibleBoundary b = s.boundary;
  b.eps_rate = 0.0;
  b.psi_rate = 1e-6;
  World v = w;
  apply_flexible_boundary(v, b);
  for (const auto* side : {&b.left, &b.right})
    for (std::uint32_t k : *side) {
      const double x1 = v.particles.x[k] - b.origin.x(), x2 = v.particles.y[k] - b.origin.y();
      EXPECT_DOUBLE_EQ(v.particles.vx[k], 1e-6 * x1 * x2);  // Eq. (1)
      EXPECT_DOUBLE_EQ(v.particles.w[k], -1e-6 * x1);       // Eq. (2)
    }
}

TEST(Rve, AreaIsTheOneOfItsDefinition) {
  World w = packing(256, 4);
  FlexibleBoundary b = convert_to_flexible(w, 1e-3);
  relax_flexible(w, b, tight());
  const Rve rve = define_rve(w, b);
  b.origin = rve.origin;
  b.eps_rate = -1e-3;  // a fast compression deforms the RVE's polygons
  for (int s = 0; s < 300; ++s) step_flexible(w, b);
  for (RveBoundary v : {RveBoundary::ThroughCenters, RveBoundary::Encompassing}) {
    const double now = std::abs(polygon_area(rve_polygon(w, rve, v)));
    EXPECT_GT(std::abs(now - rve.area[static_cast<int>(v)]), 1e-4 * now);  // the polygon did change
    EXPECT_EQ(rve_stress(w, rve, v).boundary_sum.volume, rve.area[static_cast<int>(v)]);
  }
}

TEST(ContinuedProbe, ElasticLatticeGivesItsYoungsModulus) {
  // A hexagonal lattice with no sliding: the continued probes' slopes are the 2D Young's modulus
  // sqrt3 k of physics.md (the membrane holds sigma_22: uniaxial stress), for loading and
  // unloading alike, and bending gives the same (Eq. 10's Euler-Bernoulli normalisation).
  WorldParams params;
  params.law.mu = 100.0;
  // Pre-compressed far beyond the probes' strain (overlap 5e-3 D, probes up to 7e-4), so that no
  // contact opens in the extension.
  World lattice = make_hex_lattice(20, 18, 1.0, 5e-3, params);
  step(lattice);
  const double p0 = pressure(cell_stress(lattice));
  World w = lattice;
  ProbeParams prm = continued(1e-5);
  prm.strain_increment = 2e-4;
  const PreparedState s = prepare_probe_state(w, p0, prm, tight());
  EXPECT_FALSE(s.reload.loading);  // the lattice was at rest: nothing to reload
  const int enc = static_cast<int>(RveBoundary::Encompassing);
  double k[3];
  for (ProbeKind kind : {ProbeKind::Compression, ProbeKind::Extension, ProbeKind::Bending}) {
    World v = w;
    FlexibleBoundary b = s.boundary;
    const ProbeResult r = run_probe(v, b, s.rve, kind, prm);
    const bool bend = kind == ProbeKind::Bending;
    k[static_cast<int>(kind)] = bend ? r.k_psi[enc].measured : r.k_eps[enc].measured;
    const double from_contacts = bend ? r.k_psi_contact[enc].measured : r.k_eps_contact[enc].measured;
    std::printf("lattice continued %s: K %.4f (imposed %.4f, contact sums %.4f), strain ratio %.3f, mismatch %.2e\n",
                to_string(kind), k[static_cast<int>(kind)], bend ? r.k_psi[enc].imposed : r.k_eps[enc].imposed,
                from_contacts, r.strain_ratio, r.max_mismatch());
    // An elastic lattice at this rate is near equilibrium: the contact sums' modulus is the same
    // (measured 2.6e-3, 6e-4, 7e-4 apart: the RVE's inertia after the start).
    EXPECT_NEAR(from_contacts, k[static_cast<int>(kind)], 5e-3 * k[static_cast<int>(kind)]) << to_string(kind);
  }
  // Measured 1.7159, 1.7238, 1.7246 (-0.9 %, -0.5 %, -0.4 %: the pre-stress's geometric softening).
  const double e = std::sqrt(3.0);
  EXPECT_NEAR(k[0], e, 0.015 * e);
  EXPECT_NEAR(k[1], e, 0.015 * e);
  EXPECT_NEAR(k[2], e, 0.015 * e);
}

TEST(ContinuedProbe, DampingRelativeToTheBoundaryFlowKeepsTheSumsEqual) {
  // Continued compression of an elastic lattice: local damping of the whole velocity drags the
  // flow (a body force against it), which shows as a difference of the RVE's boundary and contact
  // sums of sigma; damping relative to the boundary's field (Eqs. 1-2) leaves them together.
  WorldParams params;
  params.law.mu = 100.0;
  World lattice = make_hex_lattice(20, 18, 1.0, 5e-4, params);
  step(lattice);
  const double p0 = pressure(cell_stress(lattice));
  PreparedState s = prepare_probe_state(lattice, p0, continued(2e-5), tight());
  auto mean_mismatch = [&](bool follow) {
    World v = lattice;
    FlexibleBoundary b = s.boundary;
    b.damping_follows_flow = follow;
    b.eps_rate = -2e-5;
    double sum = 0.0;
    int n = 0;
    for (int step = 1; step <= 6000; ++step) {
      step_flexible(v, b);
      if (step > 2000 && step % 50 == 0) {
        sum += rve_stress(v, s.rve, RveBoundary::Encompassing).mismatch_sigma;
        ++n;
      }
    }
    return sum / n;
  };
  const double relative = mean_mismatch(true), whole = mean_mismatch(false);
  std::printf("sum mismatch during continued loading: damping relative to the flow %.2e, of the whole motion %.2e\n",
              relative, whole);
  EXPECT_LT(relative, 0.2 * whole);
}

TEST(Damping, ParticleWithoutContactsStopsUnderTheFreeDrag) {
  // Local damping acts on the net force, nothing on a particle without contacts; the free drag
  // makes its speed decay as exp(-c t) (leapfrog: (1 - c dt) per step).
  World w;
  w.cell.periodic = false;
  add_particle(w, add_shape(w, ShapeSpec{}), 1.0, {0.0, 0.0}, 0.0);
  update_time_step(w);
  w.particles.vx[0] = 1e-3;
  w.particles.w[0] = 2e-3;
  const int steps = 2000;
  run(w, steps);
  const double c = w.params.free_drag;
  EXPECT_NEAR(w.particles.vx[0], 1e-3 * std::pow(1.0 - c * w.dt, steps), 1e-15);
  EXPECT_NEAR(w.particles.w[0], 2e-3 * std::pow(1.0 - c * w.dt, steps), 1e-15);
  EXPECT_LT(w.particles.vx[0], 1e-3 * std::exp(-0.9 * c * steps * w.dt));
}

TEST(Equilibrium, KineticRatioOfTheRveLeavesTheRingOut) {
  // Two pressed disks (the RVE) at rest and a third, out of it, flying: the RVE's kinetic ratio
  // sees only its own members' motion, over the elastic energy of their contact.
  World w;
  w.cell.periodic = false;
  const int sp = add_shape(w, ShapeSpec{});
  add_particle(w, sp, 1.0, {0.0, 0.0}, 0.0);
  add_particle(w, sp, 1.0, {0.99, 0.0}, 0.0);
  add_particle(w, sp, 1.0, {5.0, 0.0}, 0.0);
  evaluate_contacts(w);
  ASSERT_EQ(w.contacts.size(), 1u);
  w.particles.vx[2] = 1e-2;
  EXPECT_EQ(kinetic_ratio_of(w, {0, 1}), 0.0);
  EXPECT_GT(measure_equilibrium(w).kinetic_ratio(), 0.5);  // the whole assembly's sees the flier
  w.particles.vx[1] = 1e-4;
  const double elastic = 0.5 * w.params.law.kn * w.contacts[0].overlap * w.contacts[0].overlap +
                         0.5 * w.contacts[0].ft * w.contacts[0].ft / w.params.law.kt;
  EXPECT_NEAR(kinetic_ratio_of(w, {0, 1}), 0.5 * w.particles.mass[1] * 1e-8 / elastic, 1e-12);
}

TEST(StateFile, ReloadedStateGivesTheSameProbesBitForBit) {
  // A saved loading state carries everything the continued probes need (the cell's motion too).
  const World state = loaded(150, 6, 0.005, 5e-5);
  ASSERT_NE(state.cell.lx_rate, 0.0);
  const World reloaded = deserialize_state(serialize_state(state), "test");
  EXPECT_EQ(reloaded.cell.lx_rate, state.cell.lx_rate);
  ProbeParams prm = continued(5e-5);
  prm.min_reload_strain = prm.max_reload_strain = 1e-3;
  auto probe = [&](World w) {
    PreparedState s = prepare_probe_state(w, 1e-3, prm, tight());
    // A state that was being loaded is reloaded by the fixed strain (min = max), to the sample.
    EXPECT_TRUE(s.reload.loading);
    const double per_sample = prm.strain_rate * w.dt * static_cast<double>(prm.sample_interval);
    EXPECT_GE(s.reload.strain, prm.min_reload_strain);
    EXPECT_LT(s.reload.strain, prm.min_reload_strain + per_sample);
    return run_probe(w, s.boundary, s.rve, ProbeKind::Bending, prm);
  };
  const ProbeResult a = probe(state), b = probe(reloaded);
  EXPECT_EQ(a.steps, b.steps);
  for (int v = 0; v < 2; ++v) {
    EXPECT_EQ(a.k_psi[v].imposed, b.k_psi[v].imposed);
    EXPECT_EQ(a.k_theta[v].imposed, b.k_theta[v].imposed);
    EXPECT_EQ(a.after[v].boundary_sum.sigma, b.after[v].boundary_sum.sigma);
  }
}

TEST(ProbeChecks, FlagWhatTheyName) {
  ProbeResult r;
  r.kind = ProbeKind::Compression;
  r.style = ProbeStyle::Relaxed;
  r.relax.converged = true;
  r.strain_ratio = 1.0;
  r.kinetic_ratio = 1e-9;
  r.k_eps[0] = {0.4, 0.4};
  r.k_eps_ramp[0] = {0.45, 0.45};
  r.voigt_modulus = 2.5;
  const ProbeLimits limits;
  EXPECT_TRUE(probe_flags(r, nullptr, limits).empty());
  auto only = [&](const ProbeResult& q, const Reload* reload, const char* name) {
    const std::vector<std::string> f = probe_flags(q, reload, limits);
    EXPECT_EQ(f, std::vector<std::string>{name}) << name;
  };
  ProbeResult q = r;
  q.relax.converged = false;
  only(q, nullptr, "not_relaxed");
  q = r;
  q.k_eps_ramp[0].imposed = 0.55;  // the seed 1 at 1 %: 0.55 at the end of the ramp, 0.17 relaxed
  q.k_eps[0].imposed = 0.17;
  only(q, nullptr, "relaxation_dominated");
  q = r;
  q.strain_ratio = 6.5;  // the seed 4 at 2 %
  only(q, nullptr, "strain_ratio");
  q = r;
  q.kinetic_ratio = 0.5;
  only(q, nullptr, "kinetic");
  q = r;
  q.after[1].mismatch_sigma = 0.02;
  only(q, nullptr, "sum_mismatch");
  q = r;
  q.k_eps[0].imposed = q.k_eps_ramp[0].imposed = 3.1;  // above 1.2 times the affine bound
  only(q, nullptr, "out_of_bounds");
  q = r;
  q.kind = ProbeKind::Extension;
  q.k_eps[0].imposed = q.k_eps_ramp[0].imposed = -0.1;  // an unloading modulus must be positive
  only(q, nullptr, "out_of_bounds");
  q = r;
  q.style = ProbeStyle::Continued;
  Reload reload;
  reload.loading = true;
  reload.recovered = false;
  only(q, &reload, "not_reloaded");
  q.kind = ProbeKind::Null;  // a control is never flagged
  EXPECT_TRUE(probe_flags(q, &reload, limits).empty());
}
