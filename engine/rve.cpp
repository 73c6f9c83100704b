#include "rve.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "polygon.hpp"

namespace granbend {

const char* to_string(RveBoundary b) { return b == RveBoundary::ThroughCenters ? "through_centers" : "encompassing"; }

Rve define_rve(const World& world, const FlexibleBoundary& boundary) {
  const std::size_t n = world.particles.count();
  const Particles& p = world.particles;
  // Everything inside the flexible boundary's ring (Fig. 4b).
  std::vector<Vec2> ring;
  for (std::uint32_t k : boundary.chain) ring.emplace_back(p.x[k], p.y[k]);
  Rve rve;
  rve.member.assign(n, false);
  for (std::uint32_t k = 0; k < n; ++k) rve.member[k] = polygon_contains(ring, {p.x[k], p.y[k]});
  for (std::uint32_t k : boundary.chain) rve.member[k] = false;
  // Peripheral particles: the members that touch the outside (they receive the boundary forces
  // f^b of Eqs. 5-8); the rest carry load (interior) or nothing (rattlers).
  std::vector<bool> touched(n, false), loaded(n, false);
  for (const Contact& c : world.contacts) {
    touched[c.i] = touched[c.j] = true;
    if (rve.member[c.i] != rve.member[c.j]) loaded[rve.member[c.i] ? c.i : c.j] = true;
  }
  for (std::uint32_t k = 0; k < n; ++k) {
    if (!rve.member[k]) continue;
    if (loaded[k])
      rve.peripheral.push_back(k);
    else
      (touched[k] ? rve.interior : rve.rattlers).push_back(k);
  }
  // In order along the perimeter: by angle about the ring's centroid (the RVE is the assembly
  // less its outer layer, star-shaped about it), which makes the polygon simple.
  const Vec2 centre = polygon_moments(ring).centroid;
  auto angle = [&](std::uint32_t k) { return std::atan2(p.y[k] - centre.y(), p.x[k] - centre.x()); };
  std::stable_sort(rve.peripheral.begin(), rve.peripheral.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return angle(a) < angle(b); });
  if (rve.peripheral.size() < 3) throw std::runtime_error("define_rve: fewer than 3 members touch the outside");
  std::vector<Vec2> poly;
  for (std::uint32_t k : rve.peripheral) poly.emplace_back(p.x[k], p.y[k]);
  rve.origin = polygon_moments(poly).centroid;
  double size_sum = 0.0;
  std::size_t count = 0;
  for (std::uint32_t k = 0; k < n; ++k)
    if (rve.member[k]) {
      size_sum += p.size[k];
      ++count;
    }
  rve.mean_size = size_sum / static_cast<double>(count);
  // A and I22 are the RVE's at its definition: the polygons change when contacts with outside
  // particles open or close, and a modulus must not see that as a stress change.
  for (RveBoundary v : {RveBoundary::ThroughCenters, RveBoundary::Encompassing}) {
    const PolygonMoments m = polygon_moments(rve_polygon(world, rve, v));
    rve.area[static_cast<int>(v)] = m.area;
    // About the origin (the through-centres centroid): parallel-axis shift.
    rve.i22[static_cast<int>(v)] = m.iyy + m.area * m.centroid.y() * m.centroid.y();
  }
  return rve;
}

namespace {

Vec2 rel(const World& w, const Rve& r, std::uint32_t k) { return Vec2(w.particles.x[k], w.particles.y[k]) - r.origin; }

// e_3kl f_k x_l = f_1 x_2 - f_2 x_1 (= -(x cross f)).
inline double e3(const Vec2& f, const Vec2& x) { return f.x() * x.y() - f.y() * x.x(); }

// Boundary force terms: force f at x with moment m (about the particle centre).
void add_boundary(MacroStress& s, const Vec2& f, const Vec2& x, double m) {
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      s.sigma(j, i) += f[i] * x[j];                                          // Eq. (5)
      for (int k = 0; k < 2; ++k) s.sigma3[j][k][i] += 0.5 * f[i] * x[j] * x[k];  // Eq. (6)
    }
  for (int j = 0; j < 2; ++j) {
    s.couple[j] += m * x[j] - 0.5 * e3(f, x) * x[j];  // Eq. (7), boundary form
    s.torque[j] += m * x[j];                          // Eq. (8), boundary form
  }
}

// Contact terms: force f on p, branch l = x_q - x_p, J = x_q x_q - x_p x_p,
// contact location xc (no contact moments).
void add_contact(MacroStress& s, const Vec2& f, const Vec2& xp, const Vec2& xq, const Vec2& xc) {
  const Vec2 l = xq - xp;
  const Mat2 J = xq * xq.transpose() - xp * xp.transpose();
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      s.sigma(j, i) += f[i] * l[j];                                        // Eq. (5)
      for (int k = 0; k < 2; ++k) s.sigma3[j][k][i] += 0.5 * f[i] * J(j, k);  // Eq. (6)
    }
  for (int j = 0; j < 2; ++j) {
    // e_3kl f_k (1/2 J_lj - x_l l_j) and e_3kl f_k (J_lj - x_l l_j), Eqs. (7)-(8)
    const Vec2 half(0.5 * J(0, j) - xc.x() * l[j], 0.5 * J(1, j) - xc.y() * l[j]);
    const Vec2 full(J(0, j) - xc.x() * l[j], J(1, j) - xc.y() * l[j]);
    s.couple[j] += e3(f, half);
    s.torque[j] += e3(f, full);
  }
}

void scale(MacroStress& s, double v) {
  s.volume = v;
  s.sigma /= v;
  for (auto& a : s.sigma3)
    for (auto& b : a)
      for (double& c : b) c /= v;
  s.couple /= v;
  s.torque /= v;
}

double norm3(const double a[2][2][2]) {
  double s = 0.0;
  for (int j = 0; j < 2; ++j)
    for (int k = 0; k < 2; ++k)
      for (int i = 0; i < 2; ++i) s += a[j][k][i] * a[j][k][i];
  return std::sqrt(s);
}

}  // namespace

std::vector<Vec2> encompassing_polygon(const std::vector<Vec2>& chain, const std::vector<std::vector<Vec2>>& outside_points) {
  constexpr double kTwoPi = 6.283185307179586;
  std::vector<Vec2> poly;
  const std::size_t n = chain.size();
  std::vector<std::pair<double, Vec2>> keyed;
  for (std::size_t k = 0; k < n; ++k) {
    // Travelling the CCW chain, the outside lies on the right: around centre k the outer contacts
    // come CCW after the direction to the previous centre and before the direction to the next.
    const Vec2& p = chain[k];
    const Vec2 to_prev = chain[(k + n - 1) % n] - p;
    const double start = std::atan2(to_prev.y(), to_prev.x());
    keyed.clear();
    for (const Vec2& c : outside_points[k]) {
      double key = std::atan2(c.y() - p.y(), c.x() - p.x()) - start;
      while (key < 0.0) key += kTwoPi;
      while (key >= kTwoPi) key -= kTwoPi;
      keyed.emplace_back(key, c);
    }
    std::sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& kc : keyed) poly.push_back(kc.second);
  }
  return poly;
}

std::vector<Vec2> rve_polygon(const World& world, const Rve& rve, RveBoundary variant) {
  std::vector<Vec2> chain;
  chain.reserve(rve.peripheral.size());
  for (std::uint32_t k : rve.peripheral) chain.push_back(rel(world, rve, k));
  if (variant == RveBoundary::ThroughCenters) return chain;
  // The encompassing polygon runs through the contacts with outside particles in the order of
  // the peripheral chain (not by angle about the centroid, which fails for RVEs that are not
  // star-shaped about it).
  std::vector<std::uint32_t> slot(world.particles.count(), UINT32_MAX);
  for (std::size_t k = 0; k < rve.peripheral.size(); ++k) slot[rve.peripheral[k]] = static_cast<std::uint32_t>(k);
  std::vector<std::vector<Vec2>> outside(chain.size());
  for (const Contact& c : world.contacts) {
    if (rve.member[c.i] == rve.member[c.j]) continue;
    std::uint32_t in = rve.member[c.i] ? c.i : c.j;
    if (slot[in] == UINT32_MAX) {
      // An interior member reached by an outside particle (a chain link opened during a probe;
      // the RVE stays as defined): its point goes with the nearest peripheral centre.
      const Vec2 q = c.point - rve.origin;
      std::size_t best = 0;
      for (std::size_t k = 1; k < chain.size(); ++k)
        if ((chain[k] - q).squaredNorm() < (chain[best] - q).squaredNorm()) best = k;
      in = rve.peripheral[best];
    }
    outside[slot[in]].push_back(c.point - rve.origin);
  }
  return encompassing_polygon(chain, outside);
}

RveStress rve_stress(const World& world, const Rve& rve, RveBoundary variant) {
  RveStress out;
  MacroStress& b = out.boundary_sum;
  MacroStress& c = out.contact_sum;
  const Particles& p = world.particles;
  std::vector<Vec2> net_force(p.count(), Vec2::Zero());
  std::vector<double> net_moment(p.count(), 0.0);
  std::vector<bool> loaded(p.count(), false);  // members with contacts to the outside
  for (const Contact& k : world.contacts) {
    const bool mi = rve.member[k.i], mj = rve.member[k.j];
    if (!mi && !mj) continue;
    const Vec2 f_on_j = k.force_on_j();
    const Vec2 xc = k.point - rve.origin;
    if (mi && mj) {
      add_contact(c, -f_on_j, rel(world, rve, k.i), rel(world, rve, k.j), xc);  // f on p = i by q = j
      continue;
    }
    // A contact of a member with the outside.
    const std::uint32_t in = mi ? k.i : k.j;
    const Vec2 f = mi ? Vec2(-f_on_j) : f_on_j;  // force on the RVE particle
    const Vec2 xp = rel(world, rve, in);
    if (variant == RveBoundary::ThroughCenters) {
      loaded[in] = true;
      net_force[in] += f;
      net_moment[in] += cross(xc - xp, f);
    } else {
      add_boundary(b, f, xc, 0.0);
      add_contact(c, f, xp, xc, xc);  // branch from the peripheral centre to the contact point
    }
  }
  // Every member touched from outside carries its boundary force at its centre (usually a
  // peripheral particle; the identity of Eqs. 5-8 needs all of them).
  if (variant == RveBoundary::ThroughCenters)
    for (std::uint32_t k = 0; k < p.count(); ++k)
      if (loaded[k]) add_boundary(b, net_force[k], rel(world, rve, k), net_moment[k]);
  const double v = rve.area[static_cast<int>(variant)];
  if (!(v > 0.0)) throw std::runtime_error("rve_stress: the RVE boundary encloses no area");
  scale(b, v);
  scale(c, v);
  // Mismatch of the two sums, each relative to its own measure's boundary value, the
  // length-weighted ones at least to |sigma| times the members' mean size.
  double d3[2][2][2];
  for (int j = 0; j < 2; ++j)
    for (int k = 0; k < 2; ++k)
      for (int i = 0; i < 2; ++i) d3[j][k][i] = b.sigma3[j][k][i] - c.sigma3[j][k][i];
  const double s_scale = b.sigma.norm(), l_scale = s_scale * rve.mean_size;
  auto ratio = [](double diff, double scale) { return scale > 0.0 ? diff / scale : (diff > 0.0 ? 1.0 : 0.0); };
  out.mismatch_sigma = ratio((b.sigma - c.sigma).norm(), s_scale);
  out.mismatch_sigma3 = ratio(norm3(d3), std::max(norm3(b.sigma3), l_scale));
  out.mismatch_couple = ratio((b.couple - c.couple).norm(), std::max(b.couple.norm(), l_scale));
  out.mismatch_torque = ratio((b.torque - c.torque).norm(), std::max(b.torque.norm(), l_scale));
  return out;
}

double voigt_modulus(const World& world, const Rve& rve, RveBoundary variant) {
  const ContactLaw& law = world.params.law;
  double sum = 0.0;
  for (const Contact& c : world.contacts) {
    if (!rve.member[c.i] && !rve.member[c.j]) continue;
    const Vec2 n = c.normal, t = perp(c.normal);
    sum += c.branch.x() * c.branch.x() * (law.kn * n.x() * n.x() + law.kt * t.x() * t.x());  // affine d f_1 l_1 / d eps_11
  }
  return sum / (law.kn * rve.area[static_cast<int>(variant)]);
}

double RveStress::max_mismatch() const {
  return std::max({mismatch_sigma, mismatch_sigma3, mismatch_couple, mismatch_torque});
}

Configuration snapshot_configuration(const World& world) {
  return {world.particles.x, world.particles.y, world.particles.theta};
}

RveKinematics rve_kinematics(const Configuration& ref, const World& cur, const Rve& rve) {
  RveKinematics k;
  const Particles& p = cur.particles;
  auto u = [&](std::uint32_t m) { return Vec2(p.x[m] - ref.x[m], p.y[m] - ref.y[m]); };
  // Boundary average over the reference through-centres polygon:
  // integral of u_i,j dA = integral of u_i n_j ds (divergence theorem).
  const auto& chain = rve.peripheral;
  for (std::size_t e = 0; e < chain.size(); ++e) {
    const std::uint32_t a = chain[e], b = chain[(e + 1) % chain.size()];
    const Vec2 L(ref.x[b] - ref.x[a], ref.y[b] - ref.y[a]);
    const Vec2 n_len(L.y(), -L.x());  // outward normal times |L| for a CCW polygon
    k.displacement_gradient += 0.5 * (u(a) + u(b)) * n_len.transpose();
  }
  k.displacement_gradient /= rve.area[static_cast<int>(RveBoundary::ThroughCenters)];
  // Least-squares fits over all members, coordinates from the RVE origin:
  // u_1 = a + b_j x_j + 1/2 c_jk x_j x_k (so u_1,12 = c_12), theta = t0 + g_j x_j.
  std::vector<std::uint32_t> members = rve.peripheral;
  members.insert(members.end(), rve.interior.begin(), rve.interior.end());
  const auto m = static_cast<Eigen::Index>(members.size());
  Eigen::MatrixXd A(m, 6), R(m, 3);
  Eigen::VectorXd u1(m), th(m);
  double mean_rot = 0.0;
  for (Eigen::Index r = 0; r < m; ++r) {
    const std::uint32_t q = members[static_cast<std::size_t>(r)];
    const double x1 = ref.x[q] - rve.origin.x(), x2 = ref.y[q] - rve.origin.y();
    A.row(r) << 1.0, x1, x2, 0.5 * x1 * x1, x1 * x2, 0.5 * x2 * x2;
    R.row(r) << 1.0, x1, x2;
    u1(r) = p.x[q] - ref.x[q];
    th(r) = p.theta[q] - ref.theta[q];
    mean_rot += th(r);
  }
  const Eigen::VectorXd cu = A.colPivHouseholderQr().solve(u1);
  const Eigen::VectorXd ct = R.colPivHouseholderQr().solve(th);
  k.psi_112 = cu(4);
  k.theta_31 = ct(1);
  k.theta_32 = ct(2);
  k.rotation = mean_rot / static_cast<double>(m);
  return k;
}

}  // namespace granbend
