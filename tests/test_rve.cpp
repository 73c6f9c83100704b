// The RVE stress measures (Eqs. 5-8): boundary sums equal contact sums at
// equilibrium for both boundary variants and every shape; a regular lattice
// with no sliding is a simple material (K_psi = K_eps = E/k, K_theta = 0);
// imposed and measured RVE kinematics agree.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/polygon.hpp"
#include "engine/packing.hpp"
#include "engine/probe.hpp"
#include "engine/stress.hpp"

using namespace granbend;

namespace {

struct Prepared {
  World world;
  FlexibleBoundary boundary;
  Rve rve;
};

RelaxCriterion tight() {
  RelaxCriterion c;
  c.force_ratio = c.moment_ratio = 1e-5;
  c.max_steps = 2'000'000;
  return c;
}

Prepared prepare(World world, double pressure) {
  Prepared p{std::move(world), {}, {}};
  p.boundary = convert_to_flexible(p.world, pressure);
  EXPECT_TRUE(relax_flexible(p.world, p.boundary, tight()).converged);
  p.rve = define_rve(p.world, p.boundary);
  return p;
}

Prepared packed(ShapeKind kind, std::size_t count, std::uint64_t seed) {
  PackingParams pp;
  pp.count = count;
  pp.seed = seed;
  pp.shape.kind = kind;
  pp.relax.force_ratio = 1e-3;
  return prepare(make_isotropic_packing(pp, WorldParams{}), pp.pressure);
}

void expect_sums_agree(const World& w, const Rve& rve, double tol, double pressure) {
  for (RveBoundary v : {RveBoundary::ThroughCenters, RveBoundary::Encompassing}) {
    const RveStress s = rve_stress(w, rve, v);
    SCOPED_TRACE(to_string(v));
    EXPECT_LT(s.mismatch_sigma, tol);
    EXPECT_LT(s.mismatch_sigma3, tol);
    EXPECT_LT(s.mismatch_couple, tol);
    EXPECT_LT(s.mismatch_torque, tol);
    // The RVE carries the isotropic confinement -p I of its packing (the membrane holds sigma_22),
    // within the scatter of a 120-particle RVE: measured sigma_11 and sigma_22 within 9.6 % of -p
    // over the three shapes, both variants, before and after a bending probe.
    EXPECT_NEAR(s.boundary_sum.sigma(0, 0) / -pressure, 1.0, 0.15);
    EXPECT_NEAR(s.boundary_sum.sigma(1, 1) / -pressure, 1.0, 0.15);
  }
}

// I22 of Eqs. 10-12 about the RVE's origin (the through-centres centroid), for both polygons:
// Green's theorem, (1/12) sum (y_k^2 + y_k y_k+1 + y_k+1^2)(x_k y_k+1 - x_k+1 y_k) in coordinates
// from the origin. The encompassing polygon's own centroid lies off the origin, so its I22 about
// the origin exceeds the one about its centroid by A c_2^2 (parallel axes), which must be there.
void expect_i22_about_origin(const World& w, const Rve& rve) {
  for (RveBoundary v : {RveBoundary::ThroughCenters, RveBoundary::Encompassing}) {
    const std::vector<Vec2> poly = rve_polygon(w, rve, v);
    double i22 = 0.0;
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const Vec2 &q0 = poly[k], &q1 = poly[(k + 1) % poly.size()];
      i22 += (q0.y() * q0.y() + q0.y() * q1.y() + q1.y() * q1.y()) * cross(q0, q1) / 12.0;
    }
    EXPECT_NEAR(rve.i22[static_cast<int>(v)], i22, 1e-13 * i22) << to_string(v);
    if (v == RveBoundary::Encompassing) {
      const PolygonMoments m = polygon_moments(poly);
      EXPECT_GT(m.area * m.centroid.y() * m.centroid.y(), 1e-8 * i22);  // the parallel-axis term is not nil
    }
  }
}

}  // namespace

TEST(RveStress, BoundarySumsEqualContactSumsAtEquilibrium) {
  for (ShapeKind kind : {ShapeKind::Circle, ShapeKind::Oval, ShapeKind::Nobby}) {
    SCOPED_TRACE(std::string(to_string(kind)));
    // (seed 4: seed 2's nobbies crept in the relaxation after the probe, 2e6 steps at a force ratio of
    // 7e-5, once the orientations' cosine and sine changed in their last bits: one sample's
    // stick-slip creep, docs/reproduction.md, "Relaxations that never end", not the identity)
    Prepared p = packed(kind, 120, 4);
    ASSERT_GT(p.rve.members(), 40u);
    expect_i22_about_origin(p.world, p.rve);
    // The paper: never more than 0.1 %; measured at most 1.0e-5 (sigma), 8.8e-6 (sigma_jki), 8.6e-6
    // (mu), 1.8e-6 (T) over the three shapes and both variants, here and after the probe.
    expect_sums_agree(p.world, p.rve, 1e-4, 1e-3);
    // And after a bending probe, relaxed again.
    ProbeParams prm;
    prm.relax = tight();
    World w = p.world;
    FlexibleBoundary b = p.boundary;
    const ProbeResult r = run_probe(w, b, p.rve, ProbeKind::Bending, prm);
    EXPECT_TRUE(r.relax.converged) << r.relax.steps << " steps, force ratio " << r.relax.measure.force_ratio << ", moment ratio "
                                   << r.relax.measure.moment_ratio << ", kinetic ratio " << r.relax.measure.kinetic_ratio();
    expect_sums_agree(w, p.rve, 1e-4, 1e-3);
  }
}

TEST(RveStress, SumsDisagreeAwayFromEquilibrium) {
  // The identity needs force balance: mid-ramp, the two sums must differ.
  Prepared p = packed(ShapeKind::Circle, 120, 3);
  p.boundary.eps_rate = -1e-3;  // fast compression, no relaxation
  for (int s = 0; s < 200; ++s) step_flexible(p.world, p.boundary);
  EXPECT_GT(rve_stress(p.world, p.rve, RveBoundary::ThroughCenters).mismatch_sigma, 1e-2);
}

TEST(RveStress, SumsDifferByTheRvesInertia) {
  // Away from equilibrium the boundary sums minus the contact sums are the moments of the members'
  // unbalanced contact forces, sum of x_p (x) R_p (and 1/2 R_p x_p x_p for sigma_jki), which
  // without damping are their inertia, m_p dv_p / dt: the average-stress theorem with body forces
  // (Nemat-Nasser & Hori, Micromechanics, 1999), the reason a dynamic probe's two sums differ.
  Prepared p = packed(ShapeKind::Circle, 120, 3);
  p.world.params.damping = DampingStyle::None;
  p.boundary.eps_rate = -1e-3;
  for (int s = 0; s < 200; ++s) step_flexible(p.world, p.boundary);
  const Particles& q = p.world.particles;
  const std::vector<double> vx0 = q.vx, vy0 = q.vy;
  step_flexible(p.world, p.boundary);  // contacts of its start, velocities of its end
  const double dt = p.world.dt;
  for (RveBoundary v : {RveBoundary::ThroughCenters, RveBoundary::Encompassing}) {
    SCOPED_TRACE(to_string(v));
    const RveStress st = rve_stress(p.world, p.rve, v);
    const double vol = p.rve.area[static_cast<int>(v)];
    Mat2 inertia = Mat2::Zero();
    double inertia3[2][2][2] = {};
    for (std::uint32_t k = 0; k < q.count(); ++k) {
      if (!p.rve.member[k]) continue;
      const Vec2 x = Vec2(q.x[k], q.y[k]) - p.rve.origin;
      const Vec2 ma = q.mass[k] * Vec2(q.vx[k] - vx0[k], q.vy[k] - vy0[k]) / dt;  // leapfrog: dv = a dt
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
          inertia(j, i) += ma[i] * x[j];
          for (int l = 0; l < 2; ++l) inertia3[j][l][i] += 0.5 * ma[i] * x[j] * x[l];
        }
    }
    const Mat2 diff = vol * (st.boundary_sum.sigma - st.contact_sum.sigma);
    EXPECT_GT(diff.norm(), 1e-2 * vol * st.boundary_sum.sigma.norm());  // a dynamic state
    // Measured: 1.7e-15 to 3.7e-15 of the difference, both variants (round-off).
    EXPECT_LT((diff - inertia).norm(), 1e-10 * diff.norm());
    double d3 = 0.0, n3 = 0.0;
    for (int j = 0; j < 2; ++j)
      for (int l = 0; l < 2; ++l)
        for (int i = 0; i < 2; ++i) {
          const double d = vol * (st.boundary_sum.sigma3[j][l][i] - st.contact_sum.sigma3[j][l][i]);
          d3 += (d - inertia3[j][l][i]) * (d - inertia3[j][l][i]);
          n3 += d * d;
        }
    EXPECT_LT(std::sqrt(d3), 1e-10 * std::sqrt(n3));
    std::printf("%s: |boundary - contact| %.3e, off the inertia by %.1e (sigma), %.1e (sigma_jki) relative\n", to_string(v),
                diff.norm() / vol, (diff - inertia).norm() / diff.norm(), std::sqrt(d3 / n3));
  }
}

TEST(SimpleMaterial, HexLatticeHasKpsiEqualKepsAndNoKtheta) {
  WorldParams params;
  params.law.mu = 100.0;  // nothing slides (physics.md: 60-degree contacts need mu > 0.577)
  World lattice = make_hex_lattice(20, 18, 1.0, 5e-4, params);
  step(lattice);
  const double p0 = pressure(cell_stress(lattice));
  Prepared p = prepare(std::move(lattice), p0);
  ProbeParams prm;
  prm.relax = tight();
  prm.relax.force_ratio = prm.relax.moment_ratio = 1e-6;
  auto probe = [&](ProbeKind kind) {
    World w = p.world;
    FlexibleBoundary b = p.boundary;
    return run_probe(w, b, p.rve, kind, prm);
  };
  const ProbeResult load = probe(ProbeKind::Compression), unload = probe(ProbeKind::Extension),
                    bend = probe(ProbeKind::Bending);
  const int tc = static_cast<int>(RveBoundary::Encompassing);
  const double k_eps = 0.5 * (load.k_eps[tc].measured + unload.k_eps[tc].measured);
  for (int v = 0; v < 2; ++v)
    std::printf("lattice %s: K_eps %.4f / %.4f, K_psi %.4f, K_theta %.2e\n", to_string(static_cast<RveBoundary>(v)),
                load.k_eps[v].measured, unload.k_eps[v].measured, bend.k_psi[v].measured, bend.k_theta[v].measured);
  // A linear elastic lattice: loading and unloading stiffness agree (measured 1.7e-4 apart) ...
  EXPECT_NEAR(load.k_eps[tc].measured, unload.k_eps[tc].measured, 2e-3 * k_eps);
  // ... the 2D Young's modulus of the hexagonal lattice is sqrt3 k (physics.md; the membrane keeps
  // sigma_22 constant: uniaxial stress), up to the discreteness of the RVE's boundary, of relative
  // order (D / H)^2 for its height H (4.6e-3; measured 2.3e-4) ...
  const double h = 2.0 * rve_half_height(p.world, p.rve);
  EXPECT_NEAR(k_eps, std::sqrt(3.0), std::sqrt(3.0) / (h * h));
  // ... and bending sees the same modulus (Euler-Bernoulli normalisation of Eq. 10; measured
  // 1.5e-3 apart), with no rotation stiffness (K_theta measured 3.0e-5). The through-centres
  // variant's larger values (its polygon leaves out the outer half of the peripheral row) are
  // checked against the lattice's response in tests/test_moduli.cpp.
  EXPECT_NEAR(bend.k_psi[tc].measured, k_eps, 1e-2 * k_eps);
  const int centres = static_cast<int>(RveBoundary::ThroughCenters);
  EXPECT_LT(std::abs(bend.k_theta[centres].measured), 3e-4);
}

TEST(RveKinematics, MeasuredGradientsFollowTheImposedOnes) {
  Prepared p = packed(ShapeKind::Circle, 200, 5);
  ProbeParams prm;
  prm.relax = tight();
  World w = p.world;
  FlexibleBoundary b = p.boundary;
  const ProbeResult r = run_probe(w, b, p.rve, ProbeKind::Bending, prm);
  // The paper: the measured rotation gradient within about 10 % of the imposed one. This
  // 200-particle sample: measured theta_3,1 / -psi = 1.140, psi_112 measured / imposed = 1.127.
  EXPECT_NEAR(r.kinematics.theta_31, -r.d_psi, 0.2 * r.d_psi);
  EXPECT_NEAR(r.kinematics.psi_112, r.d_psi, 0.2 * r.d_psi);
  World wc = p.world;
  FlexibleBoundary bc = p.boundary;
  const ProbeResult c = run_probe(wc, bc, p.rve, ProbeKind::Compression, prm);
  EXPECT_NEAR(c.kinematics.displacement_gradient(0, 0), c.d_eps, 0.05 * std::abs(c.d_eps));  // measured 1.023
}

namespace {

// Outward offset of vertex k of a CCW polygon along the bisector of its edges' outward normals.
Vec2 outward_offset(const std::vector<Vec2>& chain, std::size_t k, double d) {
  const std::size_t n = chain.size();
  const Vec2 e0 = (chain[k] - chain[(k + n - 1) % n]).normalized();
  const Vec2 e1 = (chain[(k + 1) % n] - chain[k]).normalized();
  const Vec2 n0(e0.y(), -e0.x()), n1(e1.y(), -e1.x());  // right of a CCW edge = outside
  return chain[k] + d * (n0 + n1).normalized();
}

}  // namespace

TEST(RvePolygon, EncompassingFollowsTheChainOfANonStarShapedRve) {
  // A U whose centroid (1.5, 1.357) lies in the notch, outside the polygon: ordering the contact
  // points by angle about the centroid would make a self-crossing polygon.
  const std::vector<Vec2> chain{{0, 0}, {3, 0}, {3, 3}, {2, 3}, {2, 1}, {1, 1}, {1, 3}, {0, 3}};
  ASSERT_GT(polygon_area(chain), 0.0);
  std::vector<std::vector<Vec2>> outside(chain.size());
  std::vector<Vec2> expected;
  for (std::size_t k = 0; k < chain.size(); ++k) {
    outside[k].push_back(outward_offset(chain, k, 0.25));
    expected.push_back(outside[k].back());
  }
  const std::vector<Vec2> poly = encompassing_polygon(chain, outside);
  ASSERT_EQ(poly.size(), expected.size());
  for (std::size_t k = 0; k < poly.size(); ++k) EXPECT_LT((poly[k] - expected[k]).norm(), 1e-12) << k;
  EXPECT_GT(polygon_area(poly), polygon_area(chain));

  // The old rule, by angle about the centroid, gives a different (wrong) polygon here.
  const Vec2 centroid = polygon_moments(chain).centroid;
  std::vector<Vec2> by_angle = expected;
  std::sort(by_angle.begin(), by_angle.end(), [&](const Vec2& a, const Vec2& b) {
    return std::atan2(a.y() - centroid.y(), a.x() - centroid.x()) < std::atan2(b.y() - centroid.y(), b.x() - centroid.x());
  });
  EXPECT_GT(std::abs(std::abs(polygon_area(by_angle)) - polygon_area(poly)), 0.1);
}

TEST(RvePolygon, ContactsOfOneParticleGoRoundItsOuterSide) {
  // A square chain; each corner has two outside contacts, one beyond each adjacent edge. Walking
  // CCW, the contact beyond the incoming edge comes first.
  const std::vector<Vec2> chain{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  std::vector<std::vector<Vec2>> outside(4);
  std::vector<Vec2> expected;
  for (std::size_t k = 0; k < 4; ++k) {
    const Vec2 e_in = chain[k] - chain[(k + 3) % 4], e_out = chain[(k + 1) % 4] - chain[k];
    const Vec2 first = chain[k] + 0.2 * Vec2(e_in.y(), -e_in.x());
    const Vec2 second = chain[k] + 0.2 * Vec2(e_out.y(), -e_out.x());
    outside[k] = {second, first};  // given in the wrong order
    expected.push_back(first);
    expected.push_back(second);
  }
  const std::vector<Vec2> poly = encompassing_polygon(chain, outside);
  ASSERT_EQ(poly.size(), 8u);
  for (std::size_t k = 0; k < 8; ++k) EXPECT_LT((poly[k] - expected[k]).norm(), 1e-12) << k;
  // The octagon of the square grown by 0.2 with its corners cut: 1 + 4 * 0.2 + 4 * 0.02.
  EXPECT_NEAR(polygon_area(poly), 1.0 + 0.8 + 0.08, 1e-12);
}

TEST(FlexibleBoundary, ParticlesThatCarriedTheHorizontalStressBecomeSideParticles) {
  // The horizontal stress crossed the periodic cell's left and right edges through these
  // particles; removing them or leaving them free unloads the sample horizontally.
  PackingParams pp;
  pp.count = 256;
  pp.seed = 5;
  pp.relax.force_ratio = 1e-3;
  World periodic = make_isotropic_packing(pp, WorldParams{});
  rebuild_pairs(periodic);
  update_geometry(periodic);
  collide(periodic);
  const double lx = periodic.cell.lx, ly = periodic.cell.ly;
  std::vector<Vec2> crossing;  // centred positions, as after the conversion
  double transmitted = 0.0;
  for (const Contact& c : periodic.contacts) {
    if (c.shift_x == 0) continue;
    transmitted += c.force_on_j().x() * c.shift_x;
    for (std::uint32_t k : {c.i, c.j}) {
      double x = periodic.particles.x[k], y = periodic.particles.y[k];
      crossing.emplace_back(x - lx * std::floor(x / lx) - 0.5 * lx, y - ly * std::floor(y / ly) - 0.5 * ly);
    }
  }
  ASSERT_GT(crossing.size(), 10u);
  World w = periodic;
  const FlexibleBoundary b = convert_to_flexible(w, pp.pressure);
  const std::vector<ParticleRole> roles = particle_roles(w, b);
  for (const Vec2& q : crossing) {
    std::size_t found = w.particles.count();
    for (std::size_t k = 0; k < w.particles.count(); ++k)
      if ((Vec2(w.particles.x[k], w.particles.y[k]) - q).norm() < 1e-9) found = k;
    ASSERT_LT(found, w.particles.count()) << "a particle that touched across a side edge was removed";
    EXPECT_EQ(roles[found], ParticleRole::Side);
  }
  // The sides then hold what crossed the edges: reaction plus the membrane's horizontal load.
  apply_flexible_boundary(w, b);
  update_geometry(w);
  rebuild_pairs(w);
  collide(w);
  const SideReactions r = side_reactions(w, b);
  double membrane_left = 0.0;
  for (std::uint32_t k : b.left) membrane_left += w.particles.fx_ext[k];
  EXPECT_NEAR(r.force_left + membrane_left, std::abs(transmitted), 0.1 * std::abs(transmitted));
}
