// The cosine and sine of the particles' orientations, once a step for every shaped particle
// (update_geometry): a reduction by pi/2 and fdlibm's polynomials in plain additions and
// multiplications, vectorised, within 1 ulp of the exact values, the same bits on any vector width.
#pragma once

#include <cstddef>

namespace granbend {

// |theta| up to this is reduced in the vector loop; beyond (and NaN), std::cos and std::sin.
inline constexpr double kLargestReduced = 823550.0;  // 2^19 pi/2, rounded down

// cs[k] = cos(theta[k]), sn[k] = sin(theta[k]) for k < count.
void orientation_cos_sin(std::size_t count, const double* __restrict theta, double* __restrict cs,
                         double* __restrict sn);

}  // namespace granbend
