// Google Benchmark programs for the engine's time step on dense packings.
//
//   BM_Step/<shape>/<n>   whole steps (default WorldParams: local damping 0.7,
//                         dt factor 0.1, skin 0.15), with the per-stage timers
//                         off (world.profile_enabled = false).
//                         Counters: ns_per_particle_step, contacts_per_particle,
//                         coordination (2 C / N), pairs_per_particle,
//                         pair_builds (rebuilds inside the timed loop).
//   BM_Stage/<shape>/<n>  the same steps with the timers on (the engine's
//                         default), broken down by world.profile into
//                         ns per particle-step of each stage (pairs, geometry,
//                         collide, integrate, checks) and their shares.
//
// The engine is serial: everything runs on one thread. The packings come from
// bench/dense_packings (cached state files; the first run generates them).
#include <benchmark/benchmark.h>

#include <chrono>
#include <iostream>
#include <map>
#include <string>
#include <utility>

#include "bench/dense_packings.hpp"
#include "engine/world.hpp"

using namespace granbend;

namespace {

const ShapeKind kShapes[] = {ShapeKind::Circle, ShapeKind::Oval, ShapeKind::Nobby};
const std::size_t kSizes[] = {1024, 4096, 16384};
constexpr int kWarmupSteps = 5;  // the first builds the pair list

const World& packing(ShapeKind kind, std::size_t n) {
  static std::map<std::pair<ShapeKind, std::size_t>, World> cache;
  auto it = cache.find({kind, n});
  if (it == cache.end()) it = cache.emplace(std::pair{kind, n}, bench::dense_packing(kind, n, WorldParams{}, &std::cerr)).first;
  return it->second;
}

// A fresh copy of the packing, past the pair-list build.
World prepared(ShapeKind kind, std::size_t n) {
  World w = packing(kind, n);
  run(w, kWarmupSteps);
  w.profile = Profile{};
  return w;
}

using Clock = std::chrono::steady_clock;

// `seconds`: wall time of the timed loop, measured around it (as LAMMPS's
// "Loop time"); items_per_second is Google Benchmark's, from CPU time.
void common_counters(benchmark::State& state, const World& w, std::size_t n, std::uint64_t builds0,
                     double seconds) {
  const double dn = static_cast<double>(n);
  state.counters["ns_per_particle_step"] = seconds * 1e9 / (static_cast<double>(state.iterations()) * dn);
  state.counters["contacts_per_particle"] = static_cast<double>(w.contacts.size()) / dn;
  state.counters["coordination"] = 2.0 * static_cast<double>(w.contacts.size()) / dn;
  state.counters["pairs_per_particle"] = static_cast<double>(w.pair_list.pairs.size()) / dn;
  state.counters["pair_builds"] = static_cast<double>(w.pair_list.builds - builds0);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
}

void BM_Step(benchmark::State& state, ShapeKind kind, std::size_t n) {
  World w = prepared(kind, n);
  w.profile_enabled = false;  // no per-stage clock reads: the plain step
  const std::uint64_t builds0 = w.pair_list.builds;
  const auto t0 = Clock::now();
  for (auto _ : state) {
    step(w);
    benchmark::ClobberMemory();
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  common_counters(state, w, n, builds0, seconds);
}

void BM_Stage(benchmark::State& state, ShapeKind kind, std::size_t n) {
  World w = prepared(kind, n);
  w.profile_enabled = true;
  const std::uint64_t builds0 = w.pair_list.builds;
  const auto t0 = Clock::now();
  for (auto _ : state) {
    step(w);
    benchmark::ClobberMemory();
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  common_counters(state, w, n, builds0, seconds);
  const Profile& p = w.profile;
  const double per = 1e9 / (static_cast<double>(p.steps) * static_cast<double>(n));
  const double total = p.total();
  const std::pair<const char*, double> stages[] = {{"pairs", p.update_pairs},
                                                   {"geometry", p.update_geometry},
                                                   {"collide", p.collide},
                                                   {"integrate", p.integrate},
                                                   {"checks", p.checks}};
  for (const auto& [name, stage_seconds] : stages) {
    state.counters[std::string(name) + "_ns"] = stage_seconds * per;
    state.counters[std::string(name) + "_share"] = total > 0.0 ? stage_seconds / total : 0.0;
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("granbend_bench_cache", bench::cache_dir());
  benchmark::AddCustomContext("granbend_threads", "1 (the engine is serial)");
  // (names built by append: GCC 12 warns falsely on literal + std::string here)
  auto name = [](const char* prefix, ShapeKind kind, std::size_t n) {
    std::string s(prefix);
    s.append("/").append(to_string(kind)).append("/").append(std::to_string(n));
    return s;
  };
  for (ShapeKind kind : kShapes)
    for (std::size_t n : kSizes)
      benchmark::RegisterBenchmark(name("BM_Step", kind, n).c_str(), BM_Step, kind, n)->Unit(benchmark::kMillisecond);
  for (ShapeKind kind : kShapes)
    for (std::size_t n : kSizes)
      benchmark::RegisterBenchmark(name("BM_Stage", kind, n).c_str(), BM_Stage, kind, n)->Unit(benchmark::kMillisecond);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
