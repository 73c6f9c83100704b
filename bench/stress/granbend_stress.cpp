// Long stress runs (docs/stability.md); the quick versions are in
// tests/test_stability.cpp. One case per invocation, results as CSV on stdout:
//   timestep   hex lattice (Z = 6) and the dense 1024-circle packing, undamped,
//              safety factors 0.1 .. 5: steps until a blow-up and which check saw it
//   overlap    two disks imported from CSV at initial overlaps 0.05 .. 0.5 of the radius
//   friction   dense packing sheared at mu = 0, 0.5, 1e6: budget error, friction work
//   stiffness  the same at kn = kt = 1e-2 .. 1e4 (dt follows sqrt(m/k))
//   ovals      frictionless oval gas, aspect ratio 1.3 .. 4: blow-ups, energy error
//   long       a million steps of the dense packing under cyclic strain: budget drift
//   overhead   energy bookkeeping on vs off, interleaved chunks on the dense packings
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "bench/dense_packings.hpp"
#include "engine/assembly_csv.hpp"
#include "engine/energy_budget.hpp"
#include "engine/packing.hpp"
#include "engine/random.hpp"
#include "engine/relax.hpp"

using namespace granbend;

namespace {

struct Outcome {
  bool blew_up = false;
  std::uint64_t steps = 0;
  std::string what;
};

template <class F>
Outcome guarded(World& w, std::uint64_t steps, F&& body) {
  Outcome o;
  const std::uint64_t s0 = w.step_count;
  try {
    body(w, steps);
  } catch (const NumericalBlowup& e) {
    o.blew_up = true;
    o.what = e.what();
  }
  o.steps = w.step_count - s0;
  return o;
}

std::string csv_text(const std::string& s) {
  std::string q = "\"";
  for (char c : s) q += c == '"' ? '\'' : c;
  return q + "\"";
}

void perturb(World& w, double v, std::uint64_t seed) {
  Random rng(seed);
  for (std::size_t i = 0; i < w.particles.count(); ++i) {
    w.particles.vx[i] += rng.uniform(-v, v);
    w.particles.vy[i] += rng.uniform(-v, v);
  }
  reset_energy_budget(w);
}

void case_timestep(std::uint64_t steps) {
  std::printf("assembly,safety,steps,blew_up,budget_rel_error,message\n");
  for (const char* which : {"hex_lattice", "dense_circles_1024"}) {
    for (double f : {0.1, 0.25, 0.4, 0.5, 0.55, 0.6, 0.7, 0.8, 1.0, 1.41, 2.0, 5.0}) {
      WorldParams wp;
      wp.damping = DampingStyle::None;
      wp.time_step_factor = f;
      World w = std::string(which) == "hex_lattice" ? make_hex_lattice(32, 32, 1.0, 1e-3, wp)
                                                    : bench::base_packing(ShapeKind::Circle);
      w.params.damping = DampingStyle::None;
      w.params.time_step_factor = f;
      update_time_step(w);
      perturb(w, 1e-4, 5);
      const Outcome o = guarded(w, steps, [](World& x, std::uint64_t n) { run(x, n); });
      const EnergyBudget b = energy_budget(w);
      std::printf("%s,%g,%llu,%d,%.3g,%s\n", which, f, static_cast<unsigned long long>(o.steps), o.blew_up,
                  b.relative_error(), csv_text(o.what).c_str());
      std::fflush(stdout);
    }
  }
}

void case_overlap() {
  std::printf("overlap_over_radius,steps,blew_up,kinetic_after_over_initial,message\n");
  for (double f : {0.05, 0.1, 0.2, 0.24, 0.26, 0.5, 0.9}) {
    std::ostringstream csv;
    csv.precision(17);
    csv << "# granbend assembly v1\nshape,size,x,y,angle\ncircle,1,0,0,0\ncircle,1," << 1.0 - 0.5 * f << ",0,0\n";
    WorldParams wp;
    wp.damping = DampingStyle::None;
    wp.time_step_factor = 0.05;
    World w = parse_assembly_csv(csv.str(), "overlap.csv", wp);
    const Outcome o = guarded(w, 20000, [](World& x, std::uint64_t n) { run(x, n); });
    const EnergyBudget b = energy_budget(w);
    std::printf("%g,%llu,%d,%.6f,%s\n", f, static_cast<unsigned long long>(o.steps), o.blew_up,
                b.valid && b.initial > 0 ? b.kinetic / b.initial : 0.0, csv_text(o.what).c_str());
  }
}

// The dense packing with a new law, sheared at constant volume.
void shear_row(const char* label, double value, ContactLaw law, std::uint64_t steps) {
  World w = bench::base_packing(ShapeKind::Circle);
  w.params.law = law;
  update_time_step(w);
  reset_energy_budget(w);
  CellControl c;
  c.x = strain_rate_axis(1e-4);
  c.y = strain_rate_axis(-1e-4);
  const auto t0 = std::chrono::steady_clock::now();
  const Outcome o = guarded(w, steps, [&](World& x, std::uint64_t n) { advance(x, n, &c); });
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const EnergyBudget b = energy_budget(w);
  std::printf("%s,%g,%llu,%d,%.4g,%.4g,%.4g,%.4g,%.3g,%s\n", label, value, static_cast<unsigned long long>(o.steps),
              o.blew_up, b.boundary_work, b.friction, b.body_damping, b.stored(),
              std::abs(b.residual()) / std::max(std::abs(b.boundary_work), 1e-300), csv_text(o.what).c_str());
  (void)secs;
  std::fflush(stdout);
}

void case_friction(std::uint64_t steps) {
  std::printf("parameter,value,steps,blew_up,boundary_work,friction,damping,stored,residual_over_work,message\n");
  for (double mu : {0.0, 0.5, 1e6}) {
    ContactLaw law;
    law.mu = mu;
    shear_row("mu", mu, law, steps);
  }
}

void case_stiffness(std::uint64_t steps) {
  std::printf("parameter,value,steps,blew_up,boundary_work,friction,damping,stored,residual_over_work,message\n");
  for (double k : {1e-2, 1e-1, 1.0, 1e2, 1e4}) {
    ContactLaw law;
    law.kn = law.kt = k;
    shear_row("kn", k, law, steps);
  }
}

void case_ovals(std::uint64_t steps) {
  std::printf("aspect_ratio,steps,blew_up,contact_steps,budget_rel_error,message\n");
  for (double ar : {1.3, 1.5, 2.0, 2.5, 3.0, 4.0, 6.0}) {
    World w;
    w.params.damping = DampingStyle::None;
    w.params.law.mu = 0.0;
    w.cell.lx = w.cell.ly = 48.0;
    ShapeSpec oval;
    oval.kind = ShapeKind::Oval;
    oval.oval.aspect_ratio = ar;
    const int shape = add_shape(w, oval);
    Random rng(3);
    for (int r = 0; r < 16; ++r)
      for (int c = 0; c < 16; ++c) {
        const std::uint32_t k = add_particle(w, shape, 1.0, {3.0 * c + 1.5, 3.0 * r + 1.5}, rng.uniform(0, 2 * kPi));
        w.particles.vx[k] = rng.uniform(-1e-2, 1e-2);
        w.particles.vy[k] = rng.uniform(-1e-2, 1e-2);
        w.particles.w[k] = rng.uniform(-1e-2, 1e-2);
      }
    update_time_step(w);
    std::uint64_t contact_steps = 0;
    const Outcome o = guarded(w, steps, [&](World& x, std::uint64_t n) {
      for (std::uint64_t s = 0; s < n; ++s) {
        step(x);
        contact_steps += x.contacts.size();
      }
    });
    std::printf("%g,%llu,%d,%llu,%.3g,%s\n", ar, static_cast<unsigned long long>(o.steps), o.blew_up,
                static_cast<unsigned long long>(contact_steps), energy_budget(w).relative_error(),
                csv_text(o.what).c_str());
    std::fflush(stdout);
  }
}

void case_long(std::uint64_t steps) {
  // Cyclic biaxial strain (period 200000 steps, amplitude 1e-3) with local
  // damping: energy goes in and out; the budget must not drift.
  World w = bench::base_packing(ShapeKind::Circle);
  reset_energy_budget(w);
  std::printf("step,boundary_work,stored,dissipated,residual,residual_over_dissipated,wall_s\n");
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t period = 200000, chunk = 10000;
  CellControl c;
  const Outcome o = guarded(w, steps, [&](World& x, std::uint64_t n) {
    for (std::uint64_t s = 0; s < n; s += chunk) {
      const double phase = 2.0 * kPi * static_cast<double>(s) / static_cast<double>(period);
      const double rate = 1e-3 * 2.0 * kPi / (static_cast<double>(period) * x.dt) * std::cos(phase);
      c.x = strain_rate_axis(rate);
      c.y = strain_rate_axis(-rate);
      advance(x, chunk, &c);
      if ((s + chunk) % 100000 == 0) {
        const EnergyBudget b = energy_budget(x);
        std::printf("%llu,%.6g,%.6g,%.6g,%.3g,%.3g,%.1f\n", static_cast<unsigned long long>(s + chunk),
                    b.boundary_work, b.stored(), b.dissipated(), b.residual(),
                    b.dissipated() > 0 ? b.residual() / b.dissipated() : 0.0,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        std::fflush(stdout);
      }
    }
  });
  if (o.blew_up) std::printf("# blew up after %llu steps: %s\n", static_cast<unsigned long long>(o.steps), o.what.c_str());
}

void case_overhead(std::uint64_t steps, int rounds) {
  std::printf("shape,n,ns_per_particle_step_on,ns_per_particle_step_off,ratio_on_over_off\n");
  for (ShapeKind kind : {ShapeKind::Circle, ShapeKind::Oval, ShapeKind::Nobby}) {
    World on = bench::base_packing(kind), off = on;
    on.profile_enabled = off.profile_enabled = false;
    off.energy.enabled = false;
    run(on, 5);
    run(off, 5);
    std::vector<double> t_on, t_off;
    for (int r = 0; r < rounds; ++r)
      for (World* w : {&on, &off}) {
        const auto t0 = std::chrono::steady_clock::now();
        run(*w, steps);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        (w == &on ? t_on : t_off).push_back(s * 1e9 / (static_cast<double>(steps) * static_cast<double>(on.particles.count())));
      }
    std::sort(t_on.begin(), t_on.end());
    std::sort(t_off.begin(), t_off.end());
    const double mon = t_on[t_on.size() / 2], moff = t_off[t_off.size() / 2];
    std::printf("%s,%zu,%.2f,%.2f,%.4f\n", std::string(to_string(kind)).c_str(), on.particles.count(), mon, moff, mon / moff);
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"granbend stress runs (docs/stability.md)"};
  std::string which;
  std::uint64_t steps = 0;
  int rounds = 15;
  app.add_option("case", which, "timestep, overlap, friction, stiffness, ovals, long, overhead")
      ->required()
      ->check(CLI::IsMember({"timestep", "overlap", "friction", "stiffness", "ovals", "long", "overhead"}));
  app.add_option("--steps", steps, "steps per run (0 = the case's default)");
  app.add_option("--rounds", rounds, "overhead: interleaved on/off rounds");
  CLI11_PARSE(app, argc, argv);
  if (which == "timestep") case_timestep(steps ? steps : 100000);
  if (which == "overlap") case_overlap();
  if (which == "friction") case_friction(steps ? steps : 100000);
  if (which == "stiffness") case_stiffness(steps ? steps : 100000);
  if (which == "ovals") case_ovals(steps ? steps : 200000);
  if (which == "long") case_long(steps ? steps : 1000000);
  if (which == "overhead") case_overhead(steps ? steps : 200, rounds);
  return 0;
}
