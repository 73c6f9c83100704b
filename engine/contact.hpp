#pragma once
// One active contact of the last force evaluation, as seen by stress sums,
// energy budgets, rendering and export.
#include <cstdint>

#include "vec2.hpp"

namespace granbend {

struct Contact {
  std::uint32_t i = 0, j = 0;           // particles, i < j
  std::int8_t shift_x = 0, shift_y = 0; // j's periodic image
  std::int16_t group_i = 0, group_j = 0;
  Vec2 point = Vec2::Zero();    // contact point, in i's frame of images
  Vec2 normal = Vec2::Zero();   // unit, from i towards j
  Vec2 branch = Vec2::Zero();   // x_j(image) - x_i
  double overlap = 0.0;
  double fn = 0.0;              // normal force magnitude (>= 0), on j along +normal
  double ft = 0.0;              // tangential force on j along perp(normal)
  bool sliding = false;         // at the Coulomb limit
  // Force exerted on j by i (the force on i is its negative).
  Vec2 force_on_j() const { return fn * normal + ft * perp(normal); }
};

}  // namespace granbend
