// Broad phase: a cell-list build of the Verlet pair list, with minimum-image
// shifts in the periodic cell and the contact history carried over.
#include <algorithm>
#include <cmath>
#include <omp.h>
#include <stdexcept>

#include "separation.hpp"
#include "world.hpp"

namespace granbend {

namespace {

double max_bound_radius(const Particles& p) {
  double r = 0.0;
  for (double b : p.bound_radius) r = std::max(r, b);
  return r;
}

struct Candidate {
  std::uint32_t i, j;
  std::int8_t sx, sy;
};

// Minimum-image shift (in cell lengths) that brings j nearest to i.
inline std::int8_t image_shift(double d, double length) { return static_cast<std::int8_t>(-std::lround(d / length)); }

}  // namespace

double pair_displacement2(const World& world, std::size_t first, std::size_t last) {
  const PairList& list = world.pair_list;
  const Particles& p = world.particles;
  const Cell& cell = world.cell;
  const double ax = cell.periodic ? cell.lx / list.lx_built : 1.0;
  const double ay = cell.periodic ? cell.ly / list.ly_built : 1.0;
  // Four running maxima, not one: the largest of the same numbers (a NaN is passed over either way,
  // as std::max(m, NaN) = m), without one chain of dependent comparisons through the loop.
  const auto d2 = [&](std::size_t i) {
    const double dx = p.x[i] - list.x_built[i] * ax;
    const double dy = p.y[i] - list.y_built[i] * ay;
    return dx * dx + dy * dy;
  };
  double m[4] = {0.0, 0.0, 0.0, 0.0};
  std::size_t i = first;
  for (; i + 4 <= last; i += 4)
    for (int k = 0; k < 4; ++k) m[k] = std::max(m[k], d2(i + static_cast<std::size_t>(k)));
  for (; i < last; ++i) m[0] = std::max(m[0], d2(i));
  return std::max(std::max(m[0], m[1]), std::max(m[2], m[3]));
}

bool pairs_need_rebuild_for(const World& world, double max_disp2) {
  const PairList& list = world.pair_list;
  const Cell& cell = world.cell;
  const double ax = cell.periodic ? cell.lx / list.lx_built : 1.0;
  const double ay = cell.periodic ? cell.ly / list.ly_built : 1.0;
  // Two particles approach by at most the sum of their non-affine displacements
  // plus the affine change of their separation (at most `range` long).
  const double affine = std::max(std::abs(ax - 1.0), std::abs(ay - 1.0)) * list.range;
  return 2.0 * std::sqrt(max_disp2) + affine > list.skin;
}

bool pairs_need_rebuild(const World& world) {
  const PairList& list = world.pair_list;
  if (!list.valid || list.x_built.size() != world.particles.count()) return true;
  double max_disp2 = 0.0;
  const std::size_t n = world.particles.count();
  const int threads = particle_threads(world);
  if (threads > 1) {  // (each thread over its particles in integrate: world.hpp, kParticleBlock)
    const std::size_t blocks = (n + kParticleBlock - 1) / kParticleBlock;
#pragma omp parallel num_threads(threads) reduction(max : max_disp2)
    {
      const auto [b0, b1] = team_blocks(blocks, static_cast<std::size_t>(omp_get_thread_num()), static_cast<std::size_t>(omp_get_num_threads()));
      for (std::size_t b = b0; b < b1; ++b)
        max_disp2 = std::max(max_disp2, pair_displacement2(world, b * kParticleBlock, std::min(n, (b + 1) * kParticleBlock)));
    }
  } else {
    max_disp2 = pair_displacement2(world, 0, n);
  }
  return pairs_need_rebuild_for(world, max_disp2);
}

void rebuild_pairs(World& world) {
  Particles& p = world.particles;
  const Cell& cell = world.cell;
  PairList& list = world.pair_list;
  const std::size_t n = p.count();
  const double skin = world.params.skin;
  const double range = 2.0 * max_bound_radius(p) + skin;

  if (cell.periodic) {
    if (cell.lx < 2.0 * range || cell.ly < 2.0 * range)
      throw std::invalid_argument("periodic cell " + std::to_string(cell.lx) + " x " + std::to_string(cell.ly) +
                                  " is smaller than twice the interaction range " + std::to_string(range));
    // Wrap the centres into the cell; the new shifts account for it.
    for (std::size_t i = 0; i < n; ++i) {
      p.x[i] -= std::floor(p.x[i] / cell.lx) * cell.lx;
      p.y[i] -= std::floor(p.y[i] / cell.ly) * cell.ly;
      // A centre ~1e16 cells away cannot be wrapped (round-off exceeds the cell).
      if (!(p.x[i] >= 0.0 && p.x[i] <= cell.lx && p.y[i] >= 0.0 && p.y[i] <= cell.ly))
        throw NumericalBlowup(world.step_count, static_cast<std::int64_t>(i),
                              "particle too far outside the periodic cell to wrap into it");
    }
  }

  // Bin the centres (counting sort) into bins at least `range` wide.
  double x0 = 0.0, y0 = 0.0, wx = cell.lx, wy = cell.ly;
  if (!cell.periodic) {
    double x1 = -1e300, y1 = -1e300;
    x0 = y0 = 1e300;
    for (std::size_t i = 0; i < n; ++i) {
      x0 = std::min(x0, p.x[i]);
      y0 = std::min(y0, p.y[i]);
      x1 = std::max(x1, p.x[i]);
      y1 = std::max(y1, p.y[i]);
    }
    if (n == 0) x0 = y0 = x1 = y1 = 0.0;
    wx = std::max(x1 - x0, range) * (1.0 + 1e-9);
    wy = std::max(y1 - y0, range) * (1.0 + 1e-9);
  }
  // A particle far away (a blow-up, or far-flung input) must neither overflow
  // the bin counts nor allocate a bin per `range` of empty space: the grid
  // keeps at most about 4 bins per particle (wider bins stay correct).
  if (!(std::isfinite(wx) && std::isfinite(wy)))
    throw NumericalBlowup(world.step_count, -1, "particle positions beyond floating-point range");
  const double max_bins = 4.0 * static_cast<double>(n) + 16.0;
  double fbx = std::clamp(std::floor(wx / range), 1.0, max_bins), fby = std::clamp(std::floor(wy / range), 1.0, max_bins);
  if (fbx * fby > max_bins) {
    const double shrink = std::sqrt(fbx * fby / max_bins);
    fby = std::max(1.0, std::floor(fby / shrink));
    fbx = std::max(1.0, std::floor(std::min(fbx / shrink, max_bins / fby)));
  }
  const int nbx = static_cast<int>(fbx);
  const int nby = static_cast<int>(fby);
  const double bw = wx / nbx, bh = wy / nby;
  std::vector<std::uint32_t> bin_of(n), bin_start(static_cast<std::size_t>(nbx) * nby + 1, 0), order(n);
  for (std::size_t i = 0; i < n; ++i) {
    // Clamp before the conversion: a double beyond int's range is UB to convert.
    const int bx = static_cast<int>(std::clamp((p.x[i] - x0) / bw, 0.0, static_cast<double>(nbx - 1)));
    const int by = static_cast<int>(std::clamp((p.y[i] - y0) / bh, 0.0, static_cast<double>(nby - 1)));
    bin_of[i] = static_cast<std::uint32_t>(by * nbx + bx);
    ++bin_start[bin_of[i] + 1];
  }
  for (std::size_t b = 1; b < bin_start.size(); ++b) bin_start[b] += bin_start[b - 1];
  {
    std::vector<std::uint32_t> fill(bin_start.begin(), bin_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) order[fill[bin_of[i]]++] = static_cast<std::uint32_t>(i);
  }

  std::vector<Candidate> found;
  found.reserve(n * 4);
  auto consider = [&](std::uint32_t i, std::uint32_t j) {
    double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i];
    std::int8_t sx = 0, sy = 0;
    if (cell.periodic) {
      sx = image_shift(dx, cell.lx);
      sy = image_shift(dy, cell.ly);
      dx += sx * cell.lx;
      dy += sy * cell.ly;
    }
    const double reach = p.bound_radius[i] + p.bound_radius[j] + skin;
    if (dx * dx + dy * dy < reach * reach) found.push_back(i < j ? Candidate{i, j, sx, sy}
                                                                 : Candidate{j, i, static_cast<std::int8_t>(-sx),
                                                                             static_cast<std::int8_t>(-sy)});
  };
  // With fewer than three bins along an axis the 3x3 stencil would visit a bin
  // twice; neighbouring bins are then de-duplicated.
  for (int by = 0; by < nby; ++by) {
    for (int bx = 0; bx < nbx; ++bx) {
      const std::uint32_t home = static_cast<std::uint32_t>(by * nbx + bx);
      std::uint32_t visited[9];
      int nvisited = 0;
      for (int oy = -1; oy <= 1; ++oy) {
        for (int ox = -1; ox <= 1; ++ox) {
          int cx = bx + ox, cy = by + oy;
          if (cell.periodic) {
            cx = (cx + nbx) % nbx;
            cy = (cy + nby) % nby;
          } else if (cx < 0 || cy < 0 || cx >= nbx || cy >= nby) {
            continue;
          }
          const std::uint32_t other = static_cast<std::uint32_t>(cy * nbx + cx);
          if (other < home) continue;  // each bin pair once
          if (std::find(visited, visited + nvisited, other) != visited + nvisited) continue;
          visited[nvisited++] = other;
          for (std::uint32_t a = bin_start[home]; a < bin_start[home + 1]; ++a) {
            const std::uint32_t i = order[a];
            const std::uint32_t b0 = other == home ? a + 1 : bin_start[other];
            for (std::uint32_t b = b0; b < bin_start[other + 1]; ++b) consider(i, order[b]);
          }
        }
      }
    }
  }
  std::sort(found.begin(), found.end(),
            [](const Candidate& a, const Candidate& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });

  // Carry the contact history over: both lists are sorted by (i, j), and in a
  // cell at least twice the range wide a pair interacts through one image only.
  std::vector<NeighborPair> next;
  next.reserve(found.size());
  std::size_t old = 0;
  const std::vector<NeighborPair>& prev = list.pairs;
  for (const Candidate& c : found) {
    NeighborPair pair;
    pair.i = c.i;
    pair.j = c.j;
    pair.shift_x = c.sx;
    pair.shift_y = c.sy;
    while (old < prev.size() && (prev[old].i < c.i || (prev[old].i == c.i && prev[old].j < c.j))) ++old;
    if (old < prev.size() && prev[old].i == c.i && prev[old].j == c.j) {
      pair.slot_count = prev[old].slot_count;
      pair.slots = prev[old].slots;
    }
    next.push_back(pair);
  }
  list.pairs = std::move(next);
  list.x_built = p.x;
  list.y_built = p.y;
  list.lx_built = cell.lx;
  list.ly_built = cell.ly;
  list.skin = skin;
  list.range = range;
  list.all_disks = list.all_full = list.all_single_arc = list.one_history_group = true;
  bool at_most_8 = true;  // circles a body (the circle-pair masks' 64 bits)
  double radius_ratio = 1.0;  // the largest ratio of two outline circles' radii within a body
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t k0 = p.circle_begin[i];
    if (!(p.circle_count[i] == 1 && world.circles.bx[k0] == 0.0 && world.circles.by[k0] == 0.0)) list.all_disks = false;
    if (p.circle_count[i] > 8) at_most_8 = false;
    double r_lo = world.circles.radius[k0], r_hi = r_lo;
    for (std::uint32_t k = k0; k < k0 + p.circle_count[i]; ++k) {
      const std::uint32_t a = world.circles.arc_begin[k];
      if (!(world.arcs.cos_half[a] < -1.0)) list.all_full = false;
      // (collide's cone prefilter needs cos_half well above its 1e-9 slack)
      if (!(world.circles.arc_count[k] == 1 && world.arcs.cos_half[a] >= 1e-6)) list.all_single_arc = false;
      if (world.circles.group[k] != 0) list.one_history_group = false;
      r_lo = std::min(r_lo, world.circles.radius[k]);
      r_hi = std::max(r_hi, world.circles.radius[k]);
    }
    radius_ratio = std::max(radius_ratio, r_hi / r_lo);
  }
  // collide.cpp's argument for the hints holds when (1/4 + overlap_limit) R / 2 < 1 (the ovals of
  // aspect 1.3: R = 1.94, overlap_limit 1/4).
  list.single_arc_hints =
      list.all_single_arc && (0.25 + world.params.overlap_limit) * radius_ratio < 2.0;
  // separation.hpp's argument: convex outlines of arcs with common tangents, radii within a factor 2
  // (the ovals of aspect 1.3: R = 1.94).
  list.separation_certificates = list.all_single_arc && radius_ratio < 2.0;
  for (std::size_t i = 0; i < n && list.separation_certificates; ++i)
    list.separation_certificates =
        single_arcs_join_convexly(p, world.circles, world.arcs, static_cast<std::uint32_t>(i));
  list.circle_pair_masks = list.all_full && !list.all_disks && at_most_8;
  ++list.builds;
  list.valid = true;
}

void update_pairs(World& world) {
  if (pairs_need_rebuild(world)) rebuild_pairs(world);
}

}  // namespace granbend
