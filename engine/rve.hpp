#pragma once
// The freely responding sub-assembly (Section 2, Fig. 4b): every particle
// inside the flexible boundary's ring ("fully contained within (and
// surrounded by) the boundary particles"). Its peripheral particles are the
// members that touch the outside (the boundary forces act on them), in order
// along the perimeter. Two boundary variants (Fig. 4c, 4d):
//  - RveBoundary::ThroughCenters: the boundary passes through the peripheral
//    centres; boundary forces and moments are the net force and moment (about
//    the centre) of each member's contacts with outside particles, applied at
//    its centre. V = area of the polygon through the peripheral centres.
//  - RveBoundary::Encompassing: the boundary encloses the peripheral particles;
//    boundary forces are the contacts with outside particles at their contact
//    points, with no moments. V = area of the polygon through those points
//    (in the order of the peripheral chain, see encompassing_polygon).
// All positions are measured from `origin`, the centroid of the
// through-centres polygon when the RVE was defined (sigma_jki and mu_ji
// depend on the origin). V and I22 are those of the definition.
#include <cstdint>
#include <vector>

#include "flexible_boundary.hpp"

namespace granbend {

enum class RveBoundary { ThroughCenters = 0, Encompassing = 1 };
const char* to_string(RveBoundary b);

struct Rve {
  std::vector<bool> member;               // in the RVE (peripheral or interior)
  std::vector<std::uint32_t> peripheral;  // members touched from outside, CCW along the perimeter
  std::vector<std::uint32_t> interior;    // other members with contacts
  std::vector<std::uint32_t> rattlers;    // members without contacts (no forces; left out of the fits)
  Vec2 origin = Vec2::Zero();
  // Per RveBoundary variant, at definition: the area of its polygon and
  // I22 = integral of x2^2 dA over it about the through-centres centroid.
  double area[2] = {0.0, 0.0};
  double i22[2] = {0.0, 0.0};
  double mean_size = 0.0;  // of the members (the length that scales the length-weighted mismatches)
  std::size_t members() const { return peripheral.size() + interior.size() + rattlers.size(); }
};

// Needs the world's current contacts (after a step, a relaxation or the conversion).
Rve define_rve(const World& world, const FlexibleBoundary& boundary);

// Boundary polygon of a variant for the current configuration (positions
// relative to the origin, CCW).
std::vector<Vec2> rve_polygon(const World& world, const Rve& rve, RveBoundary variant);

// The encompassing polygon from the CCW chain of peripheral centres and, for each, its contact
// points with outside particles: chain particle by chain particle, each one's points in CCW
// order about its centre starting from the direction to the previous centre (the outside lies
// on the right of a CCW chain).
std::vector<Vec2> encompassing_polygon(const std::vector<Vec2>& chain, const std::vector<std::vector<Vec2>>& outside_points);

// The macro-stresses of Eqs. (5)-(8) in 2D, tension-positive:
//   sigma(j, i)        = sigma_ji  = (1/V) sum f_i x_j
//   sigma3[j][k][i]    = sigma_jki = (1/2V) sum f_i x_j x_k
//   couple[j]          = mu_j3     = (1/V) sum (m x_j - 1/2 e_3kl f_k x_l x_j)
//   torque[j]          = T_j3      = (1/V) sum m x_j
// (indices 0, 1 for 1, 2; moments only about axis 3).
struct MacroStress {
  Mat2 sigma = Mat2::Zero();
  double sigma3[2][2][2] = {};
  Vec2 couple = Vec2::Zero();
  Vec2 torque = Vec2::Zero();
  double volume = 0.0;
};

struct RveStress {
  MacroStress boundary_sum;  // over boundary forces b
  MacroStress contact_sum;   // over contacts c in the RVE and on its boundary
  // |boundary - contact| relative to each measure's own boundary value; the
  // length-weighted measures (sigma_jki, mu, T) at least relative to |sigma| times
  // the members' mean size (they vanish in a uniform state, and the encompassing
  // T is zero by construction).
  double mismatch_sigma = 0.0, mismatch_sigma3 = 0.0, mismatch_couple = 0.0, mismatch_torque = 0.0;
  double max_mismatch() const;
};

RveStress rve_stress(const World& world, const Rve& rve, RveBoundary variant);

// The affine (Voigt) bound of the RVE's incremental modulus d sigma_11 / d eps_11 over k: every
// contact touching a member deformed by the uniform strain eps_11, with no sliding and no
// relaxation, (1/(k V)) sum_c l_1^2 (kn n_1^2 + kt t_1^2) (branches centre to centre, V of the
// variant). Young's modulus at constant sigma_22 and the bending modulus are below it.
double voigt_modulus(const World& world, const Rve& rve, RveBoundary variant);

// RVE kinematics between a reference and the current configuration.
struct RveKinematics {
  Mat2 displacement_gradient = Mat2::Zero();  // (1/A) sum_edges u_i n_j |L| (boundary average), (i, j)
  double psi_112 = 0.0;                        // u_1,12 from the least-squares quadratic fit of the members
  double rotation = 0.0;                       // mean rotation of the members
  double theta_31 = 0.0, theta_32 = 0.0;       // rotation gradient from the linear fit
};
struct Configuration {
  std::vector<double> x, y, theta;
};
Configuration snapshot_configuration(const World& world);
RveKinematics rve_kinematics(const Configuration& reference, const World& current, const Rve& rve);

}  // namespace granbend
