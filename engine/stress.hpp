#pragma once
// Macro-stress of the periodic cell (Love-Weber / Eq. 5 as a contact sum):
// sigma_ji = (1/A) sum_c f_i l_j with l = x_q - x_p and f the force ON p BY q.
// Tension-positive (continuum convention): a compressed packing has negative
// normal stresses; `pressure` reports the compression-positive mean.
#include "world.hpp"

namespace granbend {

// stress(j, i) = (1/A) sum_c l_j f_i over the contacts of the last force
// evaluation, with branch vectors across the periodic images.
Mat2 cell_stress(const World& world);

// p = -(sigma_11 + sigma_22) / 2, compression positive.
inline double pressure(const Mat2& stress) { return -0.5 * (stress(0, 0) + stress(1, 1)); }

}  // namespace granbend
