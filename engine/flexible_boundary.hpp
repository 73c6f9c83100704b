#pragma once
// Flexible boundaries (Section 2): a periodic state becomes a free assembly
// whose peripheral particles form a closed chain through their centres.
//  - Top and bottom: a membrane. A pressure p acts on the virtual links
//    between neighbouring peripheral centres: a link L = x_b - x_a (CCW order)
//    carries the force p (-L_y, L_x) (magnitude p|L|, inward normal), half at
//    each end, at the centres; these particles move and rotate freely.
//    The links along the sides carry the pressure too (choice, not stated in
//    the paper): the membrane is closed, so its loads have no net force or
//    moment and the sample, free to move vertically, does not drift. On the
//    side particles only the vertical part acts.
//  - Left and right: side particles whose horizontal velocity and spin follow
//    Eqs. (1)-(2) in rate form: v_1 = deps11/dt x_1 + dpsi112/dt x_1 x_2,
//    w_3 = -dpsi112/dt x_1; their vertical motion is free.
//  - Corners: the four chain particles extreme along the diagonals belong to
//    the sides (prescribed x and rotation) and are the ends of the membranes,
//    so each corner also takes half of the end link's pressure force.
// Coordinates: the conversion moves the origin to the centre of the former
// periodic cell, so x in Eqs. (1)-(2) is measured from the assembly's centre.
#include <cstdint>
#include <vector>

#include "world.hpp"

namespace granbend {

struct FlexibleBoundary {
  double pressure = 0.0;              // p on the membrane (sigma_22 = -p)
  std::vector<std::uint32_t> chain;   // all peripheral particles, CCW
  std::vector<std::uint32_t> bottom;  // membrane, CCW: bottom-left corner ... bottom-right corner
  // Sides: the chain from corner to corner, then every other particle that touched across that
  // edge of the periodic cell (prescribed too; they carried the horizontal stress). A membrane
  // particle near a corner may be one of them: it is then in both lists, keeps its membrane
  // load, and the horizontal part of that load goes into the side reactions like the corners'.
  std::vector<std::uint32_t> right;   // side: bottom-right corner ... top-right corner, then the others
  std::vector<std::uint32_t> top;     // membrane: top-right corner ... top-left corner
  std::vector<std::uint32_t> left;    // side: top-left corner ... bottom-left corner, then the others
  double eps_rate = 0.0, psi_rate = 0.0;  // current rates of Eqs. (1)-(2)
};

struct ConversionReport {
  std::size_t dropped_contacts = 0;   // contacts that crossed the periodic cell's edges
  std::size_t removed_particles = 0;  // rattlers or branches left outside the chain
};

// Converts a periodic world in place (keeps arrangement and the history of
// the contacts that stay). Throws std::runtime_error if no chain can be found.
FlexibleBoundary convert_to_flexible(World& world, double pressure, ConversionReport* report = nullptr);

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
  double moment_left = 0.0, moment_right = 0.0;   // sum of x2 * horizontal reaction + spin reactions
};
SideReactions side_reactions(const World& world, const FlexibleBoundary& boundary);

enum class ParticleRole : std::uint8_t { Interior, Membrane, Side };
std::vector<ParticleRole> particle_roles(const World& world, const FlexibleBoundary& boundary);

}  // namespace granbend
