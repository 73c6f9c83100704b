// Narrow phase and contact forces: for each Verlet pair, every touching pair of
// outline circles whose contact direction lies on an arc of both bodies is a
// contact; the linear-frictional law (contact_law.hpp) gives its force.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "world.hpp"

namespace granbend {

namespace {

struct Touch {
  std::int16_t gi, gj;
  double nx, ny;     // unit normal from i's circle to j's circle
  double overlap;
  double px, py;     // contact point (midway between the two surfaces)
};

// Is the world direction (nx, ny) on one of the circle's arcs? Arcs hold their
// mid-direction in the body frame; rotate the direction into it.
inline bool on_arc(const Arcs& arcs, std::uint32_t begin, std::uint32_t count, double cs, double sn, double nx,
                   double ny) {
  const double bx = cs * nx + sn * ny, by = -sn * nx + cs * ny;
  for (std::uint32_t a = begin; a < begin + count; ++a)
    if (bx * arcs.mid_x[a] + by * arcs.mid_y[a] >= arcs.cos_half[a]) return true;
  return false;
}

[[noreturn]] void overlap_blowup(const World& world, std::uint32_t i, std::uint32_t j, double overlap, double r) {
  std::ostringstream msg;
  msg << "overlap " << overlap << " between particles " << i << " and " << j << " exceeds overlap_limit * radius = "
      << world.params.overlap_limit * r << " (time step too large, loading too fast, or overlapping input)";
  throw NumericalBlowup(world.step_count, i, msg.str());
}

}  // namespace

void collide(World& world) {
  Particles& p = world.particles;
  const Circles& c = world.circles;
  const Arcs& arcs = world.arcs;
  const Cell& cell = world.cell;
  const ContactLaw& law = world.params.law;
  const double dt = world.dt;
  const double overlap_limit = world.params.overlap_limit;
  const bool damped = law.normal_damping_ratio > 0.0 || law.tangential_damping_ratio > 0.0;
  const double erx = cell.periodic ? cell.strain_rate_x() : 0.0;
  const double ery = cell.periodic ? cell.strain_rate_y() : 0.0;

  std::fill(p.fx.begin(), p.fx.end(), 0.0);
  std::fill(p.fy.begin(), p.fy.end(), 0.0);
  std::fill(p.tz.begin(), p.tz.end(), 0.0);
  world.contacts.clear();

  for (NeighborPair& pair : world.pair_list.pairs) {
    const std::uint32_t i = pair.i, j = pair.j;
    const double ox = pair.shift_x * cell.lx, oy = pair.shift_y * cell.ly;
    const double dx = p.x[j] + ox - p.x[i], dy = p.y[j] + oy - p.y[i];
    const double reach = p.bound_radius[i] + p.bound_radius[j];
    if (dx * dx + dy * dy >= reach * reach) {
      pair.slot_count = 0;
      continue;
    }
    Touch touch[kMaxContactsPerPair];
    int touches = 0;
    const std::uint32_t ci_end = p.circle_begin[i] + p.circle_count[i];
    const std::uint32_t cj_end = p.circle_begin[j] + p.circle_count[j];
    for (std::uint32_t ci = p.circle_begin[i]; ci < ci_end; ++ci) {
      for (std::uint32_t cj = p.circle_begin[j]; cj < cj_end; ++cj) {
        const double ex = c.wx[cj] + ox - c.wx[ci], ey = c.wy[cj] + oy - c.wy[ci];
        const double rsum = c.radius[ci] + c.radius[cj];
        const double d2 = ex * ex + ey * ey;
        if (d2 >= rsum * rsum || d2 == 0.0) continue;
        const double dist = std::sqrt(d2);
        const double nx = ex / dist, ny = ey / dist;
        if (!on_arc(arcs, c.arc_begin[ci], c.arc_count[ci], p.cos_theta[i], p.sin_theta[i], nx, ny)) continue;
        if (!on_arc(arcs, c.arc_begin[cj], c.arc_count[cj], p.cos_theta[j], p.sin_theta[j], -nx, -ny)) continue;
        const double overlap = rsum - dist;
        if (overlap > overlap_limit * std::min(c.radius[ci], c.radius[cj]))
          overlap_blowup(world, i, j, overlap, std::min(c.radius[ci], c.radius[cj]));
        const auto gi = static_cast<std::int16_t>(c.group[ci]), gj = static_cast<std::int16_t>(c.group[cj]);
        const double reach_i = c.radius[ci] - 0.5 * overlap;
        Touch t{gi, gj, nx, ny, overlap, c.wx[ci] + nx * reach_i, c.wy[ci] + ny * reach_i};
        // One contact per pair of history groups: keep the deepest (a convex
        // oval's arcs share a group, and only one of them truly touches).
        int same = -1;
        for (int k = 0; k < touches; ++k)
          if (touch[k].gi == gi && touch[k].gj == gj) same = k;
        if (same >= 0) {
          if (overlap > touch[same].overlap) touch[same] = t;
        } else if (touches < kMaxContactsPerPair) {
          touch[touches++] = t;
        }
      }
    }

    std::array<ContactSlot, kMaxContactsPerPair> slots{};
    for (int k = 0; k < touches; ++k) {
      const Touch& t = touch[k];
      double spring = 0.0;  // a new contact starts with a relaxed tangential spring
      for (int s = 0; s < pair.slot_count; ++s)
        if (pair.slots[s].group_i == t.gi && pair.slots[s].group_j == t.gj) spring = pair.slots[s].tangential_spring;
      // Lever arms from the centres to the contact point.
      const double rix = t.px - p.x[i], riy = t.py - p.y[i];
      const double rjx = t.px - (p.x[j] + ox), rjy = t.py - (p.y[j] + oy);
      // Velocity of j's surface relative to i's at the contact, with the
      // affine velocity difference of the deforming cell.
      const double vrx = (p.vx[j] - p.w[j] * rjy) - (p.vx[i] - p.w[i] * riy) + erx * dx;
      const double vry = (p.vy[j] + p.w[j] * rjx) - (p.vy[i] + p.w[i] * rix) + ery * dy;
      const double tx = -t.ny, ty = t.nx;
      const double vn = vrx * t.nx + vry * t.ny;
      const double vt = vrx * tx + vry * ty;
      double fn = law.kn * t.overlap;  // f_n = kn * overlap
      double ft_damp = 0.0;
      if (damped) {
        const double m_eff = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
        fn -= 2.0 * law.normal_damping_ratio * std::sqrt(m_eff * law.kn) * vn;  // dashpot c = 2 zeta sqrt(m* k)
        ft_damp = -2.0 * law.tangential_damping_ratio * std::sqrt(m_eff * law.kt) * vt;
      }
      fn = std::max(fn, 0.0);  // contacts carry no tension
      spring -= law.kt * vt * dt;  // incremental tangential spring
      double ft = spring + ft_damp;
      const double limit = law.mu * fn;  // Coulomb: |ft| <= mu fn
      bool sliding = false;
      if (std::abs(ft) > limit) {
        ft = std::copysign(limit, ft);
        spring = ft;
        sliding = true;
      }
      slots[k] = ContactSlot{t.gi, t.gj, spring};
      const double fx = fn * t.nx + ft * tx, fy = fn * t.ny + ft * ty;  // on j by i
      p.fx[j] += fx;
      p.fy[j] += fy;
      p.tz[j] += rjx * fy - rjy * fx;
      p.fx[i] -= fx;
      p.fy[i] -= fy;
      p.tz[i] -= rix * fy - riy * fx;
      Contact out;
      out.i = i;
      out.j = j;
      out.shift_x = pair.shift_x;
      out.shift_y = pair.shift_y;
      out.group_i = t.gi;
      out.group_j = t.gj;
      out.point = {t.px, t.py};
      out.normal = {t.nx, t.ny};
      out.branch = {dx, dy};
      out.overlap = t.overlap;
      out.fn = fn;
      out.ft = ft;
      out.sliding = sliding;
      world.contacts.push_back(out);
    }
    pair.slot_count = static_cast<std::uint8_t>(touches);
    pair.slots = slots;
  }
}

}  // namespace granbend
