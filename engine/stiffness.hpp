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
// What the matrix holds (the material part of the tangent):
//  - every contact is a normal spring kn and a tangential spring kt at its contact
//    point, with the lever arms of both particles (B_c maps the six degrees of freedom
//    to the relative displacement at the contact: delta = u_j + theta_j e3 x r_j - u_i
//    - theta_i e3 x r_i; K += B_c^T K_c B_c);
//  - a sliding contact's tangential force follows its normal one, d f_t = mu s d f_n
//    (s the sign of f_t), so K_c = kn n n^T + mu s kn t n^T (not symmetric);
//  - which contacts slide is an active set: a contact at the Coulomb limit slides if
//    the trial increment pushes it further (s d f_t,trial > mu d f_n), sticks otherwise;
//    the system is solved again until the set is consistent.
// Not in it yet: the geometric terms of the contact force (the rotation of the normal
// and the change of the lever arms, O(f / D), a relative O(p / k) ~ 1e-3 at the presets'
// pressure; issue 13 asks for them). Particles without contacts take no part (their
// increment is zero); zero-energy modes of the rest (the assembly's free vertical
// translation, a particle that can roll on a single contact) are closed by a shift of
// kRegularization kn on the diagonal, which changes no force of a loaded mode.
// The solver is Eigen's SparseLU with COLAMD ordering: the sliding rows make K
// unsymmetric, which rules out the Cholesky factorisations.
#include <cstdint>
#include <vector>

#include "flexible_boundary.hpp"

namespace granbend {

inline constexpr double kRegularization = 1e-10;

struct StiffnessParams {
  int max_active_set_iterations = 200;
};

// The increment of a contact state under prescribed side rates (d eps_11, d psi_112).
struct StiffnessSolution {
  std::vector<double> ux, uy, rotation;   // per particle
  std::vector<double> dfn, dft;           // per world.contacts entry, in the contact's n, t frame
  std::vector<std::uint8_t> sliding;      // per contact, in the final active set
  std::size_t free_dofs = 0, contacts = 0, limit_contacts = 0, sliding_contacts = 0;
  int iterations = 0;                     // solves until the active set was consistent
  bool converged = false;                 // the active set settled within max_active_set_iterations
  double residual = 0.0;                  // |K_ff u_f + K_fp u_p| / |K_fp u_p|
};

// Solves for the increment of the world's current contact state (world.contacts, as after
// evaluate_contacts or a step) with the boundary's sides moved by Eqs. (1)-(2) with d_eps, d_psi.
// Throws std::runtime_error if the factorisation fails.
StiffnessSolution solve_stiffness_increment(const World& world, const FlexibleBoundary& boundary, double d_eps,
                                            double d_psi, const StiffnessParams& params = {});

// The world after the increment, to first order: positions and orientations moved by the
// solution, contact forces changed by d f_n, d f_t in their frames, contact points moved with
// the mean of the two material points' displacements. The RVE measures (rve.hpp) apply to it.
World apply_increment(const World& world, const StiffnessSolution& solution);

}  // namespace granbend
