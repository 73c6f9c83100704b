// The tangent stiffness of a contact network and its solution with an active set of
// sliding contacts (stiffness.hpp).
#include "stiffness.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <cmath>
#include <stdexcept>

namespace granbend {

namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;
using Triplet = Eigen::Triplet<double>;

// One contact's kinematics: delta = B q over the six degrees of freedom (u_i, theta_i, u_j,
// theta_j), delta = u_j + theta_j e3 x r_j - (u_i + theta_i e3 x r_i), r the lever arms from the
// centres to the contact point.
struct ContactKinematics {
  std::uint32_t i = 0, j = 0;
  Vec2 n = Vec2::Zero(), t = Vec2::Zero();
  double b[2][6] = {};
  bool at_limit = false;  // |f_t| = mu f_n: a candidate for sliding
  double s = 0.0;         // sign of f_t
};

ContactKinematics contact_kinematics(const World& world, const Contact& c) {
  const Particles& p = world.particles;
  ContactKinematics k;
  k.i = c.i;
  k.j = c.j;
  k.n = c.normal;
  k.t = perp(c.normal);
  const Vec2 xi(p.x[c.i], p.y[c.i]);
  const Vec2 ri = c.point - xi, rj = c.point - (xi + c.branch);  // j through its image: x_i + branch
  const double row_x[6] = {-1.0, 0.0, ri.y(), 1.0, 0.0, -rj.y()};
  const double row_y[6] = {0.0, -1.0, -ri.x(), 0.0, 1.0, rj.x()};
  for (int a = 0; a < 6; ++a) {
    k.b[0][a] = row_x[a];
    k.b[1][a] = row_y[a];
  }
  const double mu = world.params.law.mu;
  // Round-off aside, a contact whose spring was capped holds |f_t| = mu f_n exactly.
  k.at_limit = c.fn > 0.0 && std::abs(c.ft) >= mu * c.fn * (1.0 - 1e-9);
  k.s = c.ft >= 0.0 ? 1.0 : -1.0;
  return k;
}

// d f (on j, world frame) = -K_c delta: a sticking contact's two springs, or a sliding one's
// normal spring with the tangential force following it (d f_t = mu s d f_n).
Mat2 contact_matrix(const ContactLaw& law, const ContactKinematics& k, bool sliding) {
  const Mat2 nn = k.n * k.n.transpose();
  if (sliding) return law.kn * nn + law.mu * k.s * law.kn * (k.t * k.n.transpose());
  return law.kn * nn + law.kt * (k.t * k.t.transpose());
}

Vec2 relative_displacement(const ContactKinematics& k, const Eigen::VectorXd& q) {
  const std::uint32_t dof[6] = {3 * k.i, 3 * k.i + 1, 3 * k.i + 2, 3 * k.j, 3 * k.j + 1, 3 * k.j + 2};
  Vec2 d = Vec2::Zero();
  for (int a = 0; a < 6; ++a) {
    d.x() += k.b[0][a] * q[dof[a]];
    d.y() += k.b[1][a] * q[dof[a]];
  }
  return d;
}

}  // namespace

StiffnessSolution solve_stiffness_increment(const World& world, const FlexibleBoundary& boundary, double d_eps,
                                            double d_psi, const StiffnessParams& params) {
  const Particles& p = world.particles;
  const ContactLaw& law = world.params.law;
  const std::size_t n = p.count();
  std::vector<ContactKinematics> kin;
  kin.reserve(world.contacts.size());
  std::vector<bool> touching(n, false);
  for (const Contact& c : world.contacts) {
    kin.push_back(contact_kinematics(world, c));
    touching[c.i] = touching[c.j] = true;
  }
  // Degrees of freedom: prescribed (the sides' Eqs. 1-2, and every one of a particle without
  // contacts, held at zero) or free, numbered in particle order.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * n));
  std::vector<int> free_index(3 * n, -1);
  int free_count = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double x1 = p.x[k] - boundary.origin.x(), x2 = p.y[k] - boundary.origin.y();
    const std::uint8_t dof = p.dof[k];
    if (dof & kPrescribedX) q[3 * k] = d_eps * x1 + d_psi * x1 * x2;  // Eq. (1)
    if (dof & kPrescribedRotation) q[3 * k + 2] = -d_psi * x1;        // Eq. (2)
    if (!touching[k]) continue;
    if (!(dof & kPrescribedX)) free_index[3 * k] = free_count++;
    if (!(dof & kPrescribedY)) free_index[3 * k + 1] = free_count++;
    if (!(dof & kPrescribedRotation)) free_index[3 * k + 2] = free_count++;
  }
  StiffnessSolution sol;
  sol.free_dofs = static_cast<std::size_t>(free_count);
  sol.contacts = kin.size();
  std::vector<std::uint8_t> sliding(kin.size(), 0);
  for (std::size_t c = 0; c < kin.size(); ++c) {
    sliding[c] = kin[c].at_limit;  // start from the loading branch: every contact at the limit slides
    sol.limit_contacts += kin[c].at_limit;
  }
  Eigen::SparseLU<SparseMatrix, Eigen::COLAMDOrdering<int>> lu;
  for (sol.iterations = 1; sol.iterations <= params.max_active_set_iterations; ++sol.iterations) {
    std::vector<Triplet> triplets;
    triplets.reserve(36 * kin.size() + static_cast<std::size_t>(free_count));
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(free_count);
    for (std::size_t c = 0; c < kin.size(); ++c) {
      const ContactKinematics& k = kin[c];
      const Mat2 kc = contact_matrix(law, k, sliding[c]);
      const std::size_t dof[6] = {3 * k.i, 3 * k.i + 1, 3 * k.i + 2, 3 * k.j, 3 * k.j + 1, 3 * k.j + 2};
      // K_local = B^T K_c B (generalised forces B^T f of the contact force, delta = B q).
      double kcb[2][6];
      for (int r = 0; r < 2; ++r)
        for (int a = 0; a < 6; ++a) kcb[r][a] = kc(r, 0) * k.b[0][a] + kc(r, 1) * k.b[1][a];
      for (int a = 0; a < 6; ++a) {
        const int row = free_index[dof[a]];
        if (row < 0) continue;
        for (int b = 0; b < 6; ++b) {
          const double v = k.b[0][a] * kcb[0][b] + k.b[1][a] * kcb[1][b];
          if (v == 0.0) continue;
          const int col = free_index[dof[b]];
          if (col >= 0)
            triplets.emplace_back(row, col, v);
          else
            rhs[row] -= v * q[static_cast<Eigen::Index>(dof[b])];  // K_fp u_p to the right
        }
      }
    }
    for (int d = 0; d < free_count; ++d) triplets.emplace_back(d, d, kRegularization * law.kn);
    SparseMatrix kff(free_count, free_count);
    kff.setFromTriplets(triplets.begin(), triplets.end());
    lu.compute(kff);
    if (lu.info() != Eigen::Success)
      throw std::runtime_error("solve_stiffness_increment: the factorisation of the stiffness matrix failed (" +
                               lu.lastErrorMessage() + ")");
    const Eigen::VectorXd uf = lu.solve(rhs);
    const double rhs_norm = rhs.norm();
    sol.residual = rhs_norm > 0.0 ? (kff * uf - rhs).norm() / rhs_norm : 0.0;
    for (std::size_t d = 0; d < 3 * n; ++d)
      if (free_index[d] >= 0) q[static_cast<Eigen::Index>(d)] = uf[free_index[d]];
    // The active set: a contact at the limit slides if the trial (sticking) increment pushes its
    // tangential force past the cap's own increment, s d f_t,trial > mu d f_n.
    // Every inconsistent contact flips at first; after kFlipAllIterations solves (the set cycles:
    // the non-associated problem need not have a unique solution) only the most inconsistent one
    // flips per solve, its violation measured as the force increment it gets wrong.
    constexpr int kFlipAllIterations = 10;
    bool changed = false;
    double worst = 0.0;
    std::size_t worst_contact = kin.size();
    for (std::size_t c = 0; c < kin.size(); ++c) {
      const ContactKinematics& k = kin[c];
      if (!k.at_limit) continue;
      const Vec2 delta = relative_displacement(k, q);
      const double dfn = -law.kn * delta.dot(k.n), dft_trial = -law.kt * delta.dot(k.t);
      const std::uint8_t slide = k.s * dft_trial > law.mu * dfn;
      if (slide == sliding[c]) continue;
      const double violation = std::abs(k.s * dft_trial - law.mu * dfn);
      if (sol.iterations <= kFlipAllIterations) {
        sliding[c] = slide;
        changed = true;
      } else if (violation > worst) {
        worst = violation;
        worst_contact = c;
      }
    }
    if (worst_contact < kin.size()) {
      sliding[worst_contact] = !sliding[worst_contact];
      changed = true;
    }
    if (!changed) {
      sol.converged = true;
      break;
    }
  }
  if (!sol.converged) sol.iterations = params.max_active_set_iterations;
  sol.ux.resize(n);
  sol.uy.resize(n);
  sol.rotation.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    sol.ux[k] = q[3 * k];
    sol.uy[k] = q[3 * k + 1];
    sol.rotation[k] = q[3 * k + 2];
  }
  sol.dfn.resize(kin.size());
  sol.dft.resize(kin.size());
  sol.sliding = sliding;
  for (std::size_t c = 0; c < kin.size(); ++c) {
    const ContactKinematics& k = kin[c];
    const Vec2 delta = relative_displacement(k, q);
    sol.dfn[c] = -law.kn * delta.dot(k.n);                                            // d f_n = -kn delta_n
    sol.dft[c] = sliding[c] ? law.mu * k.s * sol.dfn[c] : -law.kt * delta.dot(k.t);  // Coulomb, or -kt delta_t
    sol.sliding_contacts += sliding[c];
  }
  return sol;
}

World apply_increment(const World& world, const StiffnessSolution& s) {
  World w = world;
  Particles& p = w.particles;
  if (s.ux.size() != p.count() || s.dfn.size() != w.contacts.size())
    throw std::invalid_argument("apply_increment: the solution is not the world's");
  // An explicit Vec2: an Eigen expression returned by value would refer to dead temporaries.
  auto displacement_at = [&](std::uint32_t k, const Vec2& r) -> Vec2 { return Vec2(s.ux[k], s.uy[k]) + cross(s.rotation[k], r); };
  for (std::size_t c = 0; c < w.contacts.size(); ++c) {
    Contact& k = w.contacts[c];
    const Vec2 xi(p.x[k.i], p.y[k.i]);
    const Vec2 ri = k.point - xi, rj = k.point - (xi + k.branch);
    k.point += 0.5 * (displacement_at(k.i, ri) + displacement_at(k.j, rj));
    k.branch += Vec2(s.ux[k.j] - s.ux[k.i], s.uy[k.j] - s.uy[k.i]);
    k.fn += s.dfn[c];
    k.ft += s.dft[c];
    k.sliding = s.sliding[c];
  }
  for (std::size_t k = 0; k < p.count(); ++k) {
    p.x[k] += s.ux[k];
    p.y[k] += s.uy[k];
    p.theta[k] += s.rotation[k];
  }
  return w;
}

}  // namespace granbend
