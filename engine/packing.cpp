#include "packing.hpp"

#include "fire.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "random.hpp"
#include "stress.hpp"

namespace granbend {

double SizeDistribution::sample(double u) const { return min + (max - min) * std::pow(u, exponent()); }

double solid_fraction(const World& world) {
  double a = 0.0;
  for (std::size_t i = 0; i < world.particles.count(); ++i) {
    const double s = world.particles.size[i];
    a += world.shapes[world.particles.shape[i]].area * s * s;
  }
  return a / world.cell.area();
}

namespace {

// Random sequential addition of non-overlapping bounding circles.
void place_randomly(World& world, const PackingParams& packing, Random& rng) {
  std::vector<double> sizes(packing.count);
  double area = 0.0;
  const int shape = add_shape(world, packing.shape);
  const ShapeTemplate& tmpl = world.shapes[static_cast<std::size_t>(shape)];
  for (double& s : sizes) {
    s = packing.sizes.sample(rng.uniform());
    area += tmpl.area * s * s;
  }
  // Place large particles first: random sequential addition jams later that way.
  std::vector<double> order = sizes;
  std::sort(order.begin(), order.end(), std::greater<>());
  const double side = std::sqrt(area / packing.initial_fraction);
  world.cell.periodic = true;
  world.cell.lx = world.cell.ly = side;
  const double reach = 2.0 * tmpl.bounding_radius * packing.sizes.max;
  const int bins = std::max(1, static_cast<int>(side / reach));
  const double bin = side / bins;
  std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(bins) * bins);
  std::vector<double> px, py, pr, angle, size;
  for (double s : order) {
    const double r = tmpl.bounding_radius * s;
    bool placed = false;
    for (int attempt = 0; attempt < 100000 && !placed; ++attempt) {
      const double x = rng.uniform(0.0, side), y = rng.uniform(0.0, side);
      const int bx = std::min(bins - 1, static_cast<int>(x / bin)), by = std::min(bins - 1, static_cast<int>(y / bin));
      bool free = true;
      for (int oy = -1; oy <= 1 && free; ++oy)
        for (int ox = -1; ox <= 1 && free; ++ox) {
          const auto& cell = grid[static_cast<std::size_t>(((by + oy + bins) % bins) * bins + (bx + ox + bins) % bins)];
          for (std::uint32_t k : cell) {
            double dx = px[k] - x, dy = py[k] - y;
            dx -= side * std::round(dx / side);
            dy -= side * std::round(dy / side);
            if (dx * dx + dy * dy < (r + pr[k]) * (r + pr[k])) {
              free = false;
              break;
            }
          }
        }
      if (!free) continue;
      grid[static_cast<std::size_t>(by * bins + bx)].push_back(static_cast<std::uint32_t>(px.size()));
      px.push_back(x);
      py.push_back(y);
      pr.push_back(r);
      angle.push_back(rng.uniform(0.0, 2.0 * kPi));
      size.push_back(s);
      placed = true;
    }
    if (!placed)
      throw std::runtime_error("random placement failed: lower packing.initial_fraction (now " +
                               std::to_string(packing.initial_fraction) + ")");
  }
  // The same placements either way (the random numbers are drawn in placement order); only the
  // particles' numbers differ.
  std::vector<std::uint32_t> numbering;
  numbering.reserve(px.size());
  if (packing.numbering == PackingNumbering::Spatial) {
    // The placement grid's bins (one interaction range of the largest particles wide) in row-major
    // order, placement order within a bin.
    for (const auto& cell : grid) numbering.insert(numbering.end(), cell.begin(), cell.end());
  } else {
    for (std::uint32_t k = 0; k < px.size(); ++k) numbering.push_back(k);
  }
  for (std::uint32_t k : numbering) add_particle(world, shape, size[k], {px[k], py[k]}, angle[k]);
}

}  // namespace

World make_isotropic_packing(const PackingParams& packing, const WorldParams& params, PackingReport* report,
                             const StepObserver& observer) {
  check_params(params);
  if (packing.count < 2) throw std::invalid_argument("packing needs at least 2 particles");
  if (!(packing.pressure > 0.0)) throw std::invalid_argument("packing pressure must be > 0");
  if (!(packing.initial_fraction > 0.0 && packing.initial_fraction < 0.6))
    throw std::invalid_argument("packing initial_fraction must be in (0, 0.6)");
  if (!(packing.sizes.min > 0.0 && packing.sizes.min < 1.0 && packing.sizes.max > 1.0))
    throw std::invalid_argument("size distribution must have 0 < min < 1 < max");
  if (!(packing.compaction_friction >= 0.0 && std::isfinite(packing.compaction_friction)))
    throw std::invalid_argument("packing compaction_friction must be finite and >= 0");
  World world;
  world.params = params;
  world.params.law.mu = packing.compaction_friction;  // 0 (frictionless) gives a dense packing
  Random rng(packing.seed);
  place_randomly(world, packing, rng);
  update_time_step(world);

  const double target = -packing.pressure;
  // 1) Free compression at a constant rate until the packing starts to carry load.
  CellControl squeeze{strain_rate_axis(-packing.compression_rate), strain_rate_axis(-packing.compression_rate)};
  std::uint64_t steps = 0;
  while (pressure(cell_stress(world)) < 0.2 * packing.pressure) {
    advance(world, kCellControlInterval, &squeeze);
    steps += kCellControlInterval;
    if (solid_fraction(world) > 0.95) throw std::runtime_error("packing compression did not jam");
    if (observer && steps % 500 == 0 && !observer(world)) break;
  }
  // 2) Servo both axes to the pressure at the compaction's friction, then 3) with the contacts' own.
  CellControl servo{stress_axis(target, packing.servo_max_rate), stress_axis(target, packing.servo_max_rate)};
  auto relax_stage = [&] {
    return packing.relaxation == PackingRelaxation::Fire ? relax_fire(world, packing.relax, &servo, packing.fire, observer)
                                                         : relax(world, packing.relax, &servo, observer);
  };
  RelaxResult r = relax_stage();
  steps += r.steps;
  world.params.law.mu = params.law.mu;
  RelaxResult r2 = relax_stage();
  steps += r2.steps;
  for (std::size_t i = 0; i < world.particles.count(); ++i) world.particles.vx[i] = world.particles.vy[i] = world.particles.w[i] = 0.0;
  if (report) {
    report->steps = steps;
    report->converged = r.converged && r2.converged;
    report->solid_fraction = solid_fraction(world);
    report->coordination = coordination_number(world);
  }
  return world;
}

World make_hex_lattice(int rows, int cols, double size, double overlap, const WorldParams& params) {
  check_params(params);
  if (rows < 4 || cols < 4 || rows % 2) throw std::invalid_argument("hex lattice needs rows >= 4 (even), cols >= 4");
  World world;
  world.params = params;
  const int disk = add_shape(world, ShapeSpec{});
  const double a = size - overlap;  // centre spacing: contacts overlap by `overlap`
  const double h = a * std::sqrt(3.0) / 2.0;
  world.cell.periodic = true;
  world.cell.lx = cols * a;
  world.cell.ly = rows * h;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      add_particle(world, disk, size, {(c + 0.5 * (r % 2) + 0.25) * a, (r + 0.5) * h}, 0.0);
  update_time_step(world);
  return world;
}

}  // namespace granbend
