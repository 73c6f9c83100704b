// The outline check behind the separation certificate (separation.hpp).
#include "separation.hpp"

#include <numbers>

namespace granbend {

bool single_arcs_join_convexly(const Particles& p, const Circles& c, const Arcs& arcs, std::uint32_t body) {
  const std::uint32_t k0 = p.circle_begin[body], n = p.circle_count[body];
  const double tol = 1e-12 * p.bound_radius[body];
  double winding = 0.0;
  for (std::uint32_t k = k0; k < k0 + n; ++k) {
    if (c.arc_count[k] != 1) return false;
    const std::uint32_t a = c.arc_begin[k];
    const double ch = arcs.cos_half[a], sh = arcs.sin_half[a];
    if (!(ch > 0.0 && ch < 1.0) || !(c.radius[k] > 0.0)) return false;
    winding += 2.0 * std::atan2(sh, ch);
    // The arc's end direction (its mid turned by +half), and the arc that must start there.
    const double mx = arcs.mid_x[a], my = arcs.mid_y[a];
    const double ex = mx * ch - my * sh, ey = my * ch + mx * sh;
    int starts = 0;
    for (std::uint32_t l = k0; l < k0 + n; ++l) {
      if (l == k) continue;
      const std::uint32_t b = c.arc_begin[l];
      const double sx = arcs.mid_x[b] * arcs.cos_half[b] + arcs.mid_y[b] * arcs.sin_half[b];
      const double sy = arcs.mid_y[b] * arcs.cos_half[b] - arcs.mid_x[b] * arcs.sin_half[b];
      if (std::abs(sx - ex) > 1e-12 || std::abs(sy - ey) > 1e-12) continue;
      // (the same point: w_k + r_k e = w_l + r_l e, in the body frame)
      const double jx = c.bx[k] + c.radius[k] * ex - (c.bx[l] + c.radius[l] * ex);
      const double jy = c.by[k] + c.radius[k] * ey - (c.by[l] + c.radius[l] * ey);
      if (std::abs(jx) > tol || std::abs(jy) > tol) return false;
      ++starts;
    }
    if (starts != 1) return false;
  }
  return std::abs(winding - 2.0 * std::numbers::pi) < 1e-9;
}

}  // namespace granbend
