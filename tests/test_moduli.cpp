// The paper's moduli (Eqs. 9-12) on regular hexagonal lattices with kn != 1 and kt != kn, against
// an independent reference: the lattice's linear-elastic response (physics.md: lambda =
// (sqrt3/4)(kn - kt), mu = (sqrt3/4)(kn + kt), E = 2 sqrt3 kn (kn + kt) / (3 kn + kt),
// nu = (kn - kt) / (3 kn + kt)) is affine for uniaxial stress and the Euler-Bernoulli field for
// bending (u1 = psi x1 x2, u2 = -psi (x1^2 + nu x2^2) / 2, particle rotations -psi x1), which is an
// exact equilibrium of the infinite lattice (the discrete sums of a linear strain field over the
// six contact directions reproduce the continuum's balance). Each contact's force increment
// follows from the relative displacement of the two surfaces (kn along the normal, kt along the
// tangent, and the pre-stress force turning with the normal); the increments of the RVE's boundary
// sums of Eqs. 5-8 of those forces (with the pre-stress forces moving with their points), over the
// RVE's own boundary contacts, are the reference for both RVE variants.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "engine/packing.hpp"
#include "engine/polygon.hpp"
#include "engine/probe.hpp"
#include "engine/stress.hpp"

using namespace granbend;

namespace {

struct Lattice {
  double kn, kt;
  double E() const { return 2.0 * std::sqrt(3.0) * kn * (kn + kt) / (3.0 * kn + kt); }
  double nu() const { return (kn - kt) / (3.0 * kn + kt); }
};

// Incremental boundary sums (Eqs. 5-8, boundary form) of a prescribed displacement and rotation
// field u(x), theta(x) over the RVE's contacts with outside particles, positions from the RVE's
// origin.
struct Sums {
  double s11 = 0, s22 = 0, s121 = 0, t13 = 0, mu13 = 0;
  double t13_parts = 0;  // sum of |m x_1|: the size of the terms that cancel in T_13
};
using Field = std::function<Vec2(const Vec2&)>;
using Rotation = std::function<double(const Vec2&)>;

// The fields are the probe's, about the boundary's origin `field_origin` (Eqs. 1-2); the sums are
// about the RVE's origin.
Sums reference_sums(const World& w, const Rve& rve, RveBoundary variant, const Lattice& lat, const Field& u_field,
                    const Rotation& theta_field, const Vec2& field_origin) {
  const Vec2 shift = rve.origin - field_origin;
  auto u = [&](const Vec2& x) { return u_field(x + shift); };
  auto theta = [&](const Vec2& x) { return theta_field(x + shift); };
  const Particles& p = w.particles;
  std::vector<Vec2> force(p.count(), Vec2::Zero()), force0(p.count(), Vec2::Zero());
  std::vector<double> moment(p.count(), 0.0);
  std::vector<bool> loaded(p.count(), false);
  Sums s;
  // The increment of f x (and m x) about the pre-stressed state: df x + f0 dx.
  auto add = [&](const Vec2& f0, const Vec2& df, const Vec2& x, const Vec2& dx, double dm) {
    s.s11 += df.x() * x.x() + f0.x() * dx.x();
    s.s22 += df.y() * x.y() + f0.y() * dx.y();
    s.s121 += 0.5 * (df.x() * x.x() * x.y() + f0.x() * (dx.x() * x.y() + x.x() * dx.y()));
    s.t13 += dm * x.x();  // m0 = 0: disks, no moments in the pre-stress
    s.t13_parts += std::abs(dm * x.x());
    s.mu13 += dm * x.x() - 0.5 * (df.x() * x.y() - df.y() * x.x()) * x.x() -
              0.5 * (f0.x() * dx.y() - f0.y() * dx.x()) * x.x() - 0.5 * (f0.x() * x.y() - f0.y() * x.x()) * dx.x();
  };
  for (const Contact& c : w.contacts) {
    if (rve.member[c.i] == rve.member[c.j]) continue;
    const std::uint32_t in = rve.member[c.i] ? c.i : c.j;
    const Vec2 xp = Vec2(p.x[in], p.y[in]) - rve.origin;
    const Vec2 xq = xp + (in == c.i ? c.branch : Vec2(-c.branch));
    const Vec2 xc = c.point - rve.origin;  // open space: no periodic images
    const Vec2 n = (xq - xp).normalized(), t = perp(n);
    const double rp = (xc - xp).norm(), rq = (xc - xq).norm(), len = (xq - xp).norm();
    const Vec2 du = u(xq) - u(xp);
    const double slip = t.dot(du) - rp * theta(xp) - rq * theta(xq);
    const Vec2 f0 = in == c.i ? Vec2(-c.force_on_j()) : c.force_on_j();  // on the member
    const double fn0 = c.fn;
    // The springs (kn along the normal, kt along the tangent), and the pre-stress turning with the
    // normal (the geometric stiffness fn0 / |l|).
    const Vec2 df = lat.kn * n.dot(du) * n + lat.kt * slip * t - fn0 * t.dot(du) / len * t;
    const Vec2 dxc = 0.5 * (u(xp) + u(xq));  // the contact point moves with the pair
    if (variant == RveBoundary::ThroughCenters) {
      force[in] += df;
      force0[in] += f0;
      moment[in] += cross(xc - xp, df) + cross(dxc - u(xp), f0);
      loaded[in] = true;
    } else {
      add(f0, df, xc, dxc, 0.0);
    }
  }
  for (std::size_t k = 0; k < p.count(); ++k)
    if (loaded[k]) {
      const Vec2 x = Vec2(p.x[k], p.y[k]) - rve.origin;
      add(force0[k], force[k], x, u(x), moment[k]);
    }
  const double v = rve.area[static_cast<int>(variant)];
  s.s11 /= v;
  s.s22 /= v;
  s.s121 /= v;
  s.t13 /= v;
  s.mu13 /= v;
  s.t13_parts /= v;
  return s;
}

struct LatticeRve {
  Lattice lat;
  World world;
  PreparedState state;
};

// The lattice mirrored across the diagonal (x <-> y, the cell's sides exchanged): its rows run
// vertically, the other orientation of the hexagonal lattice to the sample's axes.
World transposed(World w) {
  std::swap(w.particles.x, w.particles.y);
  std::swap(w.cell.lx, w.cell.ly);
  w.pair_list.valid = false;
  return w;
}

LatticeRve lattice_rve(const Lattice& lat, ProbeStyle style, double overlap, bool rows_vertical = false) {
  WorldParams params;
  params.law.kn = lat.kn;
  params.law.kt = lat.kt;
  params.law.mu = 100.0;  // nothing slides (physics.md: the 60-degree contacts would at mu = 0.5)
  World lattice = make_hex_lattice(20, 18, 1.0, overlap, params);
  LatticeRve l{lat, rows_vertical ? transposed(std::move(lattice)) : std::move(lattice), {}};
  step(l.world);
  const double p0 = pressure(cell_stress(l.world));
  ProbeParams prm;
  prm.style = style;
  prm.strain_rate = 1e-5;
  RelaxCriterion relax;
  relax.force_ratio = relax.moment_ratio = 1e-6;
  l.state = prepare_probe_state(l.world, p0, prm, relax);
  return l;
}

// The reference moduli of one RVE variant (Eqs. 9-12 on the reference sums): K_eps for uniaxial
// stress (d eps_11 = e, d eps_22 = -nu e), K_psi, K_theta, K_mu for the bending field.
struct Reference {
  double k_eps, s22_over_s11, k_psi, k_theta, k_mu;
  double k_theta_parts;  // the through-centres boundary moments' K_theta, term by term in magnitude
};
Reference reference_moduli(const World& w, const Rve& rve, RveBoundary v, const Lattice& lat, const Vec2& field_origin) {
  const double nu = lat.nu(), a_over_i = rve.area[static_cast<int>(v)] / rve.i22[static_cast<int>(v)];
  const Sums axial = reference_sums(
      w, rve, v, lat, [&](const Vec2& x) { return Vec2(x.x(), -nu * x.y()); }, [](const Vec2&) { return 0.0; }, field_origin);
  const Sums bend = reference_sums(
      w, rve, v, lat, [&](const Vec2& x) { return Vec2(x.x() * x.y(), -0.5 * (x.x() * x.x() + nu * x.y() * x.y())); },
      [](const Vec2& x) { return -x.x(); }, field_origin);  // psi = 1, theta_3,1 = -1
  return {axial.s11 / lat.kn, axial.s22 / axial.s11, 2.0 / lat.kn * bend.s121 * a_over_i, bend.t13 / -1.0 * a_over_i / lat.kn,
          bend.mu13 / -1.0 * a_over_i / lat.kn, bend.t13_parts * a_over_i / lat.kn};
}

// The probes of one style on the lattice's RVE, checked against the reference for both variants and
// both strain measures: `tol` relative on K_eps, K_psi and K_mu, `strain_tol` on the measured over
// imposed strain and rotation gradients.
struct ProbeCase {
  Lattice lat;
  ProbeStyle style;
  double overlap, increment, transits, tol, strain_tol, theta_tol;
};

void check_probes(const ProbeCase& pc) {
  const Lattice& lat = pc.lat;
  LatticeRve l = lattice_rve(lat, pc.style, pc.overlap);
  const Rve& rve = l.state.rve;
  ProbeParams prm;
  prm.style = pc.style;
  prm.strain_rate = 1e-5;
  prm.strain_increment = pc.increment;
  prm.transient_transits = pc.transits;
  prm.relax.force_ratio = prm.relax.moment_ratio = 1e-7;
  auto probe = [&](ProbeKind kind) {
    World w = l.world;
    FlexibleBoundary b = l.state.boundary;
    return run_probe(w, b, rve, kind, prm);
  };
  const ProbeResult load = probe(ProbeKind::Compression), unload = probe(ProbeKind::Extension), bend = probe(ProbeKind::Bending);
  // The imposed deformation is the RVE's (an affine lattice): measured over imposed is 1.
  for (const ProbeResult* r : {&load, &unload, &bend}) EXPECT_NEAR(r->strain_ratio, 1.0, pc.strain_tol) << to_string(r->kind);
  EXPECT_NEAR(bend.rotation_ratio, 1.0, pc.strain_tol);  // theta_3,1 = -psi (Eq. 2)
  EXPECT_LT(load.d_eps, 0.0);  // compression shortens, extension lengthens
  EXPECT_GT(unload.d_eps, 0.0);
  for (RveBoundary v : {RveBoundary::ThroughCenters, RveBoundary::Encompassing}) {
    SCOPED_TRACE(to_string(v));
    const int iv = static_cast<int>(v);
    const Reference ref = reference_moduli(l.world, rve, v, lat, l.state.boundary.origin);
    std::printf("%s %s kn %.2f kt %.2f: K_eps %.5f %.5f / %.5f %.5f ref %.5f | K_psi %.5f %.5f ref %.5f | K_mu %.5f %.5f ref %.5f | "
                "K_theta %.2e %.2e ref %.2e of %.2e | strain %.4f %.4f %.4f rot %.4f\n",
                to_string(pc.style), to_string(v), lat.kn, lat.kt, load.k_eps[iv].imposed, load.k_eps[iv].measured,
                unload.k_eps[iv].imposed, unload.k_eps[iv].measured, ref.k_eps, bend.k_psi[iv].imposed, bend.k_psi[iv].measured,
                ref.k_psi, bend.k_mu[iv].imposed, bend.k_mu[iv].measured, ref.k_mu, bend.k_theta[iv].imposed,
                bend.k_theta[iv].measured, ref.k_theta, ref.k_theta_parts, load.strain_ratio, unload.strain_ratio,
                bend.strain_ratio, bend.rotation_ratio);
    for (const ProbeResult* r : {&load, &unload}) {
      EXPECT_NEAR(r->k_eps[iv].imposed, ref.k_eps, pc.tol * ref.k_eps) << to_string(r->kind);
      EXPECT_NEAR(r->k_eps[iv].measured, ref.k_eps, pc.tol * ref.k_eps) << to_string(r->kind);
      // With the measured strain (Eq. 9): the imposed modulus over the measured/imposed strain ratio,
      // exactly for a relaxed probe (one increment), for the continued least-squares slopes up to
      // the fit's scatter (measured 6.2e-8).
      EXPECT_NEAR(r->k_eps[iv].measured * r->strain_ratio, r->k_eps[iv].imposed, 6e-7 * r->k_eps[iv].imposed);
    }
    // The same for K_psi (Eq. 10; continued: measured 6.8e-6).
    EXPECT_NEAR(bend.k_psi[iv].measured * bend.strain_ratio, bend.k_psi[iv].imposed, 7e-5 * bend.k_psi[iv].imposed);
    EXPECT_NEAR(bend.k_psi[iv].imposed, ref.k_psi, pc.tol * ref.k_psi);
    EXPECT_NEAR(bend.k_psi[iv].measured, ref.k_psi, pc.tol * ref.k_psi);
    // From the contact sums (engine/probe.hpp) the lattice gives the same moduli.
    for (const ProbeResult* r : {&load, &unload}) {
      EXPECT_NEAR(r->k_eps_contact[iv].imposed, ref.k_eps, pc.tol * ref.k_eps) << to_string(r->kind) << ", contact sums";
      EXPECT_NEAR(r->k_eps_contact[iv].measured, ref.k_eps, pc.tol * ref.k_eps) << to_string(r->kind) << ", contact sums";
    }
    EXPECT_NEAR(bend.k_psi_contact[iv].imposed, ref.k_psi, pc.tol * ref.k_psi) << "contact sums";
    EXPECT_NEAR(bend.k_psi_contact[iv].measured, ref.k_psi, pc.tol * ref.k_psi) << "contact sums";
    std::printf("  contact sums: K_eps %.5f %.5f K_psi %.5f\n", load.k_eps_contact[iv].imposed, unload.k_eps_contact[iv].imposed,
                bend.k_psi_contact[iv].imposed);
    // K_mu is not K_theta in 2D (docs/reproduction.md): the force term of Eq. 7 gives about K_psi / 2.
    EXPECT_NEAR(bend.k_mu[iv].imposed, ref.k_mu, pc.tol * ref.k_mu);
    EXPECT_NEAR(bend.k_mu[iv].measured, ref.k_mu, pc.tol * ref.k_mu);
    // The reference's sigma_22 stays ~0 under uniaxial stress (nu is the lattice's; the pre-stress
    // shifts it by O(overlap / D)).
    EXPECT_LT(std::abs(ref.s22_over_s11), 2.0 * pc.overlap);
    if (v == RveBoundary::Encompassing && pc.style == ProbeStyle::Relaxed) {
      // The continuum: the encompassing polygon runs through the outer contact points, which bound
      // the members' lattice cells on average (the cells' zigzag edges cut the polygon's edges in
      // equal areas), so its K_eps and K_psi are E/k up to the discreteness of the boundary, of
      // relative order (D / H)^2 for an RVE of height H (4.6e-3 here); measured -4.9e-4, -3.8e-4.
      const double h = 2.0 * rve_half_height(l.world, rve), size = (1.0 / h) * (1.0 / h);
      EXPECT_NEAR(load.k_eps[iv].imposed, lat.E() / lat.kn, size * lat.E() / lat.kn);
      EXPECT_NEAR(bend.k_psi[iv].imposed, lat.E() / lat.kn, size * lat.E() / lat.kn);
    }
    if (v != RveBoundary::ThroughCenters) continue;
    // K_theta (Eq. 11): the lattice's boundary moments at the sides and at the corners cancel (the
    // contact-sum form of T_13 vanishes: disks rotate with the continuum), so its value is 0 against
    // terms of size k_theta_parts; what the probe gets is its error, a few percent of those terms.
    EXPECT_LT(std::abs(ref.k_theta), 1e-3 * ref.k_theta_parts);
    EXPECT_LT(std::abs(bend.k_theta[iv].imposed), pc.theta_tol * ref.k_theta_parts);
    // Eq. 11 with the imposed measure takes theta_3,1 = -psi (Eq. 2): the particles' fitted rotation
    // gradient says the same, so the imposed and the measured K_theta agree in sign and size.
    EXPECT_NEAR(bend.k_theta[iv].imposed, bend.k_theta[iv].measured * bend.rotation_ratio,
                pc.strain_tol * std::abs(bend.k_theta[iv].imposed));
  }
}

}  // namespace

TEST(LatticeModuli, RelaxedProbesMatchTheLatticeResponse) {
  // kn = 2, kt / kn = 1/4 (E/k = 1.3323, nu = 0.2308), probes of 2e-4 from a pre-compression of
  // overlap 5e-4 D. Measured against the reference (both variants, imposed and measured): K_eps
  // <= 4.7e-4, K_psi <= 7.4e-4, K_mu <= 4.8e-4 relative (the probe's second-order terms, of the
  // size of the strain increment); tolerance 3e-3. Strain and rotation ratios within 3e-4 of 1;
  // tolerance 2e-3. K_theta (through centres) 1.29e-5 against terms of 3.6e-3: 0.36 %, tolerance 1 %.
  check_probes({{2.0, 0.5}, ProbeStyle::Relaxed, 5e-4, 2e-4, 3.0, 3e-3, 2e-3, 1e-2});
}

TEST(LatticeModuli, ContinuedProbesMatchTheLatticeResponse) {
  // kn = 2, kt / kn = 1.6 (nu = -0.13), continued at 1e-5 from rest over a window of 5e-4 after
  // eight wave transits of the RVE (with the default three, the start's flexural oscillation is
  // still there: K_psi 3.7 % low). Measured: K_eps -2.8e-3 (loading) and +3.7e-3 (unloading: the
  // damping's drag), K_psi <= -5.6e-3, K_mu <= 4.4e-3; tolerance 1.5e-2. Strain and rotation
  // ratios within 5.8e-3 of 1; tolerance 1.5e-2. K_theta (through centres) 3.1e-4 against terms of
  // 1.6e-2: 1.9 %, tolerance 5 %.
  check_probes({{2.0, 3.2}, ProbeStyle::Continued, 4e-3, 5e-4, 8.0, 1.5e-2, 1.5e-2, 5e-2});
}

TEST(LatticeModuli, MembraneCarriesThePressureOverTheChain) {
  // The lattice pre-compressed isotropically (overlap delta: every contact carries kn delta, the
  // cell's stress -p0 I with p0 = sqrt3 kn delta / a for the spacing a), converted with the
  // membrane at p0 and relaxed. The membrane presses p0 times the length of the chain between the
  // sides' ends on the top and on the bottom (Section 2: a uniform pressure on the links between
  // neighbouring peripheral centres), to round-off.
  const Lattice lat{2.0, 0.5};
  const double overlap = 5e-4, a = 1.0 - overlap;
  LatticeRve l = lattice_rve(lat, ProbeStyle::Relaxed, overlap);
  const double p0 = std::sqrt(3.0) * lat.kn * overlap / a;
  World w = l.world;
  const FlexibleBoundary& b = l.state.boundary;
  apply_flexible_boundary(w, b);
  const Particles& p = w.particles;
  auto end_x = [&](const std::vector<std::uint32_t>& side, bool top) {
    std::uint32_t k = side[0];
    for (std::uint32_t q : side)
      if (top ? p.y[q] > p.y[k] : p.y[q] < p.y[k]) k = q;
    return p.x[k];
  };
  // Above the origin: the top's strips, -p0 times the span between the sides' top ends, and the
  // upper side particles' shares of the sides' closing loads, p0 times the x-offset of each side's
  // ends in equal shares over its particles (flexible_boundary.hpp); below, the same mirrored.
  const double oy = b.origin.y();
  auto upper_share = [&](const std::vector<std::uint32_t>& side, double force) {
    double up = 0.0;
    for (std::uint32_t k : side) up += p.y[k] > oy;
    return force * up / static_cast<double>(side.size());
  };
  const double x_tl = end_x(b.left, true), x_tr = end_x(b.right, true), x_bl = end_x(b.left, false), x_br = end_x(b.right, false);
  const double shares_up = upper_share(b.right, p0 * (x_tr - x_br)) + upper_share(b.left, p0 * (x_bl - x_tl));
  const double shares_all = p0 * (x_tr - x_br) + p0 * (x_bl - x_tl);
  double top = 0.0, total = 0.0;
  for (std::size_t k = 0; k < p.count(); ++k) {
    if (p.y[k] > oy) top += p.fy_ext[k];
    total += p.fy_ext[k];
  }
  EXPECT_NEAR(top, -p0 * (x_tr - x_tl) + shares_up, 1e-11 * p0 * (x_tr - x_tl));  // measured 1.1e-12 relative (the strips)
  EXPECT_NEAR(total - top, p0 * (x_br - x_bl) + shares_all - shares_up, 1e-11 * p0 * (x_br - x_bl));
  EXPECT_NEAR(total, 0.0, 1e-16);  // the sides close the loads
  // Inside, the RVE's stress is the pre-stress -p0 I, short by the part of the sample's width the
  // membrane does not press (from the sides' end centres outwards: at most a / W of it, W the
  // sample's width, 5.6 % here). Measured sigma_22 -2.3 % and sigma_11 -0.6 % (encompassing),
  // +1.0 % and +4.2 % through the centres (whose polygon leaves out the outer half-row).
  const double slack = a / (x_tr - x_tl + a);
  for (RveBoundary v : {RveBoundary::ThroughCenters, RveBoundary::Encompassing}) {
    SCOPED_TRACE(to_string(v));
    const Mat2 s = rve_stress(l.world, l.state.rve, v).boundary_sum.sigma;
    std::printf("%s: sigma_11 / -p0 %.4f, sigma_22 / -p0 %.4f (slack %.4f)\n", to_string(v), -s(0, 0) / p0, -s(1, 1) / p0, slack);
    EXPECT_NEAR(-s(1, 1) / p0, 1.0, slack);
    EXPECT_NEAR(-s(0, 0) / p0, 1.0, slack);
  }
}

TEST(LatticeModuli, I22IsTheSecondMomentAboutTheRveOrigin) {
  // I22 of Eqs. 10-12, for both polygons, about the RVE's origin (the through-centres centroid):
  // Green's theorem, (1/12) sum (y_k^2 + y_k y_k+1 + y_k+1^2)(x_k y_k+1 - x_k+1 y_k) over the polygon
  // in coordinates from the origin.
  LatticeRve l = lattice_rve({2.0, 0.5}, ProbeStyle::Relaxed, 5e-4);
  const Rve& rve = l.state.rve;
  for (RveBoundary v : {RveBoundary::ThroughCenters, RveBoundary::Encompassing}) {
    const std::vector<Vec2> poly = rve_polygon(l.world, rve, v);
    double i22 = 0.0, area = 0.0;
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const Vec2 &q0 = poly[k], &q1 = poly[(k + 1) % poly.size()];
      i22 += (q0.y() * q0.y() + q0.y() * q1.y() + q1.y() * q1.y()) * cross(q0, q1) / 12.0;
      area += 0.5 * cross(q0, q1);
    }
    EXPECT_NEAR(rve.i22[static_cast<int>(v)], i22, 1e-13 * i22) << to_string(v);
    EXPECT_NEAR(rve.area[static_cast<int>(v)], area, 1e-13 * area) << to_string(v);
  }
}

TEST(LatticeModuli, KthetaOfAnAsymmetricRve) {
  // K_theta (Eq. 11) needs a region without mirror symmetry to be non-zero in a lattice: the
  // contact-sum form of T_13 is -(1/V) sum_c x_c1 |l| f_t over the tangential forces, which the
  // bending field makes proportional to x_c2 with opposite signs on the 60 and 120 degree contacts,
  // so it sums x1 x2 over the two families, 0 for the sample's symmetric RVE. A scalene triangle of
  // the lattice (the RVE of a ring of three particles) gives a non-zero torque stress; its
  // reference is the lattice response summed over that RVE's boundary as above.
  const Lattice lat{2.0, 0.5};
  LatticeRve l = lattice_rve(lat, ProbeStyle::Relaxed, 5e-4);
  const Particles& p = l.world.particles;
  auto nearest = [&](Vec2 q) {
    q += l.state.rve.origin;
    std::uint32_t best = 0;
    for (std::uint32_t k = 0; k < p.count(); ++k)
      if ((Vec2(p.x[k], p.y[k]) - q).norm() < (Vec2(p.x[best], p.y[best]) - q).norm()) best = k;
    return best;
  };
  FlexibleBoundary triangle;
  triangle.chain = {nearest({-6.0, -5.5}), nearest({6.5, -3.0}), nearest({-1.0, 6.0})};  // CCW
  const Rve rve = define_rve(l.world, triangle);
  ASSERT_GT(rve.members(), 40u);
  ProbeParams prm;
  prm.strain_increment = 2e-4;
  prm.relax.force_ratio = prm.relax.moment_ratio = 1e-7;
  World w = l.world;
  FlexibleBoundary b = l.state.boundary;
  const ProbeResult r = run_probe(w, b, rve, ProbeKind::Bending, prm);
  const int tc = static_cast<int>(RveBoundary::ThroughCenters);
  const Reference ref = reference_moduli(l.world, rve, RveBoundary::ThroughCenters, lat, l.state.boundary.origin);
  // Measured: K_theta 6e-5 (imposed) and 2.9e-4 (measured) off the reference -0.01958, K_psi 2.4e-3,
  // K_mu 6e-4 (relative).
  EXPECT_GT(std::abs(ref.k_theta), 0.3 * ref.k_theta_parts);  // not a cancellation: a torque stress
  EXPECT_NEAR(r.k_theta[tc].imposed, ref.k_theta, 2e-3 * std::abs(ref.k_theta));
  EXPECT_NEAR(r.k_theta[tc].measured, ref.k_theta, 2e-3 * std::abs(ref.k_theta));
  EXPECT_NEAR(r.k_psi[tc].imposed, ref.k_psi, 5e-3 * ref.k_psi);
  EXPECT_NEAR(r.k_mu[tc].imposed, ref.k_mu, 3e-3 * ref.k_mu);
}

TEST(LatticeModuli, StiffnessProbesConvergeToTheLatticeResponse) {
  // The stiffness probes (engine/stiffness.hpp) of the relaxed lattice RVE against the same
  // reference as the pressure goes to zero, kt / kn = 1 and 1/2 (kn = 2), both orientations of the
  // lattice, both variants. The tangent carries no second-order terms of a finite increment; what
  // is left is the pre-stress's, O(overlap / D), and it vanishes with the pressure: measured (rows
  // horizontal) at overlaps 1e-4 / 1e-5 / 1e-6, K_eps -1.6e-5 / -1.6e-6 / -1.7e-7 (kt/kn = 1/2; 3e-6
  // / 3e-7 / 2e-8 at 1), K_psi -1.1e-4 / -1.1e-5 / -1.1e-6, K_mu 9.1e-5 / 9.1e-6 / 9.1e-7, K_theta
  // (through centres) 5.0e-4 / 5.0e-5 / 5.0e-6 of its terms: linear in the overlap, 1e-6 at 1e-6.
  // Tolerances: twice the largest coefficient times the overlap.
  for (bool vertical : {false, true}) {
    for (double ratio : {1.0, 0.5}) {
      const Lattice lat{2.0, 2.0 * ratio};
      for (double overlap : {1e-4, 1e-6}) {
        LatticeRve l = lattice_rve(lat, ProbeStyle::Relaxed, overlap, vertical);
        const Rve& rve = l.state.rve;
        ProbeParams prm;
        const ProbeResult load = run_stiffness_probe(l.world, l.state.boundary, rve, ProbeKind::Compression, prm);
        const ProbeResult bend = run_stiffness_probe(l.world, l.state.boundary, rve, ProbeKind::Bending, prm);
        if (vertical && ratio != 1.0) {
          // Rows vertical with nu != 0: the zigzag top and bottom under the strip membrane do not take
          // the affine Poisson contraction, and the moduli lie 9e-4 (K_eps) off the affine reference
          // at every pressure; the relaxed dynamic probes (increment 1e-6, force ratio 1e-9) do the
          // same, so there they are the reference: measured K_eps +1.3e-6, K_psi -1.7e-5 at 1e-4.
          if (overlap < 1e-5) continue;  // the dynamic relaxation is not tight enough at 1e-6
          ProbeParams d;
          d.style = ProbeStyle::Relaxed;
          d.strain_increment = 1e-6;
          d.relax.force_ratio = d.relax.moment_ratio = 1e-9;
          World w = l.world, w2 = l.world;
          FlexibleBoundary b = l.state.boundary, b2 = l.state.boundary;
          const ProbeResult dl = run_probe(w, b, rve, ProbeKind::Compression, d);
          const ProbeResult db = run_probe(w2, b2, rve, ProbeKind::Bending, d);
          for (int iv = 0; iv < 2; ++iv) {
            EXPECT_NEAR(load.k_eps[iv].imposed, dl.k_eps[iv].imposed, 1e-5 * dl.k_eps[iv].imposed);
            EXPECT_NEAR(bend.k_psi[iv].imposed, db.k_psi[iv].imposed, 1e-4 * db.k_psi[iv].imposed);
          }
          continue;
        }
        for (RveBoundary v : {RveBoundary::ThroughCenters, RveBoundary::Encompassing}) {
          SCOPED_TRACE(std::string(vertical ? "rows vertical " : "rows horizontal ") + to_string(v) + " kt/kn " +
                       std::to_string(ratio) + " overlap " + std::to_string(overlap));
          const int iv = static_cast<int>(v);
          const Reference ref = reference_moduli(l.world, rve, v, lat, l.state.boundary.origin);
          const double e_eps = load.k_eps[iv].imposed / ref.k_eps - 1.0, e_psi = bend.k_psi[iv].imposed / ref.k_psi - 1.0;
          const double e_mu = bend.k_mu[iv].imposed / ref.k_mu - 1.0;
          std::printf("stiffness %s kt/kn %.1f overlap %.0e %s: K_eps %+.2e K_psi %+.2e K_mu %+.2e K_theta %.2e (of %.2e)\n",
                      vertical ? "vertical" : "horizontal", ratio, overlap, to_string(v), e_eps, e_psi, e_mu,
                      bend.k_theta[iv].imposed, ref.k_theta_parts);
          EXPECT_LT(std::abs(e_eps), 0.4 * overlap);
          EXPECT_LT(std::abs(e_psi), 2.5 * overlap);
          EXPECT_LT(std::abs(e_mu), 2.0 * overlap);
          if (v == RveBoundary::ThroughCenters) EXPECT_LT(std::abs(bend.k_theta[iv].imposed), 10.0 * overlap * ref.k_theta_parts);
        }
      }
    }
  }
}
