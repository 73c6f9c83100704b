#include "circle_pairs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace granbend {

namespace {

// Do the masks still hold? A circle of particle i has moved since they were made by at most
// |u_i| + lever_i |dtheta_i| (u its non-affine displacement; a chord of the rotation is at most the
// arc), and the affine part of the cell's change moves a pair's centres apart by at most
// max(|ax - 1|, |ay - 1|) times their distance, which is below range + skin while the list holds
// (its own criterion, broad_phase.cpp). Two circles then approach by at most twice the largest
// particle's bound plus that; |u| <= |u_x| + |u_y| spares the square root.
bool masks_hold_for(const World& world, double largest) {
  const PairList& list = world.pair_list;
  const CirclePairMasks& m = list.circle_pairs;
  const Cell& cell = world.cell;
  const double ax = cell.periodic ? cell.lx / m.lx_built : 1.0;
  const double ay = cell.periodic ? cell.ly / m.ly_built : 1.0;
  const double affine = std::max(std::abs(ax - 1.0), std::abs(ay - 1.0)) * (list.range + list.skin);
  // (0.99: the masks' distances and these bounds carry round-off of the positions' order; a NaN
  // fails the test, and the masks are made again)
  return 2.0 * largest + affine < 0.99 * m.skin;
}

void make_masks(World& world) {
  PairList& list = world.pair_list;
  CirclePairMasks& m = list.circle_pairs;
  const Particles& p = world.particles;
  const Circles& c = world.circles;
  const std::size_t n = p.count();
  m.skin = world.params.circle_pair_skin;
  m.x_built = p.x;
  m.y_built = p.y;
  m.theta_built = p.theta;
  m.lx_built = world.cell.lx;
  m.ly_built = world.cell.ly;
  m.lever.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    double lever2 = 0.0;
    for (std::uint32_t k = p.circle_begin[i]; k < p.circle_begin[i] + p.circle_count[i]; ++k)
      lever2 = std::max(lever2, c.bx[k] * c.bx[k] + c.by[k] * c.by[k]);
    m.lever[i] = std::sqrt(lever2);
  }
  m.bits.resize(list.pairs.size());
  const double lx = world.cell.lx, ly = world.cell.ly;
  for (std::size_t q = 0; q < list.pairs.size(); ++q) {
    const NeighborPair& pair = list.pairs[q];
    const double ox = pair.shift_x * lx, oy = pair.shift_y * ly;
    const std::uint32_t ci0 = p.circle_begin[pair.i], cj0 = p.circle_begin[pair.j];
    const std::uint32_t ni = p.circle_count[pair.i], nj = p.circle_count[pair.j];
    std::uint64_t bits = 0;
    for (std::uint32_t a = 0; a < ni; ++a)
      for (std::uint32_t b = 0; b < nj; ++b) {
        const std::uint32_t ci = ci0 + a, cj = cj0 + b;
        const double ex = c.wx[cj] + ox - c.wx[ci], ey = c.wy[cj] + oy - c.wy[ci];
        const double reach = c.radius[ci] + c.radius[cj] + m.skin;
        if (ex * ex + ey * ey < reach * reach) bits |= std::uint64_t{1} << (8 * a + b);
      }
    m.bits[q] = bits;
  }
  m.pair_build = list.builds;
  m.motion_step = ~std::uint64_t{0};
  ++m.builds;
}

}  // namespace

namespace {
// Do masks apply to this world (its list keeps them, the skin is positive, the list is this world's)?
bool masks_apply(const World& world) {
  const PairList& list = world.pair_list;
  return list.valid && list.circle_pair_masks && world.params.circle_pair_skin > 0.0 &&
         list.x_built.size() == world.particles.count();
}
}  // namespace

bool circle_pair_masks_current(const World& world) {
  const PairList& list = world.pair_list;
  const CirclePairMasks& m = list.circle_pairs;
  return masks_apply(world) && m.pair_build == list.builds && m.bits.size() == list.pairs.size() &&
         m.x_built.size() == world.particles.count() && m.skin == world.params.circle_pair_skin;
}

double circle_pair_motion(const World& world, std::size_t first, std::size_t last) {
  const CirclePairMasks& m = world.pair_list.circle_pairs;
  const Particles& p = world.particles;
  if (m.x_built.size() != p.count() || m.lever.size() != p.count()) return 0.0;
  const Cell& cell = world.cell;
  const double ax = cell.periodic ? cell.lx / m.lx_built : 1.0;
  const double ay = cell.periodic ? cell.ly / m.ly_built : 1.0;
  const auto moved = [&](std::size_t i) {
    return std::abs(p.x[i] - m.x_built[i] * ax) + std::abs(p.y[i] - m.y_built[i] * ay) +
           m.lever[i] * std::abs(p.theta[i] - m.theta_built[i]);
  };
  // Four running maxima (as pair_displacement2: no one chain of dependent comparisons) and a sum
  // that carries any NaN or infinity to the result, which std::max would pass over.
  double largest[4] = {0.0, 0.0, 0.0, 0.0};
  double guard = 0.0;
  std::size_t i = first;
  for (; i + 4 <= last; i += 4)
    for (std::size_t k = 0; k < 4; ++k) {
      const double d = moved(i + k);
      largest[k] = std::max(largest[k], d);
      guard += d;
    }
  for (; i < last; ++i) {
    const double d = moved(i);
    largest[0] = std::max(largest[0], d);
    guard += d;
  }
  const double result = std::max(std::max(largest[0], largest[1]), std::max(largest[2], largest[3]));
  return std::isfinite(guard) ? result : std::numeric_limits<double>::quiet_NaN();
}

double circle_pair_motion_of_blocks(const double* block_motion, std::size_t blocks) {
  double largest = 0.0;
  for (std::size_t b = 0; b < blocks; ++b) {
    if (!std::isfinite(block_motion[b])) return std::numeric_limits<double>::quiet_NaN();
    largest = std::max(largest, block_motion[b]);
  }
  return largest;
}

void set_circle_pair_motion(World& world, double motion) {
  CirclePairMasks& m = world.pair_list.circle_pairs;
  m.motion = motion;
  m.motion_step = world.step_count;
}

void update_circle_pairs(World& world) {
  CirclePairMasks& m = world.pair_list.circle_pairs;
  m.active = false;
  const bool measured = m.motion_step == world.step_count;
  m.motion_step = ~std::uint64_t{0};  // (used once: positions may change before another evaluation)
  if (!masks_apply(world)) return;
  if (!circle_pair_masks_current(world) ||
      !masks_hold_for(world, measured ? m.motion : circle_pair_motion(world, 0, world.particles.count())))
    make_masks(world);
  m.active = true;
}

}  // namespace granbend
