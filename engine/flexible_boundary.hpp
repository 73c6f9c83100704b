#pragma once
// Flexible boundaries (Section 2): a periodic state becomes a free assembly
// with "an irregular flexible boundary that passed from center to center of the
// peripheral particles around an assembly's perimeter".
//  - The ring: the cell is cut open along its edges (the contacts across them
//    are dropped) and the ring is the outer face of the proximity graph of all
//    particles (neighbours whose surfaces are within kRingGap mean sizes), so
//    every particle on the perimeter is on it, touching or not, and its
//    centre-to-centre links are short: no surface particle is left outside
//    the membrane's reach (with the particles that carried force across the
//    edges alone, a 256-circle state at 15 % had 8 membrane particles with
//    links up to 3 D, and a free surface particle was squeezed out). No
//    particle is removed: the arrangement is retained, as the paper says. The
//    perimeter is found again whenever particles have moved (at each rebuild
//    of the pair list), as in the flexible boundaries of Cheung and O'Sullivan
//    (2008): a membrane that kept its first particles would push one lying in
//    a dent between its neighbours into the sample with p times their spacing
//    (seen: a corner particle pushed 5 D in) and one that came out of line out
//    of it; with the perimeter found again, such a particle leaves the ring.
//  - Sides ("the left and right sides ... (i.e., chains of particles)"): the
//    ring between the extreme particles, by angle about the centre, that
//    carried force across the left or right edge: the horizontal stress reached
//    the assembly through them. Their horizontal velocity and spin follow
//    Eqs. (1)-(2) in rate form, measured from `origin` (the RVE's centroid):
//      v_1 = deps11/dt x_1 + dpsi112/dt x_1 x_2,   w_3 = -dpsi112/dt x_1;
//    their vertical motion is free.
//  - Membrane: the rest of the ring (top and bottom), free to move and rotate,
//    under "a uniform vertical pressure applied to virtual links that joined the
//    centers of neighboring peripheral boundary particles". The pressure acts
//    on what it touches: in each vertical strip of width w (kStripWidth mean
//    sizes) between the sides' top ends (their highest particles), the ring
//    particle with a contact whose bounding circle reaches highest takes the force p w
//    downward, and between the bottom ends the one reaching lowest p w upward
//    (a strip that none reaches is bridged to its nearest neighbour's). This is
//    the traction -p n_2 of sigma_22 = -p on the top and bottom; the sides
//    close the boundary with that of their links, p times the x-offset of
//    their ends, in equal shares over their particles with contacts (a
//    contact-free one has nothing to hold a load with) (vertical: their x is
//    prescribed), so the loads have no net force and the sample, free to move
//    vertically, does not drift. Links between centres were tried first and fail on their
//    own geometry: a particle lying in a dent between its ring neighbours is
//    pushed into the sample with p times their spacing (seen: a corner particle
//    pushed 5 D in), one whose neighbours come into reversed order along x is
//    pushed out of it (seen: a nobby rising off the top at 1e-3 D per unit
//    time), and the links along the sides push their end particles off the
//    corners. A pressure on what it touches pushes a particle that stands out
//    back in, and one lying in a dent not at all.
// Coordinates: the conversion moves the origin of space to the centre of the
// former periodic cell; Eqs. (1)-(2) use `origin`, set with the RVE.
#include <cstdint>
#include <vector>

#include "world.hpp"

namespace granbend {

// Largest gap between the surfaces of two neighbours on the ring, in mean particle sizes: wide
// enough for loose surface particles to join the ring, below the smallest size (0.56 D), so no
// particle passes between two neighbours on it.
inline constexpr double kRingGap = 0.5;
// Width of the membrane's strips, in mean particle sizes: its force on a particle changes by
// p w as the particle moves past a strip's centre, 2 % of p D.
inline constexpr double kStripWidth = 0.02;

struct FlexibleBoundary {
  double pressure = 0.0;              // p on the membrane (sigma_22 = -p)
  Vec2 origin = Vec2::Zero();         // origin of Eqs. (1)-(2): the RVE's centroid
  std::vector<std::uint32_t> chain;   // the ring, CCW along the perimeter
  // The ring's particles by role, each list in ring order.
  std::vector<std::uint32_t> bottom;  // membrane, below the centre
  std::vector<std::uint32_t> right;   // side
  std::vector<std::uint32_t> top;     // membrane, above the centre
  std::vector<std::uint32_t> left;    // side
  // The periodic cell's velocity gradient diag(lx_rate/lx, ly_rate/ly) when it was converted:
  // the motion the state was in (the "continued" probes carry it on).
  Vec2 cell_strain_rate = Vec2::Zero();
  double eps_rate = 0.0, psi_rate = 0.0;  // current rates of Eqs. (1)-(2)
  std::uint64_t ring_builds = 0;          // pair-list build the ring was made at
  double strip_width = 0.0;               // of the membrane's strips (kStripWidth mean sizes)
  // Per particle, 1 if it touched another at the last ring refresh: only these take the
  // membrane's and the sides' loads (empty: all do).
  std::vector<std::uint8_t> load_bearing;
  // Body damping relative to the boundary's flow (world.hpp, DampingReference): Eqs. (1)-(2)
  // extended over the assembly and, vertically, the periodic cell's rate at the conversion, as
  // the periodic cell damps only the motion relative to its affine field. For probes that
  // continue a moving state; false: damping of the whole motion, which takes a state to rest
  // (relaxations). The vertical rate is held fixed: the membrane holds a force, not a rate,
  // and a reference that followed the sample's own vertical motion left it undamped (seen: a
  // 256-circle state at 15 % whose bottom membrane fell off at 0.1 D per unit time); damping
  // all the vertical motion drags the dilatancy (sums 1-4 % apart at 1024 particles).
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

// The ring again from the current positions (the sides stay as they are): a particle pushed into
// the sample leaves the perimeter, one squeezed out joins it.
void refresh_ring(World& world, FlexibleBoundary& boundary);

// One step with the boundary applied (membrane forces at the current positions), after
// refresh_ring whenever the pair list has been rebuilt since the ring was made.
void step_flexible(World& world, FlexibleBoundary& boundary);
// step_flexible `steps` times, with contact records (World::contacts_wanted) at the last step only,
// for a caller that reads them after the run (a step that rebuilds its pairs records them anyway:
// the ring's next refresh reads them).
void advance_flexible(World& world, FlexibleBoundary& boundary, std::uint64_t steps);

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
