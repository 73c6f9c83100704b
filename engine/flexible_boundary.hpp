#pragma once
// Flexible boundaries (Section 2): a periodic state becomes a free assembly
// whose peripheral particles form a closed ring through their centres.
//  - The ring is the particles that carried force across the periodic cell's
//    edges: cutting the cell open leaves exactly them on the assembly's
//    perimeter. They are ordered along the perimeter (by angle about the
//    cell's centre, which makes the ring a simple, star-shaped polygon) and
//    joined by centre-to-centre links that need no contact. No particle is
//    removed: the arrangement is retained, as the paper says.
//  - Sides: the ring particles that carried force across the left or right
//    edge (the horizontal stress reached the assembly through them), about
//    one chain per side. Their horizontal velocity and spin follow Eqs. (1)-(2)
//    in rate form, measured from `origin` (the RVE's centroid):
//      v_1 = deps11/dt x_1 + dpsi112/dt x_1 x_2,   w_3 = -dpsi112/dt x_1;
//    their vertical motion is free. A particle that crossed both a side edge
//    and the top or bottom edge (a corner) is a side particle.
//  - Membrane: the rest of the ring (top and bottom), free to move and rotate.
//    "A uniform vertical pressure applied to virtual links that joined the
//    centers": the link L = x_b - x_a (CCW) carries the vertical force
//    p L_x (downward on the top, upward on the bottom), half at each end.
//    The vertical force acts on every link of the closed ring, the side links
//    too: it is then the traction -p n_2 of a uniform sigma_22 = -p on the
//    whole boundary, with no net force or moment, so the sample, free to move
//    vertically, does not drift (top and bottom alone leave p times the
//    difference of their widths). On the sides it is small (their links are
//    nearly vertical) and only its vertical part matters.
// Coordinates: the conversion moves the origin of space to the centre of the
// former periodic cell; Eqs. (1)-(2) use `origin`, set with the RVE.
#include <cstdint>
#include <vector>

#include "world.hpp"

namespace granbend {

struct FlexibleBoundary {
  double pressure = 0.0;              // p on the membrane (sigma_22 = -p)
  Vec2 origin = Vec2::Zero();         // origin of Eqs. (1)-(2): the RVE's centroid
  std::vector<std::uint32_t> chain;   // the ring, CCW along the perimeter
  // The ring's particles by role, each list in ring order.
  std::vector<std::uint32_t> bottom;  // membrane (crossed the bottom edge only)
  std::vector<std::uint32_t> right;   // side (crossed the right edge)
  std::vector<std::uint32_t> top;     // membrane (crossed the top edge only)
  std::vector<std::uint32_t> left;    // side (crossed the left edge)
  // The periodic cell's velocity gradient diag(lx_rate/lx, ly_rate/ly) when it was converted:
  // the motion the state was in (the "continued" probes carry it on).
  Vec2 cell_strain_rate = Vec2::Zero();
  double eps_rate = 0.0, psi_rate = 0.0;  // current rates of Eqs. (1)-(2)
  // Body damping relative to the assembly's flow (world.hpp, DampingReference): Eqs. (1)-(2)
  // extended over the assembly and its mean vertical rate, fitted every step (mass-weighted least
  // squares of v_2 against x_2), as the periodic cell damps only the motion relative to its
  // affine field. For probes that continue a moving state; false: damping of the whole motion,
  // which takes a state to rest (relaxations).
  bool damping_follows_flow = false;
};

struct ConversionReport {
  std::size_t dropped_contacts = 0;   // contacts that crossed the periodic cell's edges
  std::size_t removed_particles = 0;  // always 0: the arrangement is retained
  std::size_t ring = 0, sides = 0, membrane = 0;
  std::size_t outside_ring = 0;       // non-ring particles whose centres lie outside the ring polygon
  std::size_t stopped_contact_free = 0;  // particles without contacts whose velocity was zeroed
};

// Converts a periodic world in place (keeps the arrangement, velocities and the history of the
// contacts that stay; particles without contacts are stopped, so nothing flies off with a speed
// no damping can take away). Throws std::runtime_error if the ring is too small.
FlexibleBoundary convert_to_flexible(World& world, double pressure, ConversionReport* report = nullptr);

// Adds the converted cell's affine velocity about boundary.origin to every particle that has
// contacts in world.contacts (as the conversion leaves them).
void continue_cell_motion(World& world, const FlexibleBoundary& boundary);

// Sets the membrane forces (fx_ext, fy_ext) for the current positions, and
// the side particles' prescribed velocities for the boundary's rates.
void apply_flexible_boundary(World& world, const FlexibleBoundary& boundary);

// One step with the boundary applied (membrane forces at the current positions).
void step_flexible(World& world, const FlexibleBoundary& boundary);

// Restraining reactions on the side particles (Section 2): the force and
// moment that keep the prescribed motion, i.e. minus the contact and membrane
// loads on the prescribed degrees of freedom, from the last force evaluation.
struct SideReactions {
  double force_left = 0.0, force_right = 0.0;     // sum of horizontal reactions
  double moment_left = 0.0, moment_right = 0.0;   // about the origin: -x2 * horizontal reaction + spin reactions
};
SideReactions side_reactions(const World& world, const FlexibleBoundary& boundary);

enum class ParticleRole : std::uint8_t { Interior, Membrane, Side };
std::vector<ParticleRole> particle_roles(const World& world, const FlexibleBoundary& boundary);

// Contacts and forces of the current configuration without advancing the state
// (pairs rebuilt if needed, geometry, then a force evaluation with a zero time
// step that leaves every tangential spring as it is).
void evaluate_contacts(World& world);

}  // namespace granbend
