// The tangent stiffness of a contact network and its solution with an active set of
// sliding contacts (stiffness.hpp).
#include "stiffness.hpp"

#include <Eigen/Sparse>
#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <Eigen/KLUSupport>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <tuple>
#include <stdexcept>

namespace granbend {

namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;
using Triplet = Eigen::Triplet<double>;

// One contact's geometry: the two circles that touch (centres of curvature C fixed in their
// bodies, radii rho), the lever arms, the forces. The engine's contact (collide.cpp) lies on the
// line C_i C_j, n = (C_j - C_i) / |C_j - C_i|, at the point C_i + (rho_i - overlap / 2) n.
struct ContactGeometry {
  std::uint32_t i = 0, j = 0;
  Vec2 n = Vec2::Zero(), t = Vec2::Zero();
  Vec2 a_i = Vec2::Zero(), a_j = Vec2::Zero();  // C - x (j through its image)
  Vec2 r_i = Vec2::Zero(), r_j = Vec2::Zero();  // contact point - x
  double rho_i = 0.0, overlap = 0.0, length = 0.0;  // length = |C_j - C_i|
  double fn = 0.0, ft = 0.0;
  bool at_limit = false;  // |f_t| = mu f_n: a candidate for sliding
  double s = 0.0;         // sign of f_t
};

// The circle of particle k whose arc holds the contact point (at rho - overlap / 2 from its centre
// along -side n): C - x and rho. `shift` takes particle k to the frame of the contact's point.
std::pair<Vec2, double> touching_circle(const World& world, std::uint32_t k, const Vec2& shift, const Vec2& point,
                                        const Vec2& n_out, double overlap) {
  const Particles& p = world.particles;
  const Circles& c = world.circles;
  const Vec2 x(p.x[k], p.y[k]);
  double best = 1e300;
  std::pair<Vec2, double> out{Vec2::Zero(), p.bound_radius[k]};
  for (std::uint32_t m = p.circle_begin[k]; m < p.circle_begin[k] + p.circle_count[k]; ++m) {
    const Vec2 a(c.wx[m] - x.x(), c.wy[m] - x.y());
    const double rho = c.radius[m];
    const double miss = (x + shift + a + (rho - 0.5 * overlap) * n_out - point).norm();
    if (miss < best) {
      best = miss;
      out = {a, rho};
    }
  }
  return out;
}

ContactGeometry contact_geometry(const World& world, const Contact& c) {
  const Particles& p = world.particles;
  ContactGeometry g;
  g.i = c.i;
  g.j = c.j;
  g.n = c.normal;
  g.t = perp(c.normal);
  const Vec2 xi(p.x[c.i], p.y[c.i]);
  const Vec2 xj = xi + c.branch;  // j's image
  g.r_i = c.point - xi;
  g.r_j = c.point - xj;
  const auto [ai, rho_i] = touching_circle(world, c.i, Vec2::Zero(), c.point, g.n, c.overlap);
  const auto [aj, rho_j] = touching_circle(world, c.j, xj - Vec2(p.x[c.j], p.y[c.j]), c.point, -g.n, c.overlap);
  g.a_i = ai;
  g.a_j = aj;
  g.rho_i = rho_i;
  g.overlap = c.overlap;
  g.length = rho_i + rho_j - c.overlap;
  g.fn = c.fn;
  g.ft = c.ft;
  const double mu = world.params.law.mu;
  // A contact the engine capped at its last evaluation (Contact::sliding), or one at |f_t| = mu f_n
  // up to round-off. The flag matters: after a damped relaxation a capped contact's f_n carries the
  // last step's dashpot, so |f_t| / mu f_n can sit 1e-5 below 1 (seen: two side particles of a
  // 256-circle state resting on such a contact slid in every dynamic probe while the tangent held).
  g.at_limit = c.fn > 0.0 && (c.sliding || std::abs(c.ft) >= mu * c.fn * (1.0 - 1e-9));
  g.s = c.ft >= 0.0 ? 1.0 : -1.0;
  return g;
}

// The first-order change of one contact under the pair's displacement dq = (du_i, dtheta_i,
// du_j, dtheta_j).
struct ContactChange {
  double dfn = 0.0, dft = 0.0, dft_trial = 0.0, dphi = 0.0;
  Vec2 dpoint = Vec2::Zero();
  double dg[6] = {};  // dG = (-dF, dtau_i, dF, dtau_j)
};

ContactChange contact_change(const ContactGeometry& g, const ContactLaw& law, bool sliding, bool geometric,
                             const double dq[6]) {
  ContactChange out;
  const Vec2 dui(dq[0], dq[1]), duj(dq[3], dq[4]);
  const double dti = dq[2], dtj = dq[5];
  // Relative displacement of the two material points at the contact point: the springs' stretch.
  const Vec2 delta = (duj + cross(dtj, g.r_j)) - (dui + cross(dti, g.r_i));
  const double d_overlap = -delta.dot(g.n);  // = -(dC_j - dC_i) . n: the points differ along t only
  out.dfn = law.kn * d_overlap;              // f_n = kn overlap
  out.dft_trial = -law.kt * delta.dot(g.t);  // incremental tangential spring (collide.cpp)
  out.dft = sliding ? law.mu * g.s * out.dfn : out.dft_trial;
  Vec2 dF = out.dfn * g.n + out.dft * g.t;
  // The contact point C_i + (rho_i - overlap / 2) n: it moves with C_i, with the overlap, and
  // with the normal's turn.
  const Vec2 dci = dui + cross(dti, g.a_i);
  out.dpoint = dci - 0.5 * d_overlap * g.n;
  if (geometric) {
    const Vec2 dcj = duj + cross(dtj, g.a_j);
    out.dphi = (dcj - dci).dot(g.t) / g.length;       // the normal turns with the line of the centres
    dF += out.dphi * (g.fn * g.t - g.ft * g.n);        // d(f_n n + f_t t) with dn = dphi t, dt = -dphi n
    out.dpoint += (g.rho_i - 0.5 * g.overlap) * out.dphi * g.t;
  }
  const Vec2 F = g.fn * g.n + g.ft * g.t;
  // tau_j = (c - x_j) x F, tau_i = -(c - x_i) x F.
  double dtau_j = cross(g.r_j, dF), dtau_i = -cross(g.r_i, dF);
  if (geometric) {
    dtau_j += cross(out.dpoint - duj, F);
    dtau_i -= cross(out.dpoint - dui, F);
  }
  const double dg[6] = {-dF.x(), -dF.y(), dtau_i, dF.x(), dF.y(), dtau_j};
  std::copy(dg, dg + 6, out.dg);
  return out;
}

PairTangent pair_tangent(const ContactGeometry& g, const ContactLaw& law, bool sliding, bool geometric) {
  PairTangent k;
  for (int b = 0; b < 6; ++b) {
    double dq[6] = {};
    dq[b] = 1.0;
    const ContactChange c = contact_change(g, law, sliding, geometric, dq);
    for (int a = 0; a < 6; ++a) k(a, b) = -c.dg[a];
  }
  return k;
}

std::array<std::size_t, 6> pair_dofs(const ContactGeometry& g) {
  return {3 * g.i, 3 * g.i + 1, 3 * g.i + 2, 3 * g.j, 3 * g.j + 1, 3 * g.j + 2};
}

ContactChange change_of(const ContactGeometry& g, const ContactLaw& law, bool sliding, bool geometric,
                        const Eigen::VectorXd& q) {
  const auto dof = pair_dofs(g);
  double dq[6];
  for (int a = 0; a < 6; ++a) dq[a] = q[static_cast<Eigen::Index>(dof[a])];
  return contact_change(g, law, sliding, geometric, dq);
}


}  // namespace

namespace {

// Degrees of freedom: prescribed (the sides' Eqs. 1-2 when the rates are given, and every one of a
// particle without contacts, held at zero) or free, numbered in particle order.
struct DofMap {
  Eigen::VectorXd q;              // the prescribed values, then the solution
  std::vector<int> free_index;    // -1 if prescribed
  int free_count = 0;
};

DofMap number_dofs(const World& world, const FlexibleBoundary& boundary, const std::vector<bool>& active, double d_eps,
                   double d_psi) {
  const Particles& p = world.particles;
  const std::size_t n = p.count();
  DofMap m;
  m.q = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * n));
  m.free_index.assign(3 * n, -1);
  for (std::size_t k = 0; k < n; ++k) {
    const double x1 = p.x[k] - boundary.origin.x(), x2 = p.y[k] - boundary.origin.y();
    const std::uint8_t dof = p.dof[k];
    if (dof & kPrescribedX) m.q[static_cast<Eigen::Index>(3 * k)] = d_eps * x1 + d_psi * x1 * x2;  // Eq. (1)
    if (dof & kPrescribedRotation) m.q[static_cast<Eigen::Index>(3 * k + 2)] = -d_psi * x1;        // Eq. (2)
    if (!active[k]) continue;
    if (!(dof & kPrescribedX)) m.free_index[3 * k] = m.free_count++;
    if (!(dof & kPrescribedY)) m.free_index[3 * k + 1] = m.free_count++;
    if (!(dof & kPrescribedRotation)) m.free_index[3 * k + 2] = m.free_count++;
  }
  return m;
}

// K_ff in triplets (and -K_fp q_p into rhs when given) from the contacts' tangents.
void assemble(const std::vector<ContactGeometry>& geo, const std::vector<std::uint8_t>& sliding, const ContactLaw& law,
              bool geometric, const DofMap& m, const std::vector<bool>* keep, std::vector<Triplet>& triplets,
              Eigen::VectorXd* rhs) {
  triplets.clear();
  triplets.reserve(36 * geo.size() + static_cast<std::size_t>(m.free_count));
  for (std::size_t c = 0; c < geo.size(); ++c) {
    if (keep && !(*keep)[c]) continue;
    const ContactGeometry& g = geo[c];
    const PairTangent kc = pair_tangent(g, law, sliding[c], geometric);
    const auto dof = pair_dofs(g);
    for (int a = 0; a < 6; ++a) {
      const int row = m.free_index[dof[a]];
      if (row < 0) continue;
      for (int b = 0; b < 6; ++b) {
        const double v = kc(a, b);  // zeros too: one pattern for every active set (one symbolic analysis)
        const int col = m.free_index[dof[b]];
        if (col >= 0)
          triplets.emplace_back(row, col, v);
        else if (rhs)
          (*rhs)[row] -= v * m.q[static_cast<Eigen::Index>(dof[b])];  // K_fp u_p to the right
      }
    }
  }
}

}  // namespace

namespace {

// Takes the mean of the free vertical degrees of freedom out of v (a uniform vertical force or
// displacement: the free vertical translation's component).
void remove_vertical_mean(const DofMap& m, Eigen::Ref<Eigen::VectorXd> v) {
  double sum = 0.0;
  int vertical = 0;
  for (std::size_t d = 1; d < m.free_index.size(); d += 3)
    if (m.free_index[d] >= 0) sum += v[m.free_index[d]], ++vertical;
  if (vertical == 0) return;
  for (std::size_t d = 1; d < m.free_index.size(); d += 3)
    if (m.free_index[d] >= 0) v[m.free_index[d]] -= sum / vertical;
}

}  // namespace

// apply_flexible_boundary's loads are piecewise linear in the sides' x, with kinks where a strip
// changes hands: the step shrinks from 1e-7 mean sizes of the largest side motion until two
// successive one-sided differences agree (one across a kink jumped by p w over the step: seen,
// K_eps_unload 6.98 for a compression modulus of 0.73 at a 256-nobby state).
void membrane_load_increment(const World& world, const FlexibleBoundary& boundary, const Eigen::VectorXd& q,
                             std::vector<double>& dfx, std::vector<double>& dfy) {
  const std::size_t n = world.particles.count();
  dfx.assign(n, 0.0);
  dfy.assign(n, 0.0);
  double largest = 0.0;
  for (std::size_t k = 0; k < n; ++k) largest = std::max(largest, std::abs(q[static_cast<Eigen::Index>(3 * k)]));
  if (!(largest > 0.0) || !(boundary.pressure > 0.0)) return;
  double mean_size = 0.0;
  for (double d : world.particles.size) mean_size += d;
  mean_size /= static_cast<double>(n);
  World moved = world;
  apply_flexible_boundary(moved, boundary);
  const std::vector<double> fx0 = moved.particles.fx_ext, fy0 = moved.particles.fy_ext;
  // A load's derivative is of order p times the largest side motion: agreement to 1e-7 of that.
  const double tolerance = 1e-7 * boundary.pressure * largest;
  std::vector<double> last_x, last_y;
  for (double step = 1e-7; step >= 1e-12; step *= 0.1) {
    const double h = step * mean_size / largest;
    for (std::size_t k = 0; k < n; ++k)
      moved.particles.x[k] = world.particles.x[k] + ((world.particles.dof[k] & kPrescribedX) ? h * q[static_cast<Eigen::Index>(3 * k)] : 0.0);
    apply_flexible_boundary(moved, boundary);
    double change = last_x.empty() ? 1e300 : 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      dfx[k] = (moved.particles.fx_ext[k] - fx0[k]) / h;
      dfy[k] = (moved.particles.fy_ext[k] - fy0[k]) / h;
      if (!last_x.empty()) change = std::max({change, std::abs(dfx[k] - last_x[k]), std::abs(dfy[k] - last_y[k])});
    }
    if (change <= tolerance) return;
    last_x = dfx;
    last_y = dfy;
  }
}

PairTangent contact_tangent(const World& world, const Contact& contact, bool sliding, bool geometric_terms) {
  return pair_tangent(contact_geometry(world, contact), world.params.law, sliding, geometric_terms);
}

// One state's system. Each active set is solved from the factors of a "base" set that differs from
// it in a few contacts F, by Sherman-Morrison-Woodbury (Golub & Van Loan, 4th ed., Sect. 2.1.4):
//   u = K_B^-1 (b_B - sum_{d in F} sigma_d h_d gamma_d),   (I + M Sigma) gamma = g0,
// b_B = f - K_B,fp u_p, M_cd = w_c . K_B^-1 h_d, g0_c = w_c . (K_B^-1 b_B, u_p), sigma_d = +1 for a
// contact that sticks where the base slides (K_stick = K_slide + h w^T), -1 the other way. Only the
// columns K_B^-1 h_d enter, through d f_n and d f_t,trial at the contacts at the limit, so they are
// kept as those 2 |limit| numbers each. The first base slides every contact at the limit (the
// loading branch of all of them, where the iterations start); a set that every base could reach
// only through more than params.columns_per_factorisation new columns becomes a base of its own. Bases and
// columns stay for the state's later kinds.
constexpr std::size_t kMaxBases = 4;
constexpr Eigen::Index kColumnBlock = 8;              // columns per multiple right-hand-side solve

struct StiffnessBase {
  std::vector<std::uint8_t> sliding;
  Eigen::KLU<SparseMatrix> lu;
  std::vector<int> column_of;        // per slot (contact at the limit): its column, -1 if not solved
  Eigen::MatrixXd fn_of_z, ft_of_z;  // (slot e, column d): d f_n and d f_t,trial of K_B^-1 h_d at e
  Eigen::Index columns = 0;
};

struct StiffnessSystem::Impl {
  const World& world;
  const FlexibleBoundary& boundary;
  StiffnessParams params;
  std::vector<ContactGeometry> geo;
  std::vector<bool> touching;
  DofMap numbering;                        // the free degrees of freedom (prescribed values zero)
  std::vector<std::uint8_t> first_sliding;  // every contact at the limit slides
  std::vector<PairTangent> first_tangent;  // per contact, in that set
  // The contacts at the limit ("slots"): the gradients of d f_n and d f_t,trial over the pair's six
  // degrees of freedom, h (the generalised vector of a unit tangential force) and the six free indices.
  std::vector<std::size_t> limit;
  std::vector<std::array<double, 6>> grad_fn, grad_ft_trial, unit_ft;
  std::vector<std::array<int, 6>> slot_free;
  std::vector<std::unique_ptr<StiffnessBase>> bases;
  Eigen::MatrixXd block_in, block_out;     // reused: kColumnBlock right-hand sides

  Impl(const World& w, const FlexibleBoundary& b, const StiffnessParams& p) : world(w), boundary(b), params(p) {
    const std::size_t n = world.particles.count();
    geo.reserve(world.contacts.size());
    touching.assign(n, false);
    for (const Contact& c : world.contacts) {
      geo.push_back(contact_geometry(world, c));
      touching[c.i] = touching[c.j] = true;
    }
    numbering = number_dofs(world, boundary, touching, 0.0, 0.0);
    first_sliding.resize(geo.size());
    first_tangent.resize(geo.size());
    const ContactLaw& law = world.params.law;
    for (std::size_t c = 0; c < geo.size(); ++c) {
      first_sliding[c] = geo[c].at_limit;
      first_tangent[c] = pair_tangent(geo[c], law, first_sliding[c], params.geometric_terms);
      if (!geo[c].at_limit) continue;
      limit.push_back(c);
      std::array<double, 6> fn{}, ft{};
      for (int j = 0; j < 6; ++j) {
        double dq[6] = {};
        dq[j] = 1.0;
        const ContactChange d = contact_change(geo[c], law, false, params.geometric_terms, dq);
        fn[j] = d.dfn;
        ft[j] = d.dft_trial;
      }
      grad_fn.push_back(fn);
      grad_ft_trial.push_back(ft);
      const ContactGeometry& g = geo[c];
      // d G / d f_t: the force t on j, -t on i, and their moments about the centres (contact_change).
      unit_ft.push_back({-g.t.x(), -g.t.y(), -cross(g.r_i, g.t), g.t.x(), g.t.y(), cross(g.r_j, g.t)});
      const auto dof = pair_dofs(g);
      std::array<int, 6> f{};
      for (int a = 0; a < 6; ++a) f[a] = numbering.free_index[dof[a]];
      slot_free.push_back(f);
    }
  }

  int free_count() const { return numbering.free_count; }

  // K_ff of an active set (with the regularising shift), in the pattern every set shares.
  SparseMatrix matrix(const std::vector<std::uint8_t>& sliding) const {
    std::vector<Triplet> triplets;
    assemble(geo, sliding, world.params.law, params.geometric_terms, numbering, nullptr, triplets, nullptr);
    for (int d = 0; d < free_count(); ++d) triplets.emplace_back(d, d, kRegularization * world.params.law.kn);
    SparseMatrix k(free_count(), free_count());
    k.setFromTriplets(triplets.begin(), triplets.end());
    return k;
  }

  StiffnessBase& add_base(const std::vector<std::uint8_t>& sliding, StiffnessSolution& sol) {
    auto base = std::make_unique<StiffnessBase>();
    base->sliding = sliding;
    base->lu.compute(matrix(sliding));
    if (base->lu.info() != Eigen::Success)
      throw std::runtime_error("StiffnessSystem: the KLU factorisation of the stiffness matrix failed");
    ++sol.factorisations;
    base->column_of.assign(limit.size(), -1);
    bases.push_back(std::move(base));
    return *bases.back();
  }

  // Columns a set needs from a base that it has not solved yet.
  std::size_t missing_columns(const StiffnessBase& b, const std::vector<std::uint8_t>& sliding) const {
    std::size_t missing = 0;
    for (std::size_t e = 0; e < limit.size(); ++e) missing += sliding[limit[e]] != b.sliding[limit[e]] && b.column_of[e] < 0;
    return missing;
  }

  // d f_n and d f_t,trial at a slot of a free vector v (column `col` of a matrix), plus the
  // prescribed motion q where given.
  template <class V>
  std::pair<double, double> slot_trial(std::size_t e, const V& v, const Eigen::VectorXd* q) const {
    const auto dof = pair_dofs(geo[limit[e]]);
    double fn = 0.0, ft = 0.0;
    for (int a = 0; a < 6; ++a) {
      const int f = slot_free[e][a];
      const double x = f >= 0 ? v[f] : (q ? (*q)[static_cast<Eigen::Index>(dof[a])] : 0.0);
      fn += grad_fn[e][a] * x;
      ft += grad_ft_trial[e][a] * x;
    }
    return {fn, ft};
  }

  // h_e over the free degrees of freedom, its vertical mean taken out as the right-hand side's is.
  void add_unit_ft(std::size_t e, double weight, Eigen::Ref<Eigen::VectorXd> v) const {
    for (int a = 0; a < 6; ++a)
      if (const int f = slot_free[e][a]; f >= 0) v[f] += weight * unit_ft[e][a];
  }

  // K_B^-1 h_d for the slots the base has not solved yet, kColumnBlock at a time.
  void solve_columns(StiffnessBase& b, const std::vector<int>& slots, StiffnessSolution& sol) {
    std::vector<int> fresh;
    for (int e : slots)
      if (b.column_of[static_cast<std::size_t>(e)] < 0) fresh.push_back(e);
    if (fresh.empty()) return;
    const Eigen::Index slots_n = static_cast<Eigen::Index>(limit.size());
    if (b.fn_of_z.cols() < b.columns + static_cast<Eigen::Index>(fresh.size())) {
      const Eigen::Index capacity = std::max<Eigen::Index>(2 * b.fn_of_z.cols(), b.columns + static_cast<Eigen::Index>(fresh.size()));
      b.fn_of_z.conservativeResize(slots_n, capacity);
      b.ft_of_z.conservativeResize(slots_n, capacity);
    }
    block_in.resize(free_count(), kColumnBlock);
    for (std::size_t start = 0; start < fresh.size(); start += static_cast<std::size_t>(kColumnBlock)) {
      const Eigen::Index width = std::min<Eigen::Index>(kColumnBlock, static_cast<Eigen::Index>(fresh.size() - start));
      block_in.setZero();
      for (Eigen::Index k = 0; k < width; ++k) {
        add_unit_ft(static_cast<std::size_t>(fresh[start + static_cast<std::size_t>(k)]), 1.0, block_in.col(k));
        remove_vertical_mean(numbering, block_in.col(k));  // as the right-hand side (a uniform vertical force is taken out)
      }
      block_out = b.lu.solve(block_in);
      sol.column_solves += static_cast<std::size_t>(width);
      for (Eigen::Index k = 0; k < width; ++k) {
        const Eigen::Index d = b.columns++;
        b.column_of[static_cast<std::size_t>(fresh[start + static_cast<std::size_t>(k)])] = static_cast<int>(d);
        for (std::size_t e = 0; e < limit.size(); ++e) {
          const auto [fn, ft] = slot_trial(e, block_out.col(k), nullptr);
          b.fn_of_z(static_cast<Eigen::Index>(e), d) = fn;
          b.ft_of_z(static_cast<Eigen::Index>(e), d) = ft;
        }
      }
    }
  }

  // The right-hand side of an active set: the membrane's load increment and -K_fp u_p, the vertical
  // mean taken out (the free vertical translation is a zero mode: the membrane holds a force, not a
  // position; a net vertical load increment would only accelerate the sample as a whole, seen: 3e-10
  // of membrane load on particles whose contacts have opened in a continued state).
  Eigen::VectorXd right_hand_side(const DofMap& m, const StiffnessSolution& sol, const std::vector<std::uint8_t>& sliding) const {
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(free_count());
    const std::size_t n = world.particles.count();
    for (std::size_t k = 0; k < n; ++k) {  // K u = d F_ext
      if (m.free_index[3 * k] >= 0) rhs[m.free_index[3 * k]] += sol.dfx_ext[k];
      if (m.free_index[3 * k + 1] >= 0) rhs[m.free_index[3 * k + 1]] += sol.dfy_ext[k];
    }
    for (std::size_t c = 0; c < geo.size(); ++c) {
      const auto dof = pair_dofs(geo[c]);
      bool prescribed = false;
      for (int a = 0; a < 6; ++a) prescribed |= m.free_index[dof[a]] < 0;
      if (!prescribed) continue;
      const PairTangent kc = sliding[c] == first_sliding[c]
                                 ? first_tangent[c]
                                 : pair_tangent(geo[c], world.params.law, sliding[c], params.geometric_terms);
      for (int a = 0; a < 6; ++a) {
        const int row = m.free_index[dof[a]];
        if (row < 0) continue;
        for (int b = 0; b < 6; ++b)
          if (m.free_index[dof[b]] < 0) rhs[row] -= kc(a, b) * m.q[static_cast<Eigen::Index>(dof[b])];  // K_fp u_p
      }
    }
    remove_vertical_mean(m, rhs);
    return rhs;
  }

  // |K_ff u - rhs| / |rhs| of an active set, contact by contact (K q = -sum of the contacts' dG).
  double residual(const DofMap& m, const Eigen::VectorXd& u, const Eigen::VectorXd& rhs,
                  const std::vector<std::uint8_t>& sliding) const {
    Eigen::VectorXd ku = kRegularization * world.params.law.kn * u;
    for (std::size_t c = 0; c < geo.size(); ++c) {
      const auto dof = pair_dofs(geo[c]);
      double dq[6];
      for (int a = 0; a < 6; ++a) dq[a] = m.free_index[dof[a]] >= 0 ? u[m.free_index[dof[a]]] : 0.0;
      const ContactChange d = contact_change(geo[c], world.params.law, sliding[c], params.geometric_terms, dq);
      for (int a = 0; a < 6; ++a)
        if (const int row = m.free_index[dof[a]]; row >= 0) ku[row] -= d.dg[a];
    }
    const double norm = rhs.norm();
    return norm > 0.0 ? (ku - rhs).norm() / norm : 0.0;
  }

  // One step of the active set from the trial increments (d f_n, d f_t,trial per slot): a contact
  // at the limit slides if the trial (sticking) increment pushes its tangential force past the
  // cap's own increment, s d f_t,trial > mu d f_n. Every inconsistent contact flips at first; after
  // kFlipAllIterations sets (the set cycles: the non-associated problem need not have a unique
  // solution) only the most inconsistent one flips per set, its violation measured as the force
  // increment it gets wrong. Returns whether the set changed.
  bool update_active_set(int iteration, const std::vector<double>& dfn, const std::vector<double>& dft_trial,
                         std::vector<std::uint8_t>& sliding) const {
    constexpr int kFlipAllIterations = 10;
    const double mu = world.params.law.mu;
    bool changed = false;
    double worst = 0.0;
    std::size_t worst_contact = geo.size();
    for (std::size_t e = 0; e < limit.size(); ++e) {
      const std::size_t c = limit[e];
      const std::uint8_t slide = geo[c].s * dft_trial[e] > mu * dfn[e];
      if (slide == sliding[c]) continue;
      const double violation = std::abs(geo[c].s * dft_trial[e] - mu * dfn[e]);
      if (iteration <= kFlipAllIterations) {
        sliding[c] = slide;
        changed = true;
      } else if (violation > worst) {
        worst = violation;
        worst_contact = c;
      }
    }
    if (worst_contact < geo.size()) {
      sliding[worst_contact] = !sliding[worst_contact];
      changed = true;
    }
    return changed;
  }

  // The active set by low-rank updates of the bases' factors.
  void solve_by_updates(DofMap& m, StiffnessSolution& sol, std::vector<std::uint8_t>& sliding, Eigen::VectorXd& u) {
    const double mu = world.params.law.mu;
    if (bases.empty()) add_base(first_sliding, sol);
    // Per base, this increment's right-hand side, its solution x0 and the trial increments under it.
    struct Trial {
      bool ready = false;
      Eigen::VectorXd rhs;
      std::vector<double> fn0, ft0;
    };
    std::vector<Trial> trials;
    std::size_t current = 0;
    std::vector<int> changed;  // slots whose contact differs from the current base
    std::vector<double> sigma, dfn, dft_trial;
    Eigen::VectorXd gamma;
    // gamma of the set in `sliding`: the base that needs the fewest new columns, (I + M Sigma) gamma = g0.
    auto solve_set = [&](std::size_t forced = SIZE_MAX) {
      current = forced < bases.size() ? forced : 0;
      for (std::size_t b = 1; b < bases.size() && forced >= bases.size(); ++b)
        if (missing_columns(*bases[b], sliding) < missing_columns(*bases[current], sliding)) current = b;
      if (forced >= bases.size() && missing_columns(*bases[current], sliding) > params.columns_per_factorisation && bases.size() < kMaxBases) {
        add_base(sliding, sol);
        current = bases.size() - 1;
      }
      StiffnessBase& base = *bases[current];
      trials.resize(bases.size());
      Trial& trial = trials[current];
      if (!trial.ready) {
        trial.rhs = right_hand_side(m, sol, base.sliding);
        const Eigen::VectorXd x0 = base.lu.solve(trial.rhs);
        trial.fn0.resize(limit.size());
        trial.ft0.resize(limit.size());
        for (std::size_t e = 0; e < limit.size(); ++e) std::tie(trial.fn0[e], trial.ft0[e]) = slot_trial(e, x0, &m.q);
        trial.ready = true;
      }
      changed.clear();
      for (std::size_t e = 0; e < limit.size(); ++e)
        if (sliding[limit[e]] != base.sliding[limit[e]]) changed.push_back(static_cast<int>(e));
      solve_columns(base, changed, sol);
      const Eigen::Index f = static_cast<Eigen::Index>(changed.size());
      sigma.resize(changed.size());
      for (std::size_t r = 0; r < changed.size(); ++r) sigma[r] = base.sliding[limit[static_cast<std::size_t>(changed[r])]] ? 1.0 : -1.0;
      Eigen::MatrixXd capacitance = Eigen::MatrixXd::Identity(f, f);
      Eigen::VectorXd g0(f);
      for (Eigen::Index r = 0; r < f; ++r) {
        const Eigen::Index e = changed[static_cast<std::size_t>(r)];
        const double s = geo[limit[static_cast<std::size_t>(e)]].s;
        g0[r] = mu * s * trial.fn0[static_cast<std::size_t>(e)] - trial.ft0[static_cast<std::size_t>(e)];  // gamma = w . q
        for (Eigen::Index col = 0; col < f; ++col) {
          const Eigen::Index d = base.column_of[static_cast<std::size_t>(changed[static_cast<std::size_t>(col)])];
          capacitance(r, col) += (mu * s * base.fn_of_z(e, d) - base.ft_of_z(e, d)) * sigma[static_cast<std::size_t>(col)];
        }
      }
      gamma = f > 0 ? Eigen::VectorXd(capacitance.partialPivLu().solve(g0)) : Eigen::VectorXd();
    };
    sol.converged = false;
    for (sol.iterations = 1; sol.iterations <= params.max_active_set_iterations; ++sol.iterations) {
      solve_set();
      const StiffnessBase& base = *bases[current];
      dfn = trials[current].fn0;
      dft_trial = trials[current].ft0;
      for (std::size_t col = 0; col < changed.size(); ++col) {
        const Eigen::Index d = base.column_of[static_cast<std::size_t>(changed[col])];
        const double weight = sigma[col] * gamma[static_cast<Eigen::Index>(col)];
        for (std::size_t e = 0; e < limit.size(); ++e) {
          dfn[e] -= weight * base.fn_of_z(static_cast<Eigen::Index>(e), d);
          dft_trial[e] -= weight * base.ft_of_z(static_cast<Eigen::Index>(e), d);
        }
      }
      if (!update_active_set(sol.iterations, dfn, dft_trial, sliding)) {
        sol.converged = true;
        break;
      }
    }
    if (!sol.converged) {
      sol.iterations = params.max_active_set_iterations;
      solve_set();  // the set the last update ended on
    }
    // u = K_B^-1 (b_B - sum sigma_d gamma_d h_d): one solve.
    auto increment = [&] {
      Eigen::VectorXd correction = Eigen::VectorXd::Zero(free_count());
      for (std::size_t col = 0; col < changed.size(); ++col)
        add_unit_ft(static_cast<std::size_t>(changed[col]), -sigma[col] * gamma[static_cast<Eigen::Index>(col)], correction);
      remove_vertical_mean(m, correction);
      u = bases[current]->lu.solve(trials[current].rhs + correction);
      sol.residual = residual(m, u, right_hand_side(m, sol, sliding), sliding);
    };
    increment();
    if (sol.residual > params.update_residual_limit) {
      // The updates lost accuracy (an ill-conditioned capacitance): the final set from its own factors.
      sol.refactorised = true;
      add_base(sliding, sol);
      solve_set(bases.size() - 1);
      increment();
    }
  }

  // The active set with every set factorised anew (from the set given).
  void solve_directly(DofMap& m, StiffnessSolution& sol, std::vector<std::uint8_t>& sliding, Eigen::VectorXd& u) {
    Eigen::KLU<SparseMatrix> lu;
    sol.converged = false;
    std::vector<double> dfn(limit.size()), dft_trial(limit.size());
    for (sol.iterations = 1; sol.iterations <= params.max_active_set_iterations; ++sol.iterations) {
      const Eigen::VectorXd rhs = right_hand_side(m, sol, sliding);
      const SparseMatrix kff = matrix(sliding);
      if (sol.iterations == 1) lu.analyzePattern(kff);
      lu.factorize(kff);
      if (lu.info() != Eigen::Success)
        throw std::runtime_error("StiffnessSystem: the KLU factorisation of the stiffness matrix failed");
      ++sol.factorisations;
      u = lu.solve(rhs);
      sol.residual = residual(m, u, rhs, sliding);
      for (std::size_t e = 0; e < limit.size(); ++e) std::tie(dfn[e], dft_trial[e]) = slot_trial(e, u, &m.q);
      if (!update_active_set(sol.iterations, dfn, dft_trial, sliding)) {
        sol.converged = true;
        return;
      }
    }
    sol.iterations = params.max_active_set_iterations;
  }
};

StiffnessSystem::StiffnessSystem(const World& world, const FlexibleBoundary& boundary, const StiffnessParams& params)
    : impl_(std::make_unique<Impl>(world, boundary, params)) {}

StiffnessSystem::~StiffnessSystem() = default;

StiffnessSolution StiffnessSystem::solve(double d_eps, double d_psi) {
  Impl& s = *impl_;
  const World& world = s.world;
  const ContactLaw& law = world.params.law;
  const std::size_t n = world.particles.count();
  DofMap m = number_dofs(world, s.boundary, s.touching, d_eps, d_psi);
  StiffnessSolution sol;
  sol.free_dofs = static_cast<std::size_t>(m.free_count);
  sol.contacts = s.geo.size();
  sol.limit_contacts = s.limit.size();
  if (s.params.membrane_load_stiffness) {
    membrane_load_increment(world, s.boundary, m.q, sol.dfx_ext, sol.dfy_ext);
  } else {
    sol.dfx_ext.assign(n, 0.0);
    sol.dfy_ext.assign(n, 0.0);
  }
  std::vector<std::uint8_t> sliding = s.first_sliding;  // start from the loading branch: every contact at the limit slides
  Eigen::VectorXd u;
  if (m.free_count > 0) {
    if (s.params.low_rank_updates)
      s.solve_by_updates(m, sol, sliding, u);
    else
      s.solve_directly(m, sol, sliding, u);
    remove_vertical_mean(m, u);
    for (std::size_t d = 0; d < 3 * n; ++d)
      if (m.free_index[d] >= 0) m.q[static_cast<Eigen::Index>(d)] = u[m.free_index[d]];
  } else {
    sol.converged = true;
  }
  const Eigen::VectorXd& q = m.q;
  sol.ux.resize(n);
  sol.uy.resize(n);
  sol.rotation.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    sol.ux[k] = q[static_cast<Eigen::Index>(3 * k)];
    sol.uy[k] = q[static_cast<Eigen::Index>(3 * k + 1)];
    sol.rotation[k] = q[static_cast<Eigen::Index>(3 * k + 2)];
  }
  const std::size_t contacts = s.geo.size();
  sol.dfn.resize(contacts);
  sol.dft.resize(contacts);
  sol.dphi.resize(contacts);
  sol.dpoint.resize(contacts);
  sol.sliding = sliding;
  for (std::size_t c = 0; c < contacts; ++c) {
    const ContactChange d = change_of(s.geo[c], law, sliding[c], s.params.geometric_terms, q);
    sol.dfn[c] = d.dfn;  // d f_n = -kn delta_n
    sol.dft[c] = d.dft;  // Coulomb, or -kt delta_t
    sol.dphi[c] = d.dphi;
    sol.dpoint[c] = d.dpoint;
    sol.sliding_contacts += sliding[c];
  }
  return sol;
}

StiffnessSolution solve_stiffness_increment(const World& world, const FlexibleBoundary& boundary, double d_eps,
                                            double d_psi, const StiffnessParams& params) {
  return StiffnessSystem(world, boundary, params).solve(d_eps, d_psi);
}

StabilityMode smallest_stability_mode(const World& world, const FlexibleBoundary& boundary, const StabilityParams& params) {
  const Particles& p = world.particles;
  const ContactLaw& law = world.params.law;
  const std::size_t n = p.count();
  StabilityMode mode;
  mode.ux.assign(n, 0.0);
  mode.uy.assign(n, 0.0);
  mode.rotation.assign(n, 0.0);
  std::vector<ContactGeometry> geo;
  geo.reserve(world.contacts.size());
  for (const Contact& c : world.contacts) geo.push_back(contact_geometry(world, c));
  // Prune, in turn, particles with fewer than two contacts among the rest: such a particle moves
  // freely along its contact (a zero mode of its own), and its contact then stiffens nothing.
  std::vector<bool> active(n, false), keep(geo.size(), true);
  std::vector<int> count(n, 0);
  for (const ContactGeometry& g : geo) {
    ++count[g.i];
    ++count[g.j];
  }
  for (std::size_t k = 0; k < n; ++k) active[k] = count[k] >= 2;
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t c = 0; c < geo.size(); ++c) {
      if (!keep[c] || (active[geo[c].i] && active[geo[c].j])) continue;
      keep[c] = false;
      for (std::uint32_t k : {geo[c].i, geo[c].j})
        if (--count[k] < 2 && active[k]) {
          active[k] = false;
          changed = true;
        }
    }
  }
  std::vector<bool> had(n, false);
  for (const ContactGeometry& g : geo) had[g.i] = had[g.j] = true;
  for (std::size_t k = 0; k < n; ++k) mode.pruned_particles += had[k] && !active[k];
  const DofMap m = number_dofs(world, boundary, active, 0.0, 0.0);
  const int nf = m.free_count;
  mode.free_dofs = static_cast<std::size_t>(nf);
  if (nf == 0) return mode;
  // Every contact at the Coulomb limit slides (the loading branch of all of them).
  std::vector<std::uint8_t> sliding(geo.size(), 0);
  for (std::size_t c = 0; c < geo.size(); ++c) sliding[c] = geo[c].at_limit;
  std::vector<Triplet> triplets;
  assemble(geo, sliding, law, true, m, &keep, triplets, nullptr);
  double mean_size = 0.0;
  for (double d : p.size) mean_size += d;
  mean_size /= static_cast<double>(n);
  // Rotations in units of the mean size (theta' = D theta): K' = T K T, T = diag(1, 1, 1 / D).
  std::vector<double> scale(static_cast<std::size_t>(nf), 1.0);
  for (std::size_t k = 0; k < n; ++k)
    if (m.free_index[3 * k + 2] >= 0) scale[static_cast<std::size_t>(m.free_index[3 * k + 2])] = 1.0 / mean_size;
  const std::size_t assembled = triplets.size();
  for (std::size_t e = 0; e < assembled; ++e) {
    const Triplet t = triplets[e];
    const double v = 0.5 * t.value() * scale[static_cast<std::size_t>(t.row())] * scale[static_cast<std::size_t>(t.col())] / law.kn;
    triplets[e] = Triplet(t.row(), t.col(), v);
    triplets.emplace_back(t.col(), t.row(), v);  // the symmetric part (K + K^T) / 2
  }
  // The free vertical translation (every vertical degree of freedom is free): an exact null vector
  // of K and K^T (rigid motion; Newton's third law), deflated by projection.
  Eigen::VectorXd rigid = Eigen::VectorXd::Zero(nf);
  for (std::size_t k = 0; k < n; ++k)
    if (m.free_index[3 * k + 1] >= 0) rigid[m.free_index[3 * k + 1]] = 1.0;
  if (rigid.norm() > 0.0) rigid.normalize();
  SparseMatrix sym(nf, nf);
  sym.setFromTriplets(triplets.begin(), triplets.end());
  auto project = [&](Eigen::MatrixXd& x) { x -= rigid * (rigid.transpose() * x); };
  // The factors of S - sigma I and their inertia: the number of eigenvalues below sigma (Sylvester's
  // law of inertia; Golub & Van Loan, Sect. 8.4).
  auto factor = [&](double sigma, std::size_t* below) {
    SparseMatrix shifted = sym;
    for (int d = 0; d < nf; ++d) shifted.coeffRef(d, d) += kRegularization - sigma;
    auto ldlt = std::make_unique<Eigen::SimplicialLDLT<SparseMatrix>>(shifted);
    if (ldlt->info() != Eigen::Success)
      throw std::runtime_error("smallest_stability_mode: the LDLT factorisation of the symmetric stiffness failed");
    if (below) {
      *below = 0;
      for (Eigen::Index d = 0; d < ldlt->vectorD().size(); ++d) *below += ldlt->vectorD()[d] < 0.0;
    }
    return ldlt;
  };
  // Block inverse iteration with the shift sigma and Rayleigh-Ritz: the eigenpair nearest sigma.
  auto iterate = [&](double sigma, const Eigen::SimplicialLDLT<SparseMatrix>* ldlt) {
    const int b = std::max(1, std::min(params.block, nf));
    Eigen::MatrixXd x(nf, b);
    std::uint64_t state = 0x9E3779B97F4A7C15ull;  // a fixed start: the same mode every run
    for (Eigen::Index j = 0; j < x.cols(); ++j)
      for (Eigen::Index i = 0; i < x.rows(); ++i) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        x(i, j) = static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5;
      }
    double lambda = 0.0;
    Eigen::VectorXd vec;
    bool converged = false;
    int it = 0;
    for (it = 1; it <= params.max_iterations; ++it) {
      project(x);
      Eigen::HouseholderQR<Eigen::MatrixXd> qr(x);
      const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(nf, b);
      const Eigen::MatrixXd h = q.transpose() * (sym * q);
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ritz(0.5 * (h + h.transpose()));
      Eigen::Index best = 0;
      for (Eigen::Index j = 1; j < b; ++j)
        if (std::abs(ritz.eigenvalues()[j] - sigma) < std::abs(ritz.eigenvalues()[best] - sigma)) best = j;
      lambda = ritz.eigenvalues()[best];
      vec = q * ritz.eigenvectors().col(best);
      if ((sym * vec - lambda * vec).norm() <= params.tolerance * std::max(std::abs(lambda), 1e-12)) {
        converged = true;
        break;
      }
      x = ldlt->solve(q * ritz.eigenvectors());
    }
    mode.iterations += std::min(it, params.max_iterations);
    return std::tuple(lambda, vec, converged);
  };
  const auto at_zero = factor(0.0, &mode.negative_eigenvalues);
  double shift = 0.0;
  if (mode.negative_eigenvalues > 0) {
    // Bracket the most negative eigenvalue by the inertia, then iterate just below it, where it is
    // the nearest by far. Gershgorin: every eigenvalue >= -(largest row sum of |entries|).
    double lo = 0.0, hi = 0.0;
    for (int r = 0; r < nf; ++r) lo = std::max(lo, sym.col(r).cwiseAbs().sum());
    lo = -1.01 * lo;
    for (int k = 0; k < 60 && hi - lo > 1e-3 * std::abs(hi); ++k) {
      const double mid = 0.5 * (lo + hi);
      std::size_t below = 0;
      factor(mid, &below);
      (below > 0 ? hi : lo) = mid;
    }
    shift = lo;
  }
  const auto shifted = shift == 0.0 ? nullptr : factor(shift, nullptr);
  auto [lambda, vec, converged] = iterate(shift, shifted ? shifted.get() : at_zero.get());
  mode.eigenvalue = lambda;
  mode.converged = converged;
  double largest = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const int fx = m.free_index[3 * k], fy = m.free_index[3 * k + 1], fr = m.free_index[3 * k + 2];
    if (fx >= 0) mode.ux[k] = vec[fx];
    if (fy >= 0) mode.uy[k] = vec[fy];
    if (fr >= 0) mode.rotation[k] = vec[fr] / mean_size;
    largest = std::max({largest, std::hypot(mode.ux[k], mode.uy[k]), mean_size * std::abs(mode.rotation[k])});
  }
  if (largest > 0.0)
    for (std::size_t k = 0; k < n; ++k) {
      mode.ux[k] /= largest;
      mode.uy[k] /= largest;
      mode.rotation[k] /= largest;
    }
  return mode;
}

World apply_increment(const World& world, const StiffnessSolution& s) {
  World w = world;
  Particles& p = w.particles;
  if (s.ux.size() != p.count() || s.dfn.size() != w.contacts.size() || s.dpoint.size() != w.contacts.size())
    throw std::invalid_argument("apply_increment: the solution is not the world's");
  for (std::size_t c = 0; c < w.contacts.size(); ++c) {
    Contact& k = w.contacts[c];
    k.point += s.dpoint[c];
    k.normal = Vec2(k.normal + s.dphi[c] * perp(k.normal)).normalized();
    k.branch += Vec2(s.ux[k.j] - s.ux[k.i], s.uy[k.j] - s.uy[k.i]);
    k.fn += s.dfn[c];
    k.ft += s.dft[c];
    k.sliding = s.sliding[c];
  }
  for (std::size_t k = 0; k < p.count(); ++k) {
    p.x[k] += s.ux[k];
    p.y[k] += s.uy[k];
    p.theta[k] += s.rotation[k];
    if (k < s.dfx_ext.size()) {
      p.fx_ext[k] += s.dfx_ext[k];
      p.fy_ext[k] += s.dfy_ext[k];
    }
  }
  return w;
}

}  // namespace granbend
