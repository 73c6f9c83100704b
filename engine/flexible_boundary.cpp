#include "flexible_boundary.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "polygon.hpp"

namespace granbend {

void evaluate_contacts(World& world) {
  update_pairs(world);
  update_geometry(world);
  // collide() increments the tangential springs by kt v_t dt and caps them at the Coulomb limit;
  // with dt = 0 and the pairs restored afterwards, nothing of the state changes.
  const std::vector<NeighborPair> pairs = world.pair_list.pairs;
  const bool energy = world.energy.enabled;
  const double dt = world.dt;
  world.energy.enabled = false;
  world.dt = 0.0;
  collide(world);
  world.dt = dt;
  world.energy.enabled = energy;
  world.pair_list.pairs = pairs;
}

FlexibleBoundary convert_to_flexible(World& world, double pressure, ConversionReport* report) {
  if (!world.cell.periodic) throw std::invalid_argument("convert_to_flexible: the world is not periodic");
  ConversionReport rep;
  // Fresh pairs (a rebuild wraps the centres into the cell) and the contacts of this state.
  rebuild_pairs(world);
  evaluate_contacts(world);
  const double lx = world.cell.lx, ly = world.cell.ly;
  Particles& p = world.particles;
  const std::size_t n = p.count();
  // Which edges each particle carried force across. A contact through the left/right edge has
  // one particle on each side of the cut: after the cut both lie on the perimeter.
  std::vector<bool> x_edge(n, false), y_edge(n, false), touching(n, false);
  for (const Contact& c : world.contacts) {
    touching[c.i] = touching[c.j] = true;
    if (c.shift_x != 0) x_edge[c.i] = x_edge[c.j] = true;
    if (c.shift_y != 0) y_edge[c.i] = y_edge[c.j] = true;
  }
  // Drop every pair that reached across the cell's edges, with its history.
  std::vector<NeighborPair> kept;
  kept.reserve(world.pair_list.pairs.size());
  for (const NeighborPair& pr : world.pair_list.pairs) {
    if (pr.shift_x != 0 || pr.shift_y != 0) {
      rep.dropped_contacts += pr.slot_count;
      continue;
    }
    kept.push_back(pr);
  }
  world.pair_list.pairs = std::move(kept);
  // Open space, origin at the former cell's centre.
  FlexibleBoundary b;
  b.pressure = pressure;
  b.cell_strain_rate = {world.cell.strain_rate_x(), world.cell.strain_rate_y()};
  world.cell.periodic = false;
  world.cell.lx_rate = world.cell.ly_rate = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    p.x[k] -= 0.5 * lx;
    p.y[k] -= 0.5 * ly;
  }
  world.pair_list.valid = false;
  world.contacts.clear();
  // A particle with no contact has nothing that could ever slow it (local damping acts on the
  // net force): it stops.
  for (std::size_t k = 0; k < n; ++k)
    if (!touching[k] && (p.vx[k] != 0.0 || p.vy[k] != 0.0 || p.w[k] != 0.0)) {
      p.vx[k] = p.vy[k] = p.w[k] = 0.0;
      ++rep.stopped_contact_free;
    }
  // The ring, by angle about the cell's centre (now the origin), from the bottom-left corner.
  std::vector<std::uint32_t> ring;
  for (std::uint32_t k = 0; k < n; ++k)
    if (x_edge[k] || y_edge[k]) ring.push_back(k);
  if (ring.size() < 8) throw std::runtime_error("convert_to_flexible: fewer than 8 particles touched across the cell's edges");
  auto angle = [&](std::uint32_t k) { return wrap_angle(std::atan2(p.y[k], p.x[k]) + 0.75 * kPi); };
  std::stable_sort(ring.begin(), ring.end(), [&](std::uint32_t a, std::uint32_t c) { return angle(a) < angle(c); });
  b.chain = ring;
  for (std::uint32_t k : ring) {
    if (x_edge[k]) {
      (p.x[k] < 0.0 ? b.left : b.right).push_back(k);
      p.dof[k] = kPrescribedX | kPrescribedRotation;
    } else {
      (p.y[k] < 0.0 ? b.bottom : b.top).push_back(k);
    }
  }
  if (b.left.empty() || b.right.empty())
    throw std::runtime_error("convert_to_flexible: no particle touched across the left or right edge");
  std::vector<Vec2> poly;
  for (std::uint32_t k : ring) poly.emplace_back(p.x[k], p.y[k]);
  std::vector<bool> on_ring(n, false);
  for (std::uint32_t k : ring) on_ring[k] = true;
  for (std::size_t k = 0; k < n; ++k)
    if (!on_ring[k] && !polygon_contains(poly, {p.x[k], p.y[k]})) ++rep.outside_ring;
  rep.ring = ring.size();
  rep.sides = b.left.size() + b.right.size();
  rep.membrane = b.top.size() + b.bottom.size();
  if (report) *report = rep;
  // The contacts of the open assembly (the RVE is defined on them before any step).
  evaluate_contacts(world);
  return b;
}

void continue_cell_motion(World& world, const FlexibleBoundary& b) {
  Particles& p = world.particles;
  // Particles without contacts were stopped at the conversion and stay so.
  std::vector<bool> touching(p.count(), false);
  for (const Contact& c : world.contacts) touching[c.i] = touching[c.j] = true;
  for (std::size_t k = 0; k < p.count(); ++k) {
    if (!touching[k]) continue;
    p.vx[k] += b.cell_strain_rate.x() * (p.x[k] - b.origin.x());  // the periodic cell's affine field
    p.vy[k] += b.cell_strain_rate.y() * (p.y[k] - b.origin.y());
  }
}

void apply_flexible_boundary(World& world, const FlexibleBoundary& b) {
  Particles& p = world.particles;
  const auto& m = b.chain;
  for (std::uint32_t k : m) p.fx_ext[k] = p.fy_ext[k] = 0.0;
  // Vertical traction -p n_2 on every link of the closed ring (see the header): the link L
  // (CCW) has n_2 ds = -L_x, so it carries p L_x, half at each end.
  for (std::size_t e = 0; e < m.size(); ++e) {
    const std::uint32_t a = m[e], c = m[(e + 1) % m.size()];
    const double fy = 0.5 * b.pressure * (p.x[c] - p.x[a]);
    p.fy_ext[a] += fy;
    p.fy_ext[c] += fy;
  }
  const double ox = b.origin.x(), oy = b.origin.y();
  DampingReference& ref = world.damping_reference;
  ref.active = b.damping_follows_flow;
  if (ref.active) {
    // The mean vertical rate: v_2 = vy0 + eyy (x_2 - o_2), mass-weighted least squares.
    double m = 0.0, my = 0.0, mv = 0.0;
    for (std::size_t k = 0; k < p.count(); ++k) {
      m += p.mass[k];
      my += p.mass[k] * (p.y[k] - oy);
      mv += p.mass[k] * p.vy[k];
    }
    const double ybar = my / m, vbar = mv / m;
    double syy = 0.0, syv = 0.0;
    for (std::size_t k = 0; k < p.count(); ++k) {
      const double d = p.y[k] - oy - ybar;
      syy += p.mass[k] * d * d;
      syv += p.mass[k] * d * (p.vy[k] - vbar);
    }
    ref.origin = b.origin;
    ref.exx = b.eps_rate;
    ref.psi = b.psi_rate;
    ref.eyy = syy > 0.0 ? syv / syy : 0.0;
    ref.vy0 = vbar - ref.eyy * ybar;
  }
  for (const auto* side : {&b.left, &b.right})
    for (std::uint32_t k : *side) {
      const double x1 = p.x[k] - ox, x2 = p.y[k] - oy;
      p.vx[k] = b.eps_rate * x1 + b.psi_rate * x1 * x2;  // Eq. (1)
      p.w[k] = -b.psi_rate * x1;                          // Eq. (2)
    }
}

void step_flexible(World& world, const FlexibleBoundary& boundary) {
  apply_flexible_boundary(world, boundary);
  step(world);
}

SideReactions side_reactions(const World& world, const FlexibleBoundary& b) {
  const Particles& p = world.particles;
  SideReactions r;
  auto sum = [&](const std::vector<std::uint32_t>& side, double& force, double& moment) {
    for (std::uint32_t k : side) {
      const double rx = -(p.fx[k] + p.fx_ext[k]);  // what holds the prescribed x
      const double rm = -(p.tz[k] + p.tz_ext[k]);  // what holds the prescribed rotation
      force += rx;
      moment += -rx * (p.y[k] - b.origin.y()) + rm;  // moment about the origin of the horizontal force, plus the couple
    }
  };
  sum(b.left, r.force_left, r.moment_left);
  sum(b.right, r.force_right, r.moment_right);
  return r;
}

std::vector<ParticleRole> particle_roles(const World& world, const FlexibleBoundary& b) {
  std::vector<ParticleRole> roles(world.particles.count(), ParticleRole::Interior);
  for (const auto* m : {&b.bottom, &b.top})
    for (std::uint32_t k : *m) roles[k] = ParticleRole::Membrane;
  for (const auto* s : {&b.left, &b.right})
    for (std::uint32_t k : *s) roles[k] = ParticleRole::Side;
  return roles;
}

}  // namespace granbend
