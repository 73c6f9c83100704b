#pragma once
// Two bodies of circular arcs that are apart, proved from their support functions along the line
// of their centres, so that collide may skip the contact search of a pair that cannot touch.
//
// Why it is needed: in a loading, a third of an oval assembly's Verlet pairs have overlapping
// bounding circles and no contact, and the search tested their circle pairs and arcs at every step
// (40 % of an oval member's loading; docs/benchmarks.md, "Ovals apart").
//
// The argument. Let body A (particle i) and body B (j's image) each be convex and bounded by arcs
// of its outline circles joined with common tangents (PairList::separation_certificates checks
// this, and that no body's circles' radii differ by a factor of 2 or more). The support function of
// such a body in a unit direction u is h(u) = w_k . u + r_k, k the circle whose arc's span holds u
// (the boundary point with outer normal u lies on that arc). If
//     gap(u) = (-h_B(-u)) - h_A(u) > 0,
// the line x . u = h_A(u) separates A from B. collide's search accepts a touch of circles k (of A)
// and l (of B) only when e = w_l - w_k has max(r_k, r_l) < |e| < r_k + r_l and n = e / |e| lies on
// k's arc and -n on l's (within the arc test's slack of 1e-9 in the cosine). Then p = w_k + r_k n
// is on A's boundary with outer normal n, q = w_l - r_l n on B's, and q = p - delta n with
// delta = r_k + r_l - |e| in (0, min(r_k, r_l)). A convex body whose boundary has radii of curvature
// of at least rho contains the disc of radius rho tangent inside at any boundary point (Blaschke's
// rolling theorem), so A contains q whenever delta <= 2 rho_A; and delta < r_k < 2 rho_A when the
// body's radii differ by less than a factor 2. So q lies in both bodies and no direction has a
// positive gap. A positive gap (beyond a margin of 1e-9 of the bodies' reach, far above the slack's
// and the roundings' part) therefore means the search finds no touch: not a contact, nor a blow-up
// to name. Skipping it gives the same bits.
#include <cstddef>
#include <cstdint>

#include "particles.hpp"

namespace granbend {

// The margin a certified gap must exceed, relative to the sum of the bounding radii.
inline constexpr double kSeparationMargin = 1e-9;

// The circle of `body` whose arc's span holds the direction (dx, dy) (not normalised; d2 its squared
// length): u . mid >= cos_half as (D . mid >= 0 and (D . mid)^2 >= cos_half^2 |D|^2), without a root
// (the arcs' cos_half are positive in a world of single arcs); the first such circle, or -1.
inline std::int64_t single_arc_facing(const Particles& p, const Circles& c, const Arcs& arcs, std::uint32_t body,
                                      double dx, double dy, double d2) {
  const double cs = p.cos_theta[body], sn = p.sin_theta[body];
  const double bx = cs * dx + sn * dy, by = -sn * dx + cs * dy;  // D in the body's frame
  const std::uint32_t k0 = p.circle_begin[body], k1 = k0 + p.circle_count[body];
  for (std::uint32_t k = k0; k < k1; ++k) {
    const std::uint32_t a = c.arc_begin[k];
    const double v = bx * arcs.mid_x[a] + by * arcs.mid_y[a], ch = arcs.cos_half[a];
    if (v >= 0.0 && v * v >= ch * ch * d2) return k;
  }
  return -1;
}

// The certificate, as collide uses it: gap(u) > margin for u along the centres, from the circles
// k of i and l of j whose arcs face u and -u (either of two at a junction gives the support, up to
// roundings far below the margin): (w_l + o - w_k) . D > (r_k + r_l + margin) |D|, squared. False
// for NaN and when no arc is found.
inline bool single_arc_bodies_apart(const Particles& p, const Circles& c, const Arcs& arcs, std::uint32_t i,
                                    std::uint32_t j, double ox, double oy, double dx, double dy) {
  const double d2 = dx * dx + dy * dy;
  const std::int64_t k = single_arc_facing(p, c, arcs, i, dx, dy, d2);
  if (k < 0) return false;
  const std::int64_t l = single_arc_facing(p, c, arcs, j, -dx, -dy, d2);
  if (l < 0) return false;
  const auto ku = static_cast<std::size_t>(k), lu = static_cast<std::size_t>(l);
  const double along = (c.wx[lu] + ox - c.wx[ku]) * dx + (c.wy[lu] + oy - c.wy[ku]) * dy;
  const double reach = c.radius[ku] + c.radius[lu] + kSeparationMargin * (p.bound_radius[i] + p.bound_radius[j]);
  return along > 0.0 && along * along > reach * reach * d2;
}

// Is particle `body`'s outline one convex closed curve of its circles' arcs, each arc's end meeting
// the next arc's start with a common tangent (the same direction and point, to 1e-12 of its
// bounding radius), their spans winding once? (Each circle carries one arc.)
bool single_arcs_join_convexly(const Particles& p, const Circles& c, const Arcs& arcs, std::uint32_t body);

}  // namespace granbend
