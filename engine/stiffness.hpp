#pragma once
// Quasi-static probes by the tangent stiffness of the contact network (issue 13).
// For a given contact state the rate-independent response to an increment of the
// side boundary's Eqs. (1)-(2) solves one sparse linear system K_ff du_f = -K_fp du_p
// (Kuhn & Chang 2006, "Stability, bifurcation, and softening in discrete systems",
// IJSS 43; Bagi 2007, "On the concept of jammed configurations from a structural
// mechanics perspective", Granular Matter 9). Three degrees of freedom per particle
// (u_1, u_2, theta_3); a side particle's u_1 and theta_3 are prescribed by Eqs. (1)-(2)
// about the boundary's origin, its u_2 is free; membrane particles are free under the
// membrane's constant forces (the strip membrane of flexible_boundary.hpp has no load
// stiffness: a strip's force p w stays on its particle for an infinitesimal increment).
//
// What the matrix holds (K = -dG/dq, G the contacts' generalised forces on the degrees of
// freedom; every contact of the engine is between two circles: a disk, an oval's arc, a nobby's
// central circle or satellite, each with its centre of curvature C fixed in its body):
//  - the material part: a normal spring kn and a tangential spring kt at the contact point with
//    the lever arms of both particles (d f_n = -kn delta_n, d f_t = -kt delta_t, delta the
//    relative displacement of the two material points at the contact point);
//  - a sliding contact's tangential force follows its normal one, d f_t = mu s d f_n (s the sign
//    of f_t), which makes K unsymmetric;
//  - the geometric part (Kuhn & Chang 2006, Sect. 3; Bagi 2007, Eq. 14): the normal turns with
//    the line of the two centres of curvature, d phi = (dC_j - dC_i) . t / |C_j - C_i|, and takes
//    the force with it (d F = ... + d phi (f_n t - f_t n)); the contact point, midway in the
//    overlap on that line, moves with it and changes both lever arms. Both are O(f / (k rho)):
//    a relative 1e-3 at the presets' pressure, and what makes the tangent of a curved outline
//    differ from that of a flat one;
//  - the membrane's load stiffness: its strips span the sides' ends, whose x follows Eq. (1), so
//    the total p w of a strip changes with the prescribed increment (and the sides' closing loads
//    with the x-offset of their ends); a free particle's own motion leaves the membrane's forces
//    unchanged (its strips stay its own for an infinitesimal increment: the strip membrane of
//    flexible_boundary.hpp is a dead load in the free degrees of freedom). The increment is the
//    derivative of apply_flexible_boundary along the prescribed motion (exact: the strip loads are
//    piecewise linear in the sides' x), on the right-hand side.
// Loading and unloading: a contact at the Coulomb limit slides if the trial (sticking) increment
// pushes it further (s d f_t,trial > mu d f_n), sticks otherwise; the system is solved again
// until the set is consistent. Particles without contacts take no part (their increment is
// zero); zero-energy modes of the rest (the assembly's free vertical translation, a particle
// that can roll on a single contact) are closed by a shift of kRegularization kn on the
// diagonal, which changes no force of a loaded mode.
// The solver is SuiteSparse's KLU through Eigen's KLUSupport (Davis & Palamadai Natarajan 2010,
// ACM TOMS 37): the sliding rows make K unsymmetric, which rules out the Cholesky factorisations,
// and KLU is made for many small sparse LUs (measured against Eigen's SparseLU, UMFPACK and
// SuperLU in docs/stiffness.md). One state's matrix is factorised once, with every contact at the
// limit sliding; another active set differs from it by one rank-one term per contact that
// changed (a sliding contact's d f_t = mu s d f_n replaces kt's spring: K_slide - K_stick =
// -h w^T, h the generalised vector of a unit tangential force, w the gradient of mu s d f_n -
// d f_t,trial), so each set is solved by the Sherman-Morrison-Woodbury formula (Golub & Van Loan,
// 4th ed., Sect. 2.1.4) from one solve per changed contact, shared by the probes of every kind of
// that state (StiffnessSystem). The result is checked by its residual and solved directly from
// its own factorisation where that check fails. The stability measure (smallest_stability_mode)
// uses the symmetric part, factorised by SimplicialLDLT (symmetric, possibly indefinite, with
// the inertia in its diagonal).
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "flexible_boundary.hpp"

namespace granbend {

inline constexpr double kRegularization = 1e-10;

struct StiffnessParams {
  int max_active_set_iterations = 200;
  // Diagnostic switches (docs/stiffness.md measures what each term does); both on in every probe.
  bool geometric_terms = true;
  bool membrane_load_stiffness = true;
  // false: every active set factorised anew (the reference the low-rank updates are tested against).
  bool low_rank_updates = true;
  // |K u - f| / |f| above this after the low-rank updates: the set is solved from its own factors.
  double update_residual_limit = 1e-8;
  // A set that every factorised set could reach only through more new column solves than this is
  // factorised itself (a KLU factorisation with its assembly costs about 100 column solves at 1024
  // circles: docs/stiffness.md).
  std::size_t columns_per_factorisation = 100;
};

// The increment of a contact state under prescribed side rates (d eps_11, d psi_112).
struct StiffnessSolution {
  std::vector<double> ux, uy, rotation;   // per particle
  std::vector<double> dfn, dft;           // per world.contacts entry, in the contact's n, t frame
  std::vector<double> dphi;               // per contact: the normal's turn (0 without geometric terms)
  std::vector<Vec2> dpoint;               // per contact: the contact point's displacement
  std::vector<double> dfx_ext, dfy_ext;   // per particle: the membrane's load increment
  std::vector<std::uint8_t> sliding;      // per contact, in the final active set
  std::size_t free_dofs = 0, contacts = 0, limit_contacts = 0, sliding_contacts = 0;
  int iterations = 0;                     // active sets tried until one was consistent
  int factorisations = 0;                 // LU factorisations this solve made (shared ones by an earlier solve of the system are not counted)
  std::size_t column_solves = 0;          // solves with the shared factors for contacts changed (low-rank updates)
  bool refactorised = false;              // the low-rank updates missed update_residual_limit: solved directly
  bool converged = false;                 // the active set settled within max_active_set_iterations
  double residual = 0.0;                  // |K_ff u_f + K_fp u_p| / |K_fp u_p|
};

// One contact state's tangent stiffness, factorised once and shared by the increments of every
// kind (the three probes of a state solve with the same factors). Holds references: world and
// boundary must outlive it and stay unchanged.
class StiffnessSystem {
 public:
  StiffnessSystem(const World& world, const FlexibleBoundary& boundary, const StiffnessParams& params = {});
  ~StiffnessSystem();
  StiffnessSystem(const StiffnessSystem&) = delete;
  StiffnessSystem& operator=(const StiffnessSystem&) = delete;
  // The increment with the boundary's sides moved by Eqs. (1)-(2) with d_eps, d_psi.
  // Throws std::runtime_error if a factorisation fails.
  StiffnessSolution solve(double d_eps, double d_psi);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Solves for the increment of the world's current contact state (world.contacts, as after
// evaluate_contacts or a step) with the boundary's sides moved by Eqs. (1)-(2) with d_eps, d_psi
// (a StiffnessSystem of its own). Throws std::runtime_error if the factorisation fails.
StiffnessSolution solve_stiffness_increment(const World& world, const FlexibleBoundary& boundary, double d_eps,
                                            double d_psi, const StiffnessParams& params = {});

// The world after the increment, to first order: positions and orientations moved by the
// solution, contact normals turned by d phi, contact forces changed by d f_n, d f_t in their
// frames, contact points moved, membrane loads changed. The RVE measures (rve.hpp) apply to it.
World apply_increment(const World& world, const StiffnessSolution& solution);

// The membrane's load increment (d fx_ext, d fy_ext per particle) for the prescribed motion q
// (3 per particle: u_1, u_2, theta_3; only the sides' u_1 moves the loads): the one-sided
// derivative of apply_flexible_boundary along q, the strips kept by the particles that hold them.
void membrane_load_increment(const World& world, const FlexibleBoundary& boundary, const Eigen::VectorXd& q,
                             std::vector<double>& dfx, std::vector<double>& dfy);

// One contact's tangent, K_c = -dG/dq over (u_i, theta_i, u_j, theta_j) (j through its periodic
// image), G = (-F, tau_i, F, tau_j) the generalised forces of the contact force F on j, for the
// contact sticking or sliding; for tests against finite differences of the contact law.
using PairTangent = Eigen::Matrix<double, 6, 6>;
PairTangent contact_tangent(const World& world, const Contact& contact, bool sliding, bool geometric_terms = true);

// The stability measure of Kuhn & Chang (2006): the smallest eigenvalue of the symmetric part of
// the free degrees of freedom's stiffness (second-order work d^2 W = du . K_sym du), with every
// contact at the Coulomb limit sliding (the loading branch of all of them). Trivial zero modes are
// left out: particles with fewer than two contacts (after pruning, in turn, those left with fewer),
// whose own motion is free, and the free vertical translation of the assembly (its membrane holds
// a force, not a position). Found by block inverse iteration on the LDLT factors with Rayleigh-Ritz
// (Golub & Van Loan, 4th ed., Sect. 8.2); negative_eigenvalues is the inertia from those factors.
struct StabilityParams {
  int block = 4;             // vectors iterated together
  int max_iterations = 500;
  double tolerance = 1e-8;   // |K x - lambda x| / (|lambda| |x|) of the smallest pair
};
struct StabilityMode {
  double eigenvalue = 0.0;                // smallest of K_sym over kn, rotations in units of the mean size (dimensionless)
  std::vector<double> ux, uy, rotation;   // its mode per particle (rotation in radians), max(|u|, mean size |rotation|) = 1
  std::size_t free_dofs = 0, negative_eigenvalues = 0, pruned_particles = 0;
  int iterations = 0;
  bool converged = false;
};
StabilityMode smallest_stability_mode(const World& world, const FlexibleBoundary& boundary,
                                      const StabilityParams& params = {});

}  // namespace granbend
