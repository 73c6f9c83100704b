// The cosine and sine of the particles' orientations (orientation_trig.hpp). Compiled with
// -ffp-contract=off (engine/CMakeLists.txt): only IEEE additions and multiplications, each rounded
// once, so that the AVX2 clone, the SSE2 code and a scalar evaluation give the same bits.
#include "orientation_trig.hpp"

#include <bit>
#include <cmath>
#include <cstdint>

namespace granbend {

namespace {

// Cody-Waite reduction by pi/2 in three parts (fdlibm's e_rem_pio2.c, Sun Microsystems 1993): the
// first two of 33 bits, so that n pio2_1 and n pio2_2 are exact for |n| < 2^20, and the rest,
// pio2_2t = pi/2 - pio2_1 - pio2_2 to 53 bits: x - n pi/2 to about 2^-120 n.
constexpr double kInvPio2 = 6.36619772367581382433e-01;
constexpr double kPio2_1 = 1.57079632673412561417e+00;
constexpr double kPio2_2 = 6.07710050630396597660e-11;
constexpr double kPio2_2t = 2.02226624879595063154e-21;
constexpr double kRoundShift = 6755399441055744.0;  // 1.5 * 2^52: x + it rounds x to an integer (ties to even)

// fdlibm's minimax polynomials on [-pi/4, pi/4] (FreeBSD k_sin.c, k_cos.c: errors below 1 ulp).
constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                 S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                 S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                 C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                 C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;

}  // namespace

__attribute__((target_clones("avx2", "default"))) void orientation_cos_sin(std::size_t count,
                                                                         const double* __restrict theta,
                                                                         double* __restrict cs, double* __restrict sn) {
  for (std::size_t k = 0; k < count; ++k) {
    const double x = theta[k];
    const double shifted = x * kInvPio2 + kRoundShift;
    const double fn = shifted - kRoundShift;  // nearest integer to x / (pi/2)
    const std::uint64_t quadrant = std::bit_cast<std::uint64_t>(shifted);  // (its low bits: fn mod 4)
    // x - fn pi/2 = y + yy: r and w2 exact, r - w2 by Knuth's two-sum, the third part's product
    // into the tail.
    const double r = x - fn * kPio2_1, w2 = fn * kPio2_2, w3 = fn * kPio2_2t;
    const double hi = r - w2, back = hi - r;
    const double lo = ((r - (hi - back)) - (w2 + back)) - w3;
    const double y = hi + lo, yy = (hi - y) + lo;
    // fdlibm's __kernel_sin(y, yy, 1) and __kernel_cos(y, yy).
    const double z = y * y, w = z * z;
    const double rs = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6), v = z * y;
    const double s = y - ((z * (0.5 * yy - v * rs) - yy) - v * S1);
    const double rc = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    const double hz = 0.5 * z, one_minus = 1.0 - hz;
    const double c = one_minus + (((1.0 - one_minus) - hz) + (z * rc - y * yy));
    // x = fn pi/2 + y: (cos, sin) of x by the quadrant, fn mod 4 = 0, 1, 2, 3:
    // (c, s), (-s, c), (-c, -s), (s, -c).
    const bool odd = (quadrant & 1u) != 0;
    const double cos_abs = odd ? s : c, sin_abs = odd ? c : s;
    cs[k] = ((quadrant + 1u) & 2u) != 0 ? -cos_abs : cos_abs;
    sn[k] = x == 0.0 ? x : (quadrant & 2u) != 0 ? -sin_abs : sin_abs;  // (sin(-0) = -0)
  }
  // Beyond |x| = 2^19 pi/2 the reduction's products are no longer exact: libm, rarely.
  for (std::size_t k = 0; k < count; ++k)
    if (!(std::abs(theta[k]) <= kLargestReduced)) {
      cs[k] = std::cos(theta[k]);
      sn[k] = std::sin(theta[k]);
    }
}

}  // namespace granbend
