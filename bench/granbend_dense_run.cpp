// granbend_dense_run: time plain steps on a dense benchmark packing, the
// granbend half of the LAMMPS comparison (bench/compare_lammps.sh).
//
//   granbend_dense_run --shape circle --n 4096 --steps 2000 --export-csv /tmp/p.csv --damping none
//
// With --export-csv the packing is written as an assembly CSV and re-imported,
// and the re-imported world is what runs: exactly what LAMMPS reads (no
// tangential history, velocities as exported). Before the timed loop the pair
// list is built and the forces evaluated once (LAMMPS's setup, likewise not in
// its loop time). Prints key=value lines on stdout; the timing is the wall
// time of the `steps` steps on one thread (the engine is serial).
#include <CLI/CLI.hpp>

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "bench/dense_packings.hpp"
#include "engine/assembly_csv.hpp"
#include "engine/world.hpp"

using namespace granbend;

namespace {
// User + system CPU time of this process: cpu / wall < 1 means the run shared
// its core with other jobs (LAMMPS prints the same as "% CPU use").
double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Time granbend steps on a dense relaxed periodic packing"};
  std::string shape = "circle", export_csv, damping = "local";
  std::size_t n = 4096;
  std::uint64_t steps = 2000, warmup = 0;
  double dt = 0.0, skin = WorldParams{}.skin, circle_pair_skin = WorldParams{}.circle_pair_skin;
  bool no_profile = false, sort_spatially = false, shuffle = false, record_every_step = false;
  int threads = 1, pair_lanes_flag = 0;
  std::uint64_t record_every = 0;
  app.add_option("--shape", shape, "circle, oval or nobby")->check(CLI::IsMember({"circle", "oval", "nobby"}));
  app.add_option("--n", n, "particle count, 1024 k^2 (1024, 4096, 16384, ...)");
  app.add_option("--steps", steps, "timed steps")->check(CLI::PositiveNumber);
  app.add_option("--warmup", warmup, "untimed steps before the timed ones");
  app.add_option("--export-csv", export_csv, "write the packing as an assembly CSV and run the re-imported CSV");
  app.add_option("--damping", damping, "none (plain Newtonian, as the LAMMPS run) or local (Cundall 0.7, the default)")
      ->check(CLI::IsMember({"none", "local"}));
  app.add_option("--dt", dt, "time step (default: the engine's, 0.1 sqrt(m_min / k))");
  app.add_option("--skin", skin, "Verlet skin")->check(CLI::PositiveNumber);
  app.add_option("--circle-pair-skin", circle_pair_skin, "the nobbies' circle pairs' skin (0: search every step)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--threads", threads, "threads stepping the one assembly (WorldParams::threads)")->check(CLI::Range(1, 256));
  app.add_option("--pair-lanes,--disk-lanes", pair_lanes_flag,
                 "pairs computed at once (WorldParams::pair_lanes): 2 (disks in SSE2, the ovals' persisting "
                 "contacts one by one), 4 (AVX2 where the processor has it), 0 the engine's choice")
      ->check(CLI::IsMember({0, 2, 4}));
  app.add_flag("--no-profile", no_profile, "turn the per-stage timers off (world.profile_enabled = false)");
  app.add_flag("--record-every-step", record_every_step,
               "write the contact records at every timed step (World::contacts_wanted), not only at the last "
               "one and the energy checks' as the engine's own loops do");
  app.add_option("--record-every", record_every,
                 "write the contact records at every N-th timed step and the last (the loading's servo reads "
                 "them every kCellControlInterval = 5 steps); 0: the last only");
  app.add_flag("--sort-spatially", sort_spatially,
               "diagnostic: renumber the particles in spatial bins before running (after any export; LAMMPS sorts "
               "its atoms so; the generated numbering is random in space)");
  app.add_flag("--shuffle", shuffle,
               "diagnostic: renumber the particles in a random order (seeded) before running, as a packing made at "
               "that size is numbered (the tiled 4096 and 16384 packings keep each tile's particles together)")
      ->excludes("--sort-spatially");
  CLI11_PARSE(app, argc, argv);

  try {
    WorldParams params;
    params.damping = damping == "none" ? DampingStyle::None : DampingStyle::CundallLocal;
    params.skin = skin;
    const ShapeKind kind = bench::parse_bench_shape(shape);
    World w = bench::dense_packing(kind, n, params, &std::cerr);
    if (!export_csv.empty()) {
      export_assembly_csv(w, export_csv);
      ShapeLibrary lib;
      lib.circle = bench::bench_shape_spec(ShapeKind::Circle);
      lib.oval = bench::bench_shape_spec(ShapeKind::Oval);
      lib.nobby = bench::bench_shape_spec(ShapeKind::Nobby);
      World imported = import_assembly_csv(export_csv, params, lib);
      if (imported.particles.count() != w.particles.count() || !imported.cell.periodic ||
          imported.cell.lx != w.cell.lx || imported.cell.ly != w.cell.ly)
        throw std::runtime_error(export_csv + ": the re-imported packing differs from the exported one");
      w = std::move(imported);
      std::cerr << "granbend_dense_run: exported " << export_csv << " and running the re-imported packing\n";
    }
    if (sort_spatially) w = bench::reorder_particles(w, bench::spatial_order(w));
    if (shuffle) {
      std::vector<std::uint32_t> order(w.particles.count());
      std::iota(order.begin(), order.end(), 0u);
      std::shuffle(order.begin(), order.end(), std::mt19937_64(20261223));  // (libstdc++: the same order everywhere)
      w = bench::reorder_particles(w, order);
    }
    if (dt > 0.0) w.dt = dt;
    w.params.threads = threads;
    w.params.circle_pair_skin = circle_pair_skin;
    w.params.pair_lanes = pair_lanes_flag == 2   ? WorldParams::PairLanes::Two
                               : pair_lanes_flag == 4 ? WorldParams::PairLanes::Four
                                                 : WorldParams::PairLanes::Auto;
    w.profile_enabled = !no_profile;

    // Setup (untimed, as in LAMMPS): build the pair list, evaluate forces once.
    rebuild_pairs(w);
    update_geometry(w);
    collide(w);
    const std::size_t contacts_initial = w.contacts.size();
    run(w, warmup);
    w.profile = Profile{};
    const std::uint64_t builds0 = w.pair_list.builds, mask_builds0 = w.pair_list.circle_pairs.builds;

    const double cpu0 = cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    // As advance() (relax.cpp): records for the steps whose contacts are read, here the last one (the
    // digest's) and the energy checks' (step() records those by itself).
    if (record_every_step) record_every = 1;
    if (record_every == 0) {
      w.contacts_wanted = false;
      run(w, steps - 1);
    } else {
      for (std::uint64_t k = 0; k + 1 < steps; ++k) {
        w.contacts_wanted = k % record_every == 0;
        run(w, 1);
      }
    }
    w.contacts_wanted = true;
    run(w, 1);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = cpu_seconds() - cpu0;

    const Particles& p = w.particles;
    double ke = 0.0, erot = 0.0;
    for (std::size_t i = 0; i < p.count(); ++i) {
      ke += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
      erot += 0.5 * p.inertia[i] * p.w[i] * p.w[i];
    }
    const double dn = static_cast<double>(p.count());
    const Profile& prof = w.profile;
    std::printf("granbend_shape=%s\n", shape.c_str());
    std::printf("granbend_particles=%zu\n", p.count());
    std::printf("granbend_steps=%llu\n", static_cast<unsigned long long>(steps));
    std::printf("granbend_damping=%s\n", damping.c_str());
    std::printf("granbend_numbering=%s\n", sort_spatially ? "spatial" : shuffle ? "shuffled" : "generated");
    std::printf("granbend_threads=%d\n", threads);
    std::printf("granbend_dt=%.17g\n", w.dt);
    std::printf("granbend_skin=%.17g\n", w.params.skin);
    std::printf("granbend_kn=%.17g\ngranbend_kt=%.17g\ngranbend_mu=%.17g\n", w.params.law.kn, w.params.law.kt,
                w.params.law.mu);
    std::printf("granbend_cell=%.17g,%.17g\n", w.cell.lx, w.cell.ly);
    std::printf("granbend_contacts_initial=%zu\n", contacts_initial);
    std::printf("granbend_contacts_final=%zu\n", w.contacts.size());
    std::printf("granbend_coordination_initial=%.6f\n", 2.0 * static_cast<double>(contacts_initial) / dn);
    std::printf("granbend_coordination_final=%.6f\n", 2.0 * static_cast<double>(w.contacts.size()) / dn);
    std::printf("granbend_pairs_per_particle=%.4f\n", static_cast<double>(w.pair_list.pairs.size()) / dn);
    std::printf("granbend_pair_builds=%llu\n", static_cast<unsigned long long>(w.pair_list.builds - builds0));
    std::printf("granbend_circle_pair_builds=%llu\n",
                static_cast<unsigned long long>(w.pair_list.circle_pairs.builds - mask_builds0));
    std::printf("granbend_ke_final=%.10g\ngranbend_erot_final=%.10g\n", ke, erot);
    // FNV-1a over the bits of the final state (positions, velocities, forces, tangential springs and
    // the contact records): equal digests mean bit-identical runs (for checking that a faster step
    // changes nothing).
    {
      std::uint64_t h = 1469598103934665603ull;
      auto mix = [&h](const void* data, std::size_t bytes) {
        const auto* b = static_cast<const unsigned char*>(data);
        for (std::size_t k = 0; k < bytes; ++k) h = (h ^ b[k]) * 1099511628211ull;
      };
      for (const std::vector<double>* col : {&p.x, &p.y, &p.theta, &p.vx, &p.vy, &p.w, &p.fx, &p.fy, &p.tz})
        mix(col->data(), col->size() * sizeof(double));
      for (const NeighborPair& pair : w.pair_list.pairs)
        for (int s = 0; s < pair.slot_count; ++s) mix(&pair.slots[s].tangential_spring, sizeof(double));
      for (const Contact& c : w.contacts) {
        const double v[] = {c.point.x(), c.point.y(), c.normal.x(), c.normal.y(), c.branch.x(), c.branch.y(),
                            c.overlap, c.fn, c.ft, c.sliding ? 1.0 : 0.0};
        const std::uint32_t ij[] = {c.i, c.j};
        mix(ij, sizeof ij);
        mix(v, sizeof v);
      }
      const EnergyAccumulators& e = w.energy;
      const double en[] = {e.initial, e.boundary_work, e.body_damping, e.friction, e.contact_damping, e.opened, e.kinetic};
      mix(en, sizeof en);
      std::printf("granbend_state_digest=%016llx\n", static_cast<unsigned long long>(h));
    }
    // how the last force evaluation shared the pairs among the threads (engine/collide.cpp)
    std::printf("granbend_thread_split=%s\n", w.pair_list.split.used == 1 ? "owners" : w.pair_list.split.used == 2 ? "gather" : "serial");
    if (w.profile_enabled && prof.total() > 0.0) {
      const double t = prof.total();
      std::printf("granbend_share_pairs=%.4f\ngranbend_share_geometry=%.4f\ngranbend_share_collide=%.4f\n"
                  "granbend_share_integrate=%.4f\ngranbend_share_checks=%.4f\n",
                  prof.update_pairs / t, prof.update_geometry / t, prof.collide / t, prof.integrate / t,
                  prof.checks / t);
    }
    std::printf("granbend_loop_seconds=%.6g\n", seconds);
    std::printf("granbend_cpu_use=%.3f\n", cpu / seconds);
    std::printf("granbend_ns_per_particle_step=%.6g\n", seconds * 1e9 / (static_cast<double>(steps) * dn));
  } catch (const std::exception& e) {
    std::cerr << "granbend_dense_run: error: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
