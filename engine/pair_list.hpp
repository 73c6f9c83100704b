#pragma once
// Verlet neighbour list of particle pairs with a skin, carrying the contacts'
// tangential history. Rebuilt by the broad phase only when some particle has
// moved (non-affinely) more than half the skin, or the cell has deformed by as
// much; the history moves from the old list to the new one.
#include <array>
#include <cstdint>
#include <vector>

namespace granbend {

// Nobbies can touch at up to three points; the slots leave room for the rare
// degenerate configurations with more.
inline constexpr int kMaxContactsPerPair = 6;

inline constexpr std::uint8_t kNoCircleHint = 0xFF;

struct ContactSlot {
  std::int16_t group_i = -1, group_j = -1;  // history groups (shape.hpp)
  // The outline circles (offsets within each body's) that made this contact at the last force
  // evaluation: a hint for the ovals' narrow phase (collide.cpp), not part of the state (a state
  // file does not carry it, and the step's results do not depend on it).
  std::uint8_t circle_i = kNoCircleHint, circle_j = kNoCircleHint;
  double tangential_spring = 0.0;  // ft along t = e3 x n, the spring part
};

struct NeighborPair {
  std::uint32_t i = 0, j = 0;   // i < j
  std::int8_t shift_x = 0, shift_y = 0;  // j is seen through the image j + shift * L
  std::uint8_t slot_count = 0;
  std::array<ContactSlot, kMaxContactsPerPair> slots{};
};

// Nobbies' circle pairs (circle_pairs.hpp): for every pair of the list, the outline circle pairs
// (a of i, b of j: bit 8 a + b) that were within `skin` of touching when the masks were made. No
// other circle pair of a pair can touch while every circle has moved by less than skin / 2 since,
// so collide tests only these (the same touches, in the same order, as its search).
struct CirclePairMasks {
  std::vector<std::uint64_t> bits;                   // per pair, in the list's order
  std::vector<double> x_built, y_built, theta_built;  // the particles when they were made
  std::vector<double> lever;  // per particle: the largest distance of an outline circle's centre from its centroid
  double lx_built = 0.0, ly_built = 0.0;
  double skin = 0.0;
  std::uint64_t pair_build = ~std::uint64_t{0};  // the pair-list build they were made for
  std::uint64_t builds = 0;
  bool active = false;  // they hold for this force evaluation (update_circle_pairs)
  // set_circle_pair_motion's measure, for the step it names (~0: none)
  double motion = 0.0;
  std::uint64_t motion_step = ~std::uint64_t{0};
};

struct PairList {
  std::vector<NeighborPair> pairs;   // sorted by (i, j)
  // Reference configuration of the last build, for the rebuild criterion.
  std::vector<double> x_built, y_built;
  double lx_built = 0.0, ly_built = 0.0;
  double skin = 0.0;
  double range = 0.0;   // largest centre distance that can touch + skin
  std::uint64_t builds = 0;
  bool valid = false;
  // Of the particles at the last build (collide's fast paths): every particle
  // is a disk (one outline circle, at its centre); every outline circle is a
  // full circle (disks and nobbies: no arc limits its contacts); every outline
  // circle carries one arc of half-angle below 90 degrees (ovals).
  bool all_disks = false, all_full = false, all_single_arc = false;
  // Of a world of single arcs: the bodies are convex enough (the largest ratio of two outline
  // circles' radii within one body is small against the overlap limit, collide.cpp) that a
  // contact well inside both arcs is the pair's only one, so last step's circles may be tried first.
  bool single_arc_hints = false;
  // Of a world of single arcs: every body is one convex outline of its circles' arcs joined with
  // common tangents, and no body's circles' radii differ by a factor of 2: a pair without a contact
  // whose support functions leave a gap along its centres cannot touch (separation.hpp), and
  // collide skips its search.
  bool separation_certificates = false;
  // Every outline circle is in history group 0 (disks, ovals: one convex piece a body), so that a
  // slot's groups are the circles' when they are 0 (collide's ovals' lanes compare them with 0
  // instead of loading each circle's group).
  bool one_history_group = false;
  // Of a world of full circles that is not all disks, with at most 8 circles a body: collide may
  // keep the circle pairs below (the masks' 64 bits).
  bool circle_pair_masks = false;
  CirclePairMasks circle_pairs;
  // collide's split of this build among threads (collide.cpp): thread u takes the pairs
  // [first_pair[u], first_pair[u+1]) and adds the forces of the particles [own_begin[u],
  // own_begin[u+1]), also those from incoming[u], the earlier pairs that touch them (in order).
  struct ThreadSplit {
    std::uint64_t builds = ~std::uint64_t{0};  // the build it was made for
    std::size_t pair_count = 0;
    int threads = 0;
    int style = -1;  // WorldParams::thread_split it was made with
    std::vector<std::size_t> first_pair;
    std::vector<std::uint32_t> own_begin;
    std::vector<std::vector<std::uint32_t>> incoming;
    std::vector<std::vector<std::uint32_t>> deferred;  // thread u's pairs in a later thread's incoming
    // Per pair block: 1 when its thread owns both particles of every pair and defers none of them
    // (the block then runs as the serial step runs it, without the owners' checks).
    std::vector<std::uint8_t> interior;
    bool pays = true;     // threads are faster than one (else the step runs serially)
    bool gather = false;  // ... by the gather over every contact, not by this split (ovals)
    int used = 0;         // the way the last collide took: 0 serial, 1 this split, 2 the gather
  } split;
};

}  // namespace granbend
