#pragma once
// One active contact of the last force evaluation, as seen by stress sums,
// energy budgets, rendering and export.
#include <cstdint>

#include "vec2.hpp"

namespace granbend {

// Plain data (no initialisers): the narrow phase writes thousands per step.
struct Contact {
  std::uint32_t i, j;           // particles, i < j
  std::int8_t shift_x, shift_y; // j's periodic image
  std::int16_t group_i, group_j;
  Vec2 point;    // contact point, in i's frame of images
  Vec2 normal;   // unit, from i towards j
  Vec2 branch;   // x_j(image) - x_i
  double overlap;
  double fn;     // normal force magnitude (>= 0), on j along +normal
  double ft;     // tangential force on j along perp(normal)
  bool sliding;  // at the Coulomb limit
  // Force exerted on j by i (the force on i is its negative).
  Vec2 force_on_j() const { return fn * normal + ft * perp(normal); }
};

}  // namespace granbend
