#pragma once
// The nobbies' circle pairs: which outline circles of a pair can touch before a circle has moved by
// half of WorldParams::circle_pair_skin (pair_list.hpp, CirclePairMasks). collide tests only those
// instead of searching the bodies' circles at every step; they hold the same touches in the same
// order, so the results are the same bits (tests/test_fast_paths.cpp).
#include "world.hpp"

namespace granbend {

// The masks' bound on particles [first, last): the largest |u_x| + |u_y| + lever |dtheta| since they
// were made, NaN if some value there is not finite; 0 where no masks are kept for these particles.
// The largest of finite values is exact, so blocks combined by circle_pair_motion_of_blocks (NaN if
// any block is) give the whole range's verdict whichever threads computed them.
double circle_pair_motion(const World& world, std::size_t first, std::size_t last);
double circle_pair_motion_of_blocks(const double* block_motion, std::size_t blocks);
// Do masks apply, and were they made for this build of the list and these particles? Then a team
// may measure their motion for update_circle_pairs.
bool circle_pair_masks_current(const World& world);
// A team's measure for this step (world.step_count): update_circle_pairs uses it once instead of its
// own serial pass (step(), on the team that checks the pair list: 3-4 % of a two-thread nobby step).
void set_circle_pair_motion(World& world, double motion);
// Makes the masks again when the pair list was rebuilt or some circle may have moved by half their
// skin, and marks them active for the coming force evaluation (inactive where they do not apply:
// the list's circle_pair_masks is false, or the skin is 0).
void update_circle_pairs(World& world);

}  // namespace granbend
