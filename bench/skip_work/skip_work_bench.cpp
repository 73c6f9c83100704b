// skip_work_bench: what the engine's "skip what nobody asked for" saves (issue 6), each as a
// pair of Google Benchmarks, with and without the skip (docs/benchmarks.md, "Skipping what a
// scene doesn't need"). All on the 1024-particle dense packings of bench/dense_packings
// (cached), single-threaded.
//
//   BM_StepFlexible            one step of a flexible-boundary world (circles, 1024)
//   BM_RveStress/<variant>     one rve_stress call (Eqs. 5-8, boundary and contact sums) on it:
//                              what doing the RVE analysis every step would add
//   BM_MeasureEquilibrium      the relaxation criterion (checked every 50 steps)
//   BM_CellStress              the periodic cell's stress sum (the servo reads it every 5 steps)
//   BM_Compress/<rebuild>      biaxial compression at the presets' rate (2e-5): the Verlet list
//                              rebuilt only when a particle moved half the skin (0) or before
//                              every step (1, rebuild_pairs each step at the same skin)
//   BM_Shape/<kind>            the same packing as disks (kind 0, the disk fast path: no
//                              rotation-dependent geometry) and as four-arc ovals of aspect
//                              1 + 1e-6 (kind 1: the generic path; make_oval needs aspect > 1)
//   BM_Relax/<mode>            relax_flexible to force/moment ratio 1e-5 (mode 0, stops as soon
//                              as the criterion holds) and the same number of steps without the
//                              checks (mode 1), from the same unrelaxed flexible state
#include <benchmark/benchmark.h>

#include <iostream>
#include <map>

#include "bench/dense_packings.hpp"
#include "engine/biaxial_loading.hpp"
#include "engine/equilibrium.hpp"
#include "engine/flexible_boundary.hpp"
#include "engine/probe.hpp"
#include "engine/rve.hpp"
#include "engine/stress.hpp"

using namespace granbend;

namespace {

struct FlexibleState {
  World unrelaxed;  // just converted
  FlexibleBoundary unrelaxed_boundary;
  World world;      // relaxed to 1e-4, RVE defined
  FlexibleBoundary boundary;
  Rve rve;
};

const World& periodic(ShapeKind kind) {
  static std::map<ShapeKind, World> cache;
  auto it = cache.find(kind);
  if (it == cache.end()) it = cache.emplace(kind, bench::dense_packing(kind, 1024, WorldParams{}, &std::cerr)).first;
  return it->second;
}

const FlexibleState& flexible() {
  static FlexibleState* s = [] {
    auto* f = new FlexibleState;
    f->world = periodic(ShapeKind::Circle);
    run(f->world, 1);
    f->boundary = convert_to_flexible(f->world, 1e-3);
    f->unrelaxed = f->world;
    f->unrelaxed_boundary = f->boundary;
    RelaxCriterion c;
    c.force_ratio = c.moment_ratio = 1e-4;
    relax_flexible(f->world, f->boundary, c);
    f->rve = define_rve(f->world, f->boundary);
    return f;
  }();
  return *s;
}

void BM_StepFlexible(benchmark::State& state) {
  const FlexibleState& f = flexible();
  World w = f.world;
  FlexibleBoundary b = f.boundary;
  w.profile_enabled = false;
  for (auto _ : state) step_flexible(w, b);
  state.counters["particles"] = static_cast<double>(w.particles.count());
}
BENCHMARK(BM_StepFlexible)->Unit(benchmark::kMicrosecond);

void BM_RveStress(benchmark::State& state) {
  const FlexibleState& f = flexible();
  const auto variant = static_cast<RveBoundary>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(rve_stress(f.world, f.rve, variant));
  state.counters["rve_members"] = static_cast<double>(f.rve.members());
}
BENCHMARK(BM_RveStress)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_MeasureEquilibrium(benchmark::State& state) {
  const FlexibleState& f = flexible();
  for (auto _ : state) benchmark::DoNotOptimize(measure_equilibrium(f.world));
}
BENCHMARK(BM_MeasureEquilibrium)->Unit(benchmark::kMicrosecond);

void BM_CellStress(benchmark::State& state) {
  World w = periodic(ShapeKind::Circle);
  run(w, 1);
  for (auto _ : state) benchmark::DoNotOptimize(cell_stress(w));
}
BENCHMARK(BM_CellStress)->Unit(benchmark::kMicrosecond);

void BM_Compress(benchmark::State& state) {
  const bool rebuild_every_step = state.range(0) != 0;
  World w = periodic(ShapeKind::Circle);
  w.profile_enabled = false;
  run(w, 1);
  CellControl control{strain_rate_axis(-2e-5), stress_axis(-1e-3, 1e-3, 100)};
  const std::uint64_t builds0 = w.pair_list.builds;
  std::uint64_t steps = 0;
  for (auto _ : state) {
    if (rebuild_every_step) rebuild_pairs(w);
    advance(w, 1, &control);
    ++steps;
  }
  state.counters["rebuilds_per_1000_steps"] =
      1000.0 * static_cast<double>(w.pair_list.builds - builds0) / static_cast<double>(steps);
}
BENCHMARK(BM_Compress)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The disk packing with every disk replaced by a four-arc oval of aspect 1 + 1e-6 of the same
// equivalent diameter, position and angle (the generic oval path; geometry differs from the
// disk's by ~1e-6 D, far below the ~1e-3 D overlaps, so the contacts are the same).
World as_near_circular_ovals(const World& disks) {
  World w;
  w.params = disks.params;
  w.cell = disks.cell;
  ShapeSpec spec;
  spec.kind = ShapeKind::Oval;
  spec.oval.aspect_ratio = 1.0 + 1e-6;
  const int shape = add_shape(w, spec);
  const Particles& p = disks.particles;
  for (std::size_t k = 0; k < p.count(); ++k) add_particle(w, shape, p.size[k], {p.x[k], p.y[k]}, p.theta[k]);
  update_time_step(w);
  return w;
}

void BM_Shape(benchmark::State& state) {
  World w = periodic(ShapeKind::Circle);
  if (state.range(0) == 1) w = as_near_circular_ovals(w);
  w.dt = periodic(ShapeKind::Circle).dt;  // the same time step for both
  w.profile_enabled = false;
  run(w, 5);
  for (auto _ : state) step(w);
  state.counters["contacts"] = static_cast<double>(w.contacts.size());
  state.counters["ns_per_particle_step"] =
      benchmark::Counter(static_cast<double>(w.particles.count()), benchmark::Counter::kIsIterationInvariantRate |
                                                                       benchmark::Counter::kInvert);
}
BENCHMARK(BM_Shape)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_Relax(benchmark::State& state) {
  const FlexibleState& f = flexible();
  RelaxCriterion c;
  c.force_ratio = c.moment_ratio = 1e-5;
  static std::uint64_t relax_steps = 0;
  {
    World w = f.unrelaxed;
    FlexibleBoundary b = f.unrelaxed_boundary;
    relax_steps = relax_flexible(w, b, c).steps;
  }
  double ratio = 0;
  for (auto _ : state) {
    state.PauseTiming();
    World w = f.unrelaxed;
    FlexibleBoundary b = f.unrelaxed_boundary;
    state.ResumeTiming();
    if (state.range(0) == 0) {
      ratio = relax_flexible(w, b, c).measure.force_ratio;
    } else {
      b.eps_rate = b.psi_rate = 0.0;
      for (std::uint64_t s = 0; s < relax_steps; ++s) step_flexible(w, b);
      state.PauseTiming();
      ratio = measure_equilibrium(w).force_ratio;  // the same state, hence the same residual
      state.ResumeTiming();
    }
  }
  state.counters["steps"] = static_cast<double>(relax_steps);
  state.counters["force_ratio"] = ratio;
}
BENCHMARK(BM_Relax)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
