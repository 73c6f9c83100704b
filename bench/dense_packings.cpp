#include "bench/dense_packings.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "engine/assembly_csv.hpp"
#include "engine/packing.hpp"
#include "engine/state_file.hpp"
#include "engine/text_file.hpp"

#ifndef GRANBEND_BENCH_CACHE_DEFAULT
#define GRANBEND_BENCH_CACHE_DEFAULT "bench_cache"
#endif

namespace granbend::bench {

ShapeSpec bench_shape_spec(ShapeKind kind) {
  const ShapeLibrary lib;
  switch (kind) {
    case ShapeKind::Oval: return lib.oval;
    case ShapeKind::Nobby: return lib.nobby;
    case ShapeKind::Circle: break;
  }
  return lib.circle;
}

ShapeKind parse_bench_shape(const std::string& name) {
  ShapeKind kind{};
  if (!parse_shape_kind(name, kind))
    throw std::invalid_argument("unknown shape '" + name + "': expected circle, oval or nobby");
  return kind;
}

PackingParams packing_params(ShapeKind kind, std::size_t count, std::uint64_t seed) {
  PackingParams pp;
  pp.shape = bench_shape_spec(kind);
  pp.count = count;
  pp.seed = seed;
  pp.pressure = 1e-3;
  pp.relax.force_ratio = 1e-3;
  return pp;
}

std::string cache_dir() {
  const char* env = std::getenv("GRANBEND_BENCH_CACHE");
  return env && *env ? std::string(env) : std::string(GRANBEND_BENCH_CACHE_DEFAULT);
}

std::string base_cache_path(ShapeKind kind) {
  // The name records every input of the generation: change one, change the name.
  return (std::filesystem::path(cache_dir()) /
          ("dense_" + std::string(to_string(kind)) + "_n1024_seed1_p1e-3_fr1e-3_v1.state"))
      .string();
}

namespace {


// Pairs with contact history, renumbered: (i, j) -> (I, J), sorted by (i, j).
// Swapping the roles of i and j flips n and t = e3 x n; the force on the new j
// is minus the force on the old j, so ft keeps its value and only the history
// groups swap. The shifts are not kept: the next rebuild (the list is left
// invalid) finds the pairs again and takes their slots by (i, j).
void add_renumbered(std::vector<NeighborPair>& out, const NeighborPair& pr, std::uint32_t I, std::uint32_t J) {
  NeighborPair np = pr;
  np.i = std::min(I, J);
  np.j = std::max(I, J);
  if (I > J)
    for (int s = 0; s < np.slot_count; ++s) std::swap(np.slots[s].group_i, np.slots[s].group_j);
  np.shift_x = np.shift_y = 0;
  out.push_back(np);
}

void install_history(World& w, std::vector<NeighborPair> pairs) {
  std::sort(pairs.begin(), pairs.end(),
            [](const NeighborPair& a, const NeighborPair& c) { return a.i != c.i ? a.i < c.i : a.j < c.j; });
  for (std::size_t k = 1; k < pairs.size(); ++k)
    if (pairs[k].i == pairs[k - 1].i && pairs[k].j == pairs[k - 1].j)
      throw std::logic_error("dense_packings: duplicate pair (a periodic cell too small to tile?)");
  w.pair_list.pairs = std::move(pairs);
  w.pair_list.valid = false;
}

void copy_particle_state(World& to, std::uint32_t q, const Particles& b, std::size_t p) {
  to.particles.vx[q] = b.vx[p];
  to.particles.vy[q] = b.vy[p];
  to.particles.w[q] = b.w[p];
  to.particles.dof[q] = b.dof[p];
  to.particles.fx_ext[q] = b.fx_ext[p];
  to.particles.fy_ext[q] = b.fy_ext[p];
  to.particles.tz_ext[q] = b.tz_ext[p];
}

}  // namespace

World base_packing(ShapeKind kind, std::ostream* log) {
  const std::string path = base_cache_path(kind);
  if (!std::filesystem::exists(path)) {
    const auto t0 = std::chrono::steady_clock::now();
    PackingReport report;
    World world = make_isotropic_packing(packing_params(kind, kBasePackingCount, 1), WorldParams{}, &report);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    world.cell.lx_rate = world.cell.ly_rate = 0.0;  // the servo's last rate; the benchmarks use a static cell
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    save_state(world, path);
    std::ostringstream info;
    const std::time_t now = std::time(nullptr);
    char when[32];
    std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    info << "generated " << when << " in " << seconds << " s\nshape " << to_string(kind) << "\ncount "
         << kBasePackingCount << "\nseed 1\npressure 1e-3\nforce_ratio 1e-3\nsteps " << report.steps
         << "\nconverged " << (report.converged ? 1 : 0) << "\nsolid_fraction " << report.solid_fraction
         << "\ncoordination " << report.coordination << '\n';
    write_file_atomically(path + ".info", info.str());
    if (log)
      *log << "dense_packings: generated " << to_string(kind) << " x " << kBasePackingCount << " in " << seconds
           << " s (" << report.steps << " steps, converged " << (report.converged ? "yes" : "NO")
           << ", solid fraction " << report.solid_fraction << ", coordination " << report.coordination << ") -> "
           << path << '\n';
  } else if (log) {
    *log << "dense_packings: loading " << path << '\n';
  }
  // Always use the file, so that a fresh and a cached packing are the same.
  World world = load_state(path);
  if (world.particles.count() != kBasePackingCount || !world.cell.periodic)
    throw std::runtime_error(path + ": not a periodic packing of " + std::to_string(kBasePackingCount) +
                             " particles; delete the cache file");
  return world;
}

World tile_periodic(const World& base, int tiles_x, int tiles_y) {
  if (!base.cell.periodic) throw std::invalid_argument("tile_periodic: the cell must be periodic");
  if (tiles_x < 1 || tiles_y < 1) throw std::invalid_argument("tile_periodic: tiles must be >= 1");
  const Particles& b = base.particles;
  const std::size_t n = b.count();
  const double lx = base.cell.lx, ly = base.cell.ly;

  World w;
  w.params = base.params;
  w.cell.periodic = true;
  w.cell.lx = lx * tiles_x;
  w.cell.ly = ly * tiles_y;
  w.cell.lx_rate = w.cell.ly_rate = 0.0;
  for (const ShapeSpec& spec : base.shape_specs) add_shape(w, spec);  // same indices as in base

  // Wrap the base centres into [0, L) first; wrap[p] counts the cells moved.
  std::vector<double> bx(n), by(n);
  std::vector<int> ax(n), ay(n);
  for (std::size_t p = 0; p < n; ++p) {
    const double fx = std::floor(b.x[p] / lx), fy = std::floor(b.y[p] / ly);
    ax[p] = static_cast<int>(fx);
    ay[p] = static_cast<int>(fy);
    bx[p] = b.x[p] - fx * lx;
    by[p] = b.y[p] - fy * ly;
  }
  auto index = [&](int k, int l, std::size_t p) {
    return static_cast<std::uint32_t>((static_cast<std::size_t>(l) * tiles_x + k) * n + p);
  };
  for (int l = 0; l < tiles_y; ++l)
    for (int k = 0; k < tiles_x; ++k)
      for (std::size_t p = 0; p < n; ++p) {
        const std::uint32_t q =
            add_particle(w, b.shape[p], b.size[p], {bx[p] + k * lx, by[p] + l * ly}, b.theta[p]);
        if (q != index(k, l, p)) throw std::logic_error("tile_periodic: unexpected particle index");
        copy_particle_state(w, q, b, p);
      }

  // Contact history: base pair (i, j) sees j through the image shifted by s
  // cells (s relative to the wrapped centres: s + a_j - a_i). Copy (k, l) of i
  // then touches copy (k + s_x, l + s_y) (mod tiles) of j.
  auto wrap = [](int v, int m) { return ((v % m) + m) % m; };
  std::vector<NeighborPair> pairs;
  for (const NeighborPair& pr : base.pair_list.pairs) {
    if (pr.slot_count == 0) continue;
    const int sx = pr.shift_x + ax[pr.j] - ax[pr.i];
    const int sy = pr.shift_y + ay[pr.j] - ay[pr.i];
    for (int l = 0; l < tiles_y; ++l)
      for (int k = 0; k < tiles_x; ++k)
        add_renumbered(pairs, pr, index(k, l, pr.i), index(wrap(k + sx, tiles_x), wrap(l + sy, tiles_y), pr.j));
  }
  install_history(w, std::move(pairs));
  w.dt = base.dt;
  return w;
}

World reorder_particles(const World& world, const std::vector<std::uint32_t>& order) {
  const Particles& b = world.particles;
  const std::size_t n = b.count();
  std::vector<std::uint32_t> inverse(n, UINT32_MAX);
  if (order.size() != n) throw std::invalid_argument("reorder_particles: order has the wrong size");
  for (std::size_t k = 0; k < n; ++k) {
    if (order[k] >= n || inverse[order[k]] != UINT32_MAX)
      throw std::invalid_argument("reorder_particles: order is not a permutation");
    inverse[order[k]] = static_cast<std::uint32_t>(k);
  }
  World w;
  w.params = world.params;
  w.cell = world.cell;
  for (const ShapeSpec& spec : world.shape_specs) add_shape(w, spec);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t p = order[k];
    const std::uint32_t q = add_particle(w, b.shape[p], b.size[p], {b.x[p], b.y[p]}, b.theta[p]);
    copy_particle_state(w, q, b, p);
  }
  std::vector<NeighborPair> pairs;
  for (const NeighborPair& pr : world.pair_list.pairs)
    if (pr.slot_count > 0) add_renumbered(pairs, pr, inverse[pr.i], inverse[pr.j]);
  install_history(w, std::move(pairs));
  w.dt = world.dt;
  w.time = world.time;
  w.step_count = world.step_count;
  return w;
}

std::vector<std::uint32_t> spatial_order(const World& world) {
  const Particles& p = world.particles;
  const std::size_t n = p.count();
  double rmax = 0.0;
  for (double r : p.bound_radius) rmax = std::max(rmax, r);
  const double bin = 0.5 * (2.0 * rmax + world.params.skin);
  double x0 = 0.0, y0 = 0.0, wx = world.cell.lx, wy = world.cell.ly;
  if (!world.cell.periodic && n > 0) {
    const auto [xa, xb] = std::minmax_element(p.x.begin(), p.x.end());
    const auto [ya, yb] = std::minmax_element(p.y.begin(), p.y.end());
    x0 = *xa;
    y0 = *ya;
    wx = *xb - x0;
    wy = *yb - y0;
  }
  const long nbx = std::max(1L, static_cast<long>(wx / bin));
  const long nby = std::max(1L, static_cast<long>(wy / bin));
  std::vector<long> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    double x = p.x[i] - x0, y = p.y[i] - y0;
    if (world.cell.periodic) {
      x -= std::floor(x / wx) * wx;
      y -= std::floor(y / wy) * wy;
    }
    const long bx = std::clamp(static_cast<long>(x / wx * static_cast<double>(nbx)), 0L, nbx - 1);
    const long by = std::clamp(static_cast<long>(y / wy * static_cast<double>(nby)), 0L, nby - 1);
    key[i] = by * nbx + bx;
  }
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t c) { return key[a] < key[c]; });
  return order;
}

World dense_packing(ShapeKind kind, std::size_t n, const WorldParams& params, std::ostream* log) {
  const auto k = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n) / kBasePackingCount)));
  if (k < 1 || static_cast<std::size_t>(k) * k * kBasePackingCount != n)
    throw std::invalid_argument("dense_packing: n = " + std::to_string(n) + " is not 1024 k^2 (1024, 4096, 16384, ...)");
  check_params(params);
  World w = tile_periodic(base_packing(kind, log), k, k);
  w.params = params;
  update_time_step(w);
  w.time = 0.0;
  w.step_count = 0;
  w.profile = Profile{};
  w.contacts.clear();
  return w;
}

}  // namespace granbend::bench
