#include "circle_pairs.hpp"

#include <algorithm>
#include <cmath>

namespace granbend {

namespace {

// Do the masks still hold? A circle of particle i has moved since they were made by at most
// |u_i| + lever_i |dtheta_i| (u its non-affine displacement; a chord of the rotation is at most the
// arc), and the affine part of the cell's change moves a pair's centres apart by at most
// max(|ax - 1|, |ay - 1|) times their distance, which is below range + skin while the list holds
// (its own criterion, broad_phase.cpp). Two circles then approach by at most twice the largest
// particle's bound plus that; |u| <= |u_x| + |u_y| spares the square root.
bool masks_hold(const World& world) {
  const PairList& list = world.pair_list;
  const CirclePairMasks& m = list.circle_pairs;
  const Particles& p = world.particles;
  const std::size_t n = p.count();
  if (m.pair_build != list.builds || m.bits.size() != list.pairs.size() || m.x_built.size() != n ||
      m.skin != world.params.circle_pair_skin)
    return false;
  const Cell& cell = world.cell;
  const double ax = cell.periodic ? cell.lx / m.lx_built : 1.0;
  const double ay = cell.periodic ? cell.ly / m.ly_built : 1.0;
  double largest = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double moved = std::abs(p.x[i] - m.x_built[i] * ax) + std::abs(p.y[i] - m.y_built[i] * ay) +
                         m.lever[i] * std::abs(p.theta[i] - m.theta_built[i]);
    if (!(moved <= largest)) largest = moved;  // (a NaN stays: the masks are made again)
  }
  const double affine = std::max(std::abs(ax - 1.0), std::abs(ay - 1.0)) * (list.range + list.skin);
  // (0.99: the masks' distances and these bounds carry round-off of the positions' order)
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
  ++m.builds;
}

}  // namespace

void update_circle_pairs(World& world) {
  PairList& list = world.pair_list;
  CirclePairMasks& m = list.circle_pairs;
  m.active = false;
  if (!(list.valid && list.circle_pair_masks && world.params.circle_pair_skin > 0.0 &&
        list.x_built.size() == world.particles.count()))
    return;
  if (!masks_hold(world)) make_masks(world);
  m.active = true;
}

}  // namespace granbend
