#include "flexible_boundary.hpp"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "outer_chain.hpp"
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

namespace {

double mean_particle_size(const World& world) {
  double mean_size = 0.0;
  for (double d : world.particles.size) mean_size += d;
  return mean_size / static_cast<double>(world.particles.count());
}

// The outer face of the proximity graph of the open assembly (flexible_boundary.hpp, kRingGap).
std::vector<std::uint32_t> perimeter_chain(const World& world) {
  const std::vector<bool> all(world.particles.count(), true);
  return outer_chain(world, proximity_graph(world, kRingGap * mean_particle_size(world)), all);
}

// The ring and its membrane: every non-side particle of the perimeter, above or below the origin.
void set_ring(const World& world, FlexibleBoundary& b, std::vector<std::uint32_t> perimeter) {
  const Particles& p = world.particles;
  b.chain = std::move(perimeter);
  b.top.clear();
  b.bottom.clear();
  for (std::uint32_t k : b.chain)
    if (!(p.dof[k] & kPrescribedX)) (p.y[k] < b.origin.y() ? b.bottom : b.top).push_back(k);
  b.ring_builds = world.pair_list.builds;
  // Which particles carry the boundary's loads until the ring is found again: those touching now.
  b.load_bearing.assign(p.count(), 0);
  for (const Contact& c : world.contacts) b.load_bearing[c.i] = b.load_bearing[c.j] = 1;
}

// Strips [lo, hi] under the circle (xk, yk, r) of particle k: each strip's height h of the circle
// at the strip's centre, and the circle as the strip's winner where h beats the strip's reach. The
// loop is branch-free so that GCC vectorises it (AVX2 where the processor has it, without FMA, and
// the file compiled with -ffp-contract=off: each strip's value is the scalar expression's, bit for
// bit; -fno-math-errno lets the square root vectorise, max(0, .) keeps its argument >= 0). The
// membrane's strips were 15 % of a 256-circle member's time.
// (winner in 64 bits, the width of the doubles' lanes)
__attribute__((target_clones("avx2", "default"))) void reach_strips(double* __restrict reach,
                                                                    std::uint64_t* __restrict winner, std::size_t lo,
                                                                    std::size_t end, double x0, double w, double xk,
                                                                    double yk, double r, std::uint64_t k) {
  const double r2 = r * r;
  // (a 32-bit index: its conversion to double vectorises without AVX-512; strips are far fewer)
  for (auto j = static_cast<std::int32_t>(lo); j < static_cast<std::int32_t>(end); ++j) {
    const double dx = x0 + (static_cast<double>(j) + 0.5) * w - xk;
    const double a = r2 - dx * dx;
    const double h = yk + std::sqrt(a > 0.0 ? a : 0.0);
    const bool wins = h > reach[j];
    reach[j] = wins ? h : reach[j];
    winner[j] = wins ? k : winner[j];
  }
}

}  // namespace

void refresh_ring(World& world, FlexibleBoundary& b) {
  std::vector<std::uint32_t> perimeter = perimeter_chain(world);
  if (perimeter.size() >= 8) set_ring(world, b, std::move(perimeter));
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
  std::vector<bool> x_edge(n, false), touching(n, false);
  for (const Contact& c : world.contacts) {
    touching[c.i] = touching[c.j] = true;
    if (c.shift_x != 0) x_edge[c.i] = x_edge[c.j] = true;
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
  // Sides: the perimeter between the extreme particles (by angle about the centre) that carried
  // force across that edge, on the ring at the conversion; prescribed from then on.
  auto angle_right = [&](std::uint32_t k) { return std::atan2(p.y[k], p.x[k]); };                 // (-pi, pi]
  auto angle_left = [&](std::uint32_t k) { return wrap_angle(std::atan2(p.y[k], p.x[k])); };      // [0, 2 pi)
  double r_lo = 1e300, r_hi = -1e300, l_lo = 1e300, l_hi = -1e300;
  for (std::uint32_t k = 0; k < n; ++k) {
    if (!x_edge[k]) continue;
    if (p.x[k] >= 0.0) {
      r_lo = std::min(r_lo, angle_right(k));
      r_hi = std::max(r_hi, angle_right(k));
    } else {
      l_lo = std::min(l_lo, angle_left(k));
      l_hi = std::max(l_hi, angle_left(k));
    }
  }
  const std::vector<std::uint32_t> perimeter = perimeter_chain(world);
  if (perimeter.size() < 8) throw std::runtime_error("convert_to_flexible: no ring of at least 8 peripheral particles");
  for (std::uint32_t k : perimeter) {
    const bool right = p.x[k] >= 0.0 && angle_right(k) >= r_lo && angle_right(k) <= r_hi;
    const bool left = p.x[k] < 0.0 && angle_left(k) >= l_lo && angle_left(k) <= l_hi;
    if (!right && !left) continue;
    (right ? b.right : b.left).push_back(k);
    p.dof[k] = kPrescribedX | kPrescribedRotation;
  }
  if (b.left.empty() || b.right.empty())
    throw std::runtime_error("convert_to_flexible: no particle touched across the left or right edge");
  set_ring(world, b, perimeter);
  b.strip_width = kStripWidth * mean_particle_size(world);
  std::vector<Vec2> poly;
  for (std::uint32_t k : b.chain) poly.emplace_back(p.x[k], p.y[k]);
  std::vector<bool> on_ring(n, false);
  for (std::uint32_t k : b.chain) on_ring[k] = true;
  for (std::size_t k = 0; k < n; ++k)
    if (!on_ring[k] && !polygon_contains(poly, {p.x[k], p.y[k]})) ++rep.outside_ring;
  rep.ring = b.chain.size();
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
  std::fill(p.fx_ext.begin(), p.fx_ext.end(), 0.0);
  std::fill(p.fy_ext.begin(), p.fy_ext.end(), 0.0);
  // The membrane's pressure on what it touches (see the header): in each vertical strip between
  // the sides' top ends, the ring particle whose bounding circle reaches highest takes p w
  // downward; between their bottom ends, the one reaching lowest p w upward.
  auto extreme = [&](const std::vector<std::uint32_t>& side, double sign) {
    return *std::max_element(side.begin(), side.end(),
                             [&](std::uint32_t a, std::uint32_t c) { return sign * p.y[a] < sign * p.y[c]; });
  };
  // Only particles that touch another carry the membrane's and the sides' loads: a contact-free
  // one (a rattler on the surface) has nothing to hold a load with and would fly under it (seen:
  // side rattlers of a 256-nobby state at 0 % sliding at 7e-4 D per unit time, 40 times the flow).
  // The set is the one of the last ring refresh (FlexibleBoundary::load_bearing): taken afresh at
  // every step, a particle at the edge of a contact switched its load on and off and a relaxed
  // 120-disk bending probe never settled (force ratio 1.7-4.6e-4 after 2e6 steps).
  auto touching = [&](std::uint32_t k) { return b.load_bearing.empty() || b.load_bearing[k] != 0; };
  const std::uint32_t tl = extreme(b.left, 1.0), bl = extreme(b.left, -1.0);
  const std::uint32_t tr = extreme(b.right, 1.0), br = extreme(b.right, -1.0);
  constexpr std::uint64_t kNone = UINT64_MAX;
  auto press = [&](double x0, double x1, double sign) {  // sign -1: the top (reaching highest)
    if (!(x1 > x0) || !(b.strip_width > 0.0)) return;
    const auto strips = static_cast<std::size_t>(std::ceil((x1 - x0) / b.strip_width));
    const double w = (x1 - x0) / static_cast<double>(strips);
    std::vector<double> reach(strips, -1e300);
    std::vector<std::uint64_t> winner(strips, kNone);
    for (std::uint32_t k : b.chain) {
      if (!touching(k)) continue;
      if ((p.y[k] < b.origin.y()) != (sign > 0.0)) continue;  // the top's strips are the upper half's to reach
      const double r = p.bound_radius[k], xk = p.x[k], yk = -sign * p.y[k];  // the top's height, or minus the bottom's depth
      // Strips whose centres x0 + (j + 1/2) w lie within the circle's shadow.
      const double lo = std::max(0.0, std::ceil((xk - r - x0) / w - 0.5));
      const double hi = std::min(static_cast<double>(strips) - 1.0, std::floor((xk + r - x0) / w - 0.5));
      if (hi >= lo)
        reach_strips(reach.data(), winner.data(), static_cast<std::size_t>(lo), static_cast<std::size_t>(hi) + 1, x0, w, xk,
                     yk, r, k);
    }
    // A strip that no ring particle reaches (a gap between two of them) is bridged: its share goes
    // to the nearest reached strip's particle, the left one at equal distance. The nearest reached
    // strip on each side comes from one sweep each way (a search outward from every strip cost
    // strips x gap: seen, 59 % of a stiffness probe and 24 % of a continued probe's steps at 1024).
    // (The loads are added in strip order, as before, so that the sums round the same.)
    std::vector<std::size_t> right_reached(strips, SIZE_MAX);
    for (std::size_t j = strips, next = SIZE_MAX; j-- > 0;) right_reached[j] = next = winner[j] != kNone ? j : next;
    // (A run of strips with one particle is added in a register, the same additions in the same
    // order: through memory each waited for the last one's store, half of this function's time.)
    const double load = sign * b.pressure * w;
    std::uint64_t target = kNone;
    double sum = 0.0;
    for (std::size_t j = 0, left = SIZE_MAX; j < strips; ++j) {
      if (winner[j] != kNone) left = j;
      const std::size_t right = right_reached[j];
      const std::size_t from = left != SIZE_MAX && (right == SIZE_MAX || j - left <= right - j) ? left : right;
      if (from == SIZE_MAX) continue;
      if (winner[from] != target) {
        if (target != kNone) p.fy_ext[target] = sum;
        target = winner[from];
        sum = p.fy_ext[target];
      }
      sum += load;
    }
    if (target != kNone) p.fy_ext[target] = sum;
  };
  press(p.x[tl], p.x[tr], -1.0);
  press(p.x[bl], p.x[br], 1.0);
  // The sides close the boundary: the traction of their links, p times the x-offset between their
  // ends, in equal shares over their particles, so that the loads have no net force.
  auto share = [&](const std::vector<std::uint32_t>& side, double force) {
    std::size_t n = 0;
    for (std::uint32_t k : side) n += touching(k);
    for (std::uint32_t k : side)
      if (touching(k) || n == 0) p.fy_ext[k] += force / static_cast<double>(n ? n : side.size());
  };
  share(b.right, b.pressure * (p.x[tr] - p.x[br]));
  share(b.left, b.pressure * (p.x[bl] - p.x[tl]));
  const double ox = b.origin.x(), oy = b.origin.y();
  DampingReference& ref = world.damping_reference;
  ref.active = b.damping_follows_flow;
  ref.origin = b.origin;
  ref.exx = b.eps_rate;
  ref.psi = b.psi_rate;
  ref.eyy = b.cell_strain_rate.y();
  for (const auto* side : {&b.left, &b.right})
    for (std::uint32_t k : *side) {
      const double x1 = p.x[k] - ox, x2 = p.y[k] - oy;
      if (p.dof[k] & kPrescribedX) p.vx[k] = b.eps_rate * x1 + b.psi_rate * x1 * x2;  // Eq. (1)
      if (p.dof[k] & kPrescribedRotation) p.w[k] = -b.psi_rate * x1;                  // Eq. (2)
    }
}

void step_flexible(World& world, FlexibleBoundary& boundary) {
  // The perimeter changes as particles move; the pair list is rebuilt when one has moved half the
  // skin, and so is the ring.
  if (world.pair_list.builds != boundary.ring_builds) refresh_ring(world, boundary);
  apply_flexible_boundary(world, boundary);
  step(world);
}

void advance_flexible(World& world, FlexibleBoundary& boundary, std::uint64_t steps) {
  const ContactsWantedScope restore(world);
  for (std::uint64_t s = 0; s < steps; ++s) {
    world.contacts_wanted = s + 1 == steps;
    step_flexible(world, boundary);
  }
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
