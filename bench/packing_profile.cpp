// Diagnostic: the per-stage cost of the packing stage (a compressed gas jamming), in windows of
// steps, with what the step works on (Verlet pairs, contacts, solid fraction). The dense-packing
// benchmark times only the jammed state; a member spends most of its steps here
// (docs/benchmarks.md, "Branch predictors learn a repeated step").
#include <chrono>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench/dense_packings.hpp"
#include "engine/biaxial_loading.hpp"
#include "engine/packing.hpp"
#include "engine/state_file.hpp"
#include "engine/world.hpp"
#include "engine/stress.hpp"

int main(int argc, char** argv) {
  using namespace granbend;
  CLI::App app{"Per-stage cost of the packing stage, in windows of steps"};
  std::string shape = "oval", numbering = "placement";
  std::size_t count = 4096;
  std::uint64_t seed = 1, every = 20000;
  app.add_option("--shape", shape, "circle, oval or nobby")->check(CLI::IsMember({"circle", "oval", "nobby"}));
  app.add_option("--n", count, "particle count");
  app.add_option("--seed", seed, "packing seed");
  app.add_option("--every", every, "steps per window (printed at the first check after)")->check(CLI::PositiveNumber);
  app.add_option("--numbering", numbering, "placement or spatial")->check(CLI::IsMember({"placement", "spatial"}));
  double loading_strain = 0.0, loading_rate = 8e-7;
  app.add_option("--loading-strain", loading_strain, "then the biaxial loading to this strain (0: none)");
  app.add_option("--loading-rate", loading_rate, "its strain rate (the 4096 presets' 8e-7)");
  std::uint64_t after_steps = 0;
  std::string state_path = "/tmp/packing_profile.state";
  app.add_option("--after-steps", after_steps,
                 "then time this many steps of the static cell, before and after a save/load round trip");
  app.add_option("--state", state_path, "file for that round trip");
  std::string load_path;
  bool sort_spatially = false;
  app.add_option("--load", load_path, "skip the packing: time --after-steps on this saved state");
  bool dense = false;
  app.add_flag("--dense", dense, "time --after-steps on the dense-packing benchmark's world of --shape and --n instead");
  app.add_flag("--sort-spatially", sort_spatially, "with --load: renumber in spatial bins first (bench's spatial_order)");
  int worlds = 0;
  std::string cache = "/tmp";
  app.add_option("--round-robin", worlds,
                 "diagnostic: step this many generated packings of --n (seeds 1..) one step each in turn, "
                 "against as many copies of the first; --after-steps rounds each");
  app.add_option("--cache", cache, "folder for those packings' state files");
  double circle_pair_skin = WorldParams{}.circle_pair_skin;
  app.add_option("--circle-pair-skin", circle_pair_skin, "the nobbies' circle pairs' skin (0: search every step)")
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);
  WorldParams world_params;
  world_params.circle_pair_skin = circle_pair_skin;

  PackingParams pp = bench::packing_params(bench::parse_bench_shape(shape), count, seed);
  pp.numbering = numbering == "spatial" ? PackingNumbering::Spatial : PackingNumbering::Placement;

  // CPU time of this thread: the machine is shared, and a descheduled step is not the step's cost.
  auto cpu_seconds = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  double last_cpu = cpu_seconds();
  Profile last{};
  std::uint64_t last_builds = 0, last_mask_builds = 0;
  std::printf("%10s %9s %9s %9s %9s %9s %9s %9s %8s %8s %8s %7s %9s\n", "step", "cpu ns/ps", "ns/ps", "collide", "geometry", "pairs",
              "integr", "pairs/p", "cont/p", "builds", "masks", "phi", "pressure");
  auto start_window = [&](const World& w) {
    last = w.profile;
    last_cpu = cpu_seconds();
    last_builds = w.pair_list.builds;
    last_mask_builds = w.pair_list.circle_pairs.builds;  // (nobbies' circle pairs, engine/circle_pairs.hpp)
  };
  auto report = [&](const World& w, bool force) {
    const Profile& p = w.profile;
    const std::uint64_t ds = p.steps - last.steps;
    if (ds == 0 || (!force && ds < every)) return;
    const double scale = 1e9 / (static_cast<double>(ds) * static_cast<double>(w.particles.count()));
    const double n = static_cast<double>(w.particles.count());
    std::printf("%10llu %9.1f %9.1f %9.1f %9.1f %9.1f %9.1f %9.2f %8.2f %8llu %8llu %7.4f %9.2e\n",
                static_cast<unsigned long long>(w.step_count), (cpu_seconds() - last_cpu) * scale, (p.total() - last.total()) * scale,
                (p.collide - last.collide) * scale, (p.update_geometry - last.update_geometry) * scale,
                (p.update_pairs - last.update_pairs) * scale, (p.integrate - last.integrate) * scale,
                static_cast<double>(w.pair_list.pairs.size()) / n, static_cast<double>(w.contacts.size()) / n,
                static_cast<unsigned long long>(w.pair_list.builds - last_builds),
                static_cast<unsigned long long>(w.pair_list.circle_pairs.builds - last_mask_builds), solid_fraction(w),
                pressure(cell_stress(w)));
    std::fflush(stdout);
    start_window(w);
  };
  if (worlds > 0) {
    // Same memory footprint both ways; only whether the worlds' contents differ.
    std::vector<World> distinct, copies;
    auto file_of = [&](int k) { return cache + "/rr_" + shape + "_" + std::to_string(count) + "_seed" + std::to_string(k + 1) + ".state"; };
    for (int k = 0; k < worlds; ++k) {
      const std::string file = file_of(k);
      if (!std::ifstream(file)) {
        PackingParams q = pp;
        q.seed = static_cast<std::uint64_t>(k + 1);
        World w = make_isotropic_packing(q, world_params);
        save_state(w, file);
      }
      distinct.push_back(load_state(file));
      distinct.back().cell.lx_rate = distinct.back().cell.ly_rate = 0.0;
    }
    for (int k = 0; k < worlds; ++k) copies.push_back(load_state(file_of(0)));
    for (World& w : copies) w.cell.lx_rate = w.cell.ly_rate = 0.0;
    auto run = [&](std::vector<World>& ws) {
      for (World& w : ws) step(w);  // warm-up (pair lists)
      const double t = cpu_seconds();
      for (std::uint64_t r = 0; r < after_steps; ++r)
        for (World& w : ws) step(w);
      return (cpu_seconds() - t) * 1e9 / (static_cast<double>(after_steps) * static_cast<double>(ws.size()) *
                                          static_cast<double>(count));
    };
    for (int round = 0; round < 5; ++round) {
      const double a = run(copies), b = run(distinct);
      std::printf("round %d: cpu ns per particle-step, %d copies of one packing %.1f, %d different packings %.1f, ratio %.3f\n",
                  round, worlds, a, worlds, b, b / a);
      std::fflush(stdout);
    }
    return 0;
  }
  if (!load_path.empty() || dense) {
    World w = dense ? bench::dense_packing(bench::parse_bench_shape(shape), count) : load_state(load_path);
    if (sort_spatially) w = bench::reorder_particles(w, bench::spatial_order(w));
    for (int round = 0; round < 3; ++round) {
      start_window(w);
      w.cell.lx_rate = w.cell.ly_rate = 0.0;
      for (std::uint64_t k = 0; k < after_steps; ++k) step(w);
      report(w, true);
    }
    return 0;
  }
  PackingReport rep;
  const auto t0 = std::chrono::steady_clock::now();
  World world = make_isotropic_packing(pp, world_params, &rep, [&](const World& w) {
    report(w, false);
    return true;
  });
  report(world, true);
  std::printf("packing: %llu steps, %.1f s, converged %d, solid fraction %.4f, coordination %.3f\n",
              static_cast<unsigned long long>(rep.steps),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), rep.converged ? 1 : 0,
              rep.solid_fraction, rep.coordination);
  if (loading_strain > 0.0) {
    BiaxialLoadingParams bp;
    bp.pressure = pp.pressure;
    bp.strain_rate = loading_rate;
    bp.save_strains = {loading_strain};
    std::printf("biaxial loading to %g at %g\n", loading_strain, loading_rate);
    const auto t1 = std::chrono::steady_clock::now();
    run_biaxial_loading(world, bp, [](double, const World&) {}, [&](const World& w) {
      report(w, false);
      return true;
    });
    report(world, true);
    std::printf("loading: %.1f s\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count());
  }
  if (after_steps > 0) {
    auto time_steps = [&](World& w, const char* what) {
      w.cell.lx_rate = w.cell.ly_rate = 0.0;  // as the dense-packing benchmark
      start_window(w);  // (the stages before were reported)
      for (std::uint64_t k = 0; k < after_steps; ++k) step(w);
      std::printf("%s:\n", what);
      report(w, true);
    };
    time_steps(world, "static cell, the packing's own world");
    save_state(world, state_path);
    World loaded = load_state(state_path);
    start_window(loaded);
    time_steps(loaded, "static cell, after save/load");
  }
  return 0;
}
