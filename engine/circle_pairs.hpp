#pragma once
// The nobbies' circle pairs: which outline circles of a pair can touch before a circle has moved by
// half of WorldParams::circle_pair_skin (pair_list.hpp, CirclePairMasks). collide tests only those
// instead of searching the bodies' circles at every step; they hold the same touches in the same
// order, so the results are the same bits (tests/test_fast_paths.cpp).
#include "world.hpp"

namespace granbend {

// Makes the masks again when the pair list was rebuilt or some circle may have moved by half their
// skin, and marks them active for the coming force evaluation (inactive where they do not apply:
// the list's circle_pair_masks is false, or the skin is 0).
void update_circle_pairs(World& world);

}  // namespace granbend
