#include "flexible_boundary.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "outer_chain.hpp"

namespace granbend {

namespace {

// The chain between positions a and b (inclusive), walking forward (CCW).
std::vector<std::uint32_t> chain_slice(const std::vector<std::uint32_t>& chain, std::size_t a, std::size_t b) {
  std::vector<std::uint32_t> out;
  for (std::size_t k = a;; k = (k + 1) % chain.size()) {
    out.push_back(chain[k]);
    if (k == b) break;
  }
  return out;
}

// A particle that sticks out of the chain (interior angle below 90 degrees)
// is held by the membrane only through its two links: the pressure on them
// pulls it along the chord of its neighbours, and once it loses its contacts
// nothing stops it (seen: such particles flew off with ever longer links).
// Drop such spikes from the chain, repeatedly; they end up outside it and the
// conversion removes them with the other outsiders.
void prune_spikes(const World& world, std::vector<std::uint32_t>& chain) {
  const Particles& p = world.particles;
  bool changed = true;
  while (changed && chain.size() > 8) {
    changed = false;
    for (std::size_t k = 0; k < chain.size() && chain.size() > 8; ++k) {
      const std::uint32_t a = chain[(k + chain.size() - 1) % chain.size()], b = chain[k],
                          c = chain[(k + 1) % chain.size()];
      const Vec2 ba(p.x[a] - p.x[b], p.y[a] - p.y[b]), bc(p.x[c] - p.x[b], p.y[c] - p.y[b]);
      // Interior angle at b of a CCW polygon: from b->c counter-clockwise to b->a.
      double angle = std::atan2(cross(bc, ba), bc.dot(ba));
      if (angle < 0.0) angle += 2.0 * kPi;
      if (angle < 0.5 * kPi) {
        chain.erase(chain.begin() + static_cast<std::ptrdiff_t>(k));
        changed = true;
      }
    }
  }
}

}  // namespace

FlexibleBoundary convert_to_flexible(World& world, double pressure, ConversionReport* report) {
  if (!world.cell.periodic) throw std::invalid_argument("convert_to_flexible: the world is not periodic");
  ConversionReport rep;
  // Fresh pairs and contacts with the centres wrapped into the cell.
  rebuild_pairs(world);
  update_geometry(world);
  collide(world);
  const double lx = world.cell.lx, ly = world.cell.ly;
  // The particles that carried force across the left and right edges: the horizontal stress
  // reached the rest of the assembly through them, so they become side particles (prescribed x
  // and rotation) and are never removed; otherwise their load path is lost and the sample
  // unloads horizontally (seen: a 256-circle state at 15 % lost half of sigma_11 - sigma_22).
  std::vector<bool> x_crossing(world.particles.count(), false);
  for (const Contact& c : world.contacts)
    if (c.shift_x != 0) x_crossing[c.i] = x_crossing[c.j] = true;
  // Drop every pair that reached across the cell's edges, with its history.
  std::vector<NeighborPair> kept;
  for (const NeighborPair& pr : world.pair_list.pairs) {
    if (pr.shift_x != 0 || pr.shift_y != 0) {
      rep.dropped_contacts += pr.slot_count;
      continue;
    }
    kept.push_back(pr);
  }
  world.pair_list.pairs = std::move(kept);
  // The chain of the contact network without the crossing contacts.
  std::vector<bool> all(world.particles.count(), true);
  const auto graph = contact_graph(world, all);
  std::vector<std::uint32_t> chain = outer_chain(world, graph, all);
  if (chain.size() < 8) throw std::runtime_error("convert_to_flexible: no peripheral chain found (too few contacts)");
  prune_spikes(world, chain);
  std::vector<Vec2> poly;
  for (std::uint32_t k : chain) poly.emplace_back(world.particles.x[k], world.particles.y[k]);
  std::vector<bool> keep(world.particles.count(), false);
  for (std::uint32_t k : chain) keep[k] = true;
  for (std::size_t k = 0; k < world.particles.count(); ++k)
    if (!keep[k]) keep[k] = x_crossing[k] || polygon_contains(poly, {world.particles.x[k], world.particles.y[k]});
  const auto map = remove_particles(world, keep);
  for (std::uint32_t& k : chain) k = static_cast<std::uint32_t>(map[k]);
  std::vector<std::uint32_t> extra_sides;  // x-crossing particles, new indices
  for (std::size_t k = 0; k < keep.size(); ++k)
    if (x_crossing[k]) extra_sides.push_back(static_cast<std::uint32_t>(map[k]));
  rep.removed_particles = static_cast<std::size_t>(std::count(keep.begin(), keep.end(), false));
  // Open space, origin at the former cell's centre.
  world.cell.periodic = false;
  world.cell.lx_rate = world.cell.ly_rate = 0.0;
  Particles& p = world.particles;
  for (std::size_t k = 0; k < p.count(); ++k) {
    p.x[k] -= 0.5 * lx;
    p.y[k] -= 0.5 * ly;
  }
  world.pair_list.valid = false;
  world.contacts.clear();

  FlexibleBoundary b;
  b.pressure = pressure;
  b.chain = chain;
  // Corners: extreme chain particles along the diagonals.
  auto extreme = [&](double sx, double sy) {
    std::size_t best = 0;
    for (std::size_t k = 1; k < chain.size(); ++k)
      if (sx * p.x[chain[k]] + sy * p.y[chain[k]] > sx * p.x[chain[best]] + sy * p.y[chain[best]]) best = k;
    return best;
  };
  const std::size_t bl = extreme(-1, -1), br = extreme(1, -1), tr = extreme(1, 1), tl = extreme(-1, 1);
  b.bottom = chain_slice(chain, bl, br);
  b.right = chain_slice(chain, br, tr);
  b.top = chain_slice(chain, tr, tl);
  b.left = chain_slice(chain, tl, bl);
  if (b.bottom.size() + b.right.size() + b.top.size() + b.left.size() != chain.size() + 4)
    throw std::runtime_error("convert_to_flexible: the corners are not in CCW order (assembly far from square?)");
  // Then the other x-crossing particles, on the side of the centre they lie on.
  std::vector<bool> on_side(p.count(), false);
  for (const auto* side : {&b.left, &b.right})
    for (std::uint32_t k : *side) on_side[k] = true;
  for (std::uint32_t k : extra_sides) {
    if (on_side[k]) continue;
    on_side[k] = true;
    (p.x[k] < 0.0 ? b.left : b.right).push_back(k);
  }
  for (std::uint32_t k : b.left) p.dof[k] = kPrescribedX | kPrescribedRotation;
  for (std::uint32_t k : b.right) p.dof[k] = kPrescribedX | kPrescribedRotation;
  if (report) *report = rep;
  return b;
}

void apply_flexible_boundary(World& world, const FlexibleBoundary& b) {
  Particles& p = world.particles;
  const auto& m = b.chain;
  for (std::uint32_t k : m) p.fx_ext[k] = p.fy_ext[k] = 0.0;
  // The pressure acts on every link of the closed chain: a uniform pressure
  // on a closed polygon has no net force or moment, so the free vertical
  // motion of the sample has nothing to drift with. On the sides only the
  // vertical part acts (their x is prescribed; the horizontal part goes into
  // the restraining reactions).
  for (std::size_t e = 0; e < m.size(); ++e) {
    const std::uint32_t a = m[e], c = m[(e + 1) % m.size()];
    const double lx = p.x[c] - p.x[a], ly = p.y[c] - p.y[a];
    // p |L| along the inward normal (-L_y, L_x)/|L|, half at each end.
    const double fx = -0.5 * b.pressure * ly, fy = 0.5 * b.pressure * lx;
    p.fx_ext[a] += fx;
    p.fy_ext[a] += fy;
    p.fx_ext[c] += fx;
    p.fy_ext[c] += fy;
  }
  for (const auto* side : {&b.left, &b.right})
    for (std::uint32_t k : *side) {
      p.vx[k] = b.eps_rate * p.x[k] + b.psi_rate * p.x[k] * p.y[k];  // Eq. (1)
      p.w[k] = -b.psi_rate * p.x[k];                                  // Eq. (2)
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
      moment += -rx * p.y[k] + rm;  // moment about the origin of the horizontal force, plus the couple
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
