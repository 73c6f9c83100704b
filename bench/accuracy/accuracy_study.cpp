// accuracy_study: run time against error of the probe moduli (issue 6, "run time against
// error"). For fixed assemblies (saved biaxial states, cached), it varies one numerical factor
// at a time around the presets' defaults and writes one CSV row per (assembly, state, factor
// value): the moduli K_eps^load, K_eps^unload, K_psi, K_theta (Eqs. 9-11; through-centres RVE,
// imposed strain measures, as in the paper's tables), the largest boundary/contact-sum mismatch
// (Eqs. 5-8), steps and CPU seconds. Errors against the converged reference row are computed
// by bench/accuracy/analyse.py.
//
//   accuracy_study --out study.csv --cache DIR [--presets presets/paper] [--assemblies circle256,...]
//                  [--axes dt,damping,tolerance,ramp,increment,rate] [--jobs 1]
//
// Every row is deterministic (fixed seeds; the engine is serial and bitwise reproducible);
// only the CPU times vary with the machine's load.
#include <time.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app/preset.hpp"
#include "engine/biaxial_loading.hpp"
#include "engine/flexible_boundary.hpp"
#include "engine/packing.hpp"
#include "engine/probe.hpp"
#include "engine/rve.hpp"
#include "engine/state_file.hpp"

namespace fs = std::filesystem;
using namespace granbend;

namespace {

// CPU time of the calling thread: other engineers' builds share the two cores, so wall time
// would measure them too.
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The numerical settings of the flexible-boundary stage and the probes. The defaults are the
// presets' (presets/paper/*.json, presets/bend.json).
struct Settings {
  double dt_factor = 0.1;
  DampingStyle damping = DampingStyle::CundallLocal;
  double damping_coefficient = 0.7;
  double tolerance = 1e-5;        // force and moment ratio, after the conversion and after each probe
  std::uint64_t ramp_steps = 2000;
  double increment = 1e-4;
  std::uint64_t max_steps = 400'000;  // per relaxation; a row says when it was hit
};

// The converged reference: half the time step, a ramp four times slower in time, a tolerance
// 100 times tighter (Cundall local damping 0.7, increment 1e-4 as in the defaults).
Settings reference_settings() {
  Settings s;
  s.dt_factor = 0.05;
  s.ramp_steps = 16000;  // 16000 * dt(0.05) = 4 * 2000 * dt(0.1)
  s.tolerance = 1e-7;
  s.max_steps = 1'000'000;
  return s;
}

struct Assembly {
  std::string name;   // e.g. circle256_s1
  std::string preset; // presets/paper/<shape>_<n>.json
  std::uint64_t seed;
  std::vector<double> strains;
};

std::string strain_tag(double s) {
  std::ostringstream o;
  o << std::fixed;
  o.precision(1);
  o << s * 100.0;
  return o.str();
}

std::string rate_tag(double r) {
  std::ostringstream o;
  o.precision(3);
  o << r;
  return o.str();
}

// The packed assembly (cached).
World packed(const Preset& preset, const Assembly& a, const fs::path& cache) {
  const fs::path file = cache / (a.name + "_packed.state");
  if (fs::exists(file)) return load_state(file.string());
  PackingParams pp = preset.packing;
  pp.seed = a.seed;
  World w = make_isotropic_packing(pp, preset.world);
  save_state(w, file.string());
  return w;
}

// The biaxial states at the assembly's strains for a loading rate (cached).
std::map<double, World> loaded_states(const Preset& preset, const Assembly& a, double rate,
                                      const std::vector<double>& strains, const fs::path& cache) {
  std::map<double, World> out;
  bool all = true;
  for (double s : strains) {
    const fs::path f = cache / (a.name + "_rate" + rate_tag(rate) + "_strain" + strain_tag(s) + ".state");
    if (fs::exists(f))
      out.emplace(s, load_state(f.string()));
    else
      all = false;
  }
  if (all) return out;
  out.clear();
  World w = packed(preset, a, cache);
  BiaxialLoadingParams bp = preset.biaxial;
  bp.strain_rate = rate;
  bp.save_strains = strains;
  const double t0 = thread_cpu_seconds();
  const std::uint64_t step0 = w.step_count;
  run_biaxial_loading(w, bp, [&](double s, const World& state) {
    save_state(state, (cache / (a.name + "_rate" + rate_tag(rate) + "_strain" + strain_tag(s) + ".state")).string());
    out.emplace(s, state);
  });
  std::ofstream((cache / (a.name + "_rate" + rate_tag(rate) + ".cpu")).string())
      << thread_cpu_seconds() - t0 << ' ' << w.step_count - step0 << '\n';
  return out;
}

struct Row {
  std::string assembly, axis, value;
  double strain = 0, rate = 0;
  Settings s;
  std::size_t particles = 0, rve_members = 0;
  bool ok = true, converged = true;
  std::string error;
  double k_load = NAN, k_unload = NAN, k_psi = NAN, k_theta = NAN, k_load_enc = NAN, k_psi_enc = NAN;
  double mismatch = NAN;
  std::uint64_t steps_flex = 0, steps_probes = 0;
  double cpu_flex = 0, cpu_probes = 0;
};

// Conversion to flexible boundaries, relaxation, RVE, the three probes: what run_member does
// for one saved state (app/experiment.cpp probe_state), with the settings swapped in.
Row measure(const World& periodic, double pressure, const Settings& s) {
  Row r;
  r.s = s;
  try {
    World world = periodic;
    world.params.time_step_factor = s.dt_factor;
    world.params.damping = s.damping;
    world.params.damping_coefficient = s.damping_coefficient;
    check_params(world.params);
    update_time_step(world);
    RelaxCriterion crit;
    crit.force_ratio = crit.moment_ratio = s.tolerance;
    crit.max_steps = s.max_steps;
    ProbeParams pp;
    pp.strain_increment = s.increment;
    pp.ramp_steps = s.ramp_steps;
    pp.relax = crit;
    double t0 = thread_cpu_seconds();
    FlexibleBoundary boundary = convert_to_flexible(world, pressure);
    const RelaxResult settle = relax_flexible(world, boundary, crit);
    const Rve rve = define_rve(world, boundary);
    r.cpu_flex = thread_cpu_seconds() - t0;
    r.steps_flex = settle.steps;
    r.converged = settle.converged;
    r.particles = world.particles.count();
    r.rve_members = rve.members();
    double worst = 0.0;
    t0 = thread_cpu_seconds();
    for (ProbeKind kind : {ProbeKind::Compression, ProbeKind::Extension, ProbeKind::Bending}) {
      World w = world;
      FlexibleBoundary b = boundary;
      const ProbeResult p = run_probe(w, b, rve, kind, pp);
      r.steps_probes += p.steps;
      r.converged = r.converged && p.relax.converged;
      worst = std::max(worst, p.max_mismatch());
      if (kind == ProbeKind::Compression) {
        r.k_load = p.k_eps[0].imposed;
        r.k_load_enc = p.k_eps[1].imposed;
      } else if (kind == ProbeKind::Extension) {
        r.k_unload = p.k_eps[0].imposed;
      } else {
        r.k_psi = p.k_psi[0].imposed;
        r.k_psi_enc = p.k_psi[1].imposed;
        r.k_theta = p.k_theta[0].imposed;
      }
    }
    r.cpu_probes = thread_cpu_seconds() - t0;
    r.mismatch = worst;
  } catch (const NumericalBlowup& e) {
    r.ok = false;
    r.error = std::string("blow-up: ") + e.what();
  } catch (const std::exception& e) {
    r.ok = false;
    r.error = e.what();
  }
  return r;
}

const char* damping_name(DampingStyle d) {
  switch (d) {
    case DampingStyle::None: return "none";
    case DampingStyle::CundallLocal: return "local";
    case DampingStyle::GlobalViscous: return "viscous";
  }
  return "?";
}

std::string csv_header() {
  return "assembly,strain,axis,value,dt_factor,damping,damping_coefficient,tolerance,ramp_steps,increment,"
         "loading_rate,particles,rve_members,ok,converged,K_eps_load,K_eps_unload,K_psi,K_theta,"
         "K_eps_load_enc,K_psi_enc,max_sum_mismatch,steps_flexible,steps_probes,cpu_flexible,cpu_probes,error\n";
}

std::string csv_row(const Row& r) {
  std::ostringstream o;
  o.precision(10);
  std::string err = r.error;
  std::replace(err.begin(), err.end(), ',', ';');
  std::replace(err.begin(), err.end(), '\n', ' ');
  o << r.assembly << ',' << r.strain << ',' << r.axis << ',' << r.value << ',' << r.s.dt_factor << ','
    << damping_name(r.s.damping) << ',' << r.s.damping_coefficient << ',' << r.s.tolerance << ',' << r.s.ramp_steps << ','
    << r.s.increment << ',' << r.rate << ',' << r.particles << ',' << r.rve_members << ',' << r.ok << ',' << r.converged
    << ',' << r.k_load << ',' << r.k_unload << ',' << r.k_psi << ',' << r.k_theta << ',' << r.k_load_enc << ','
    << r.k_psi_enc << ',' << r.mismatch << ',' << r.steps_flex << ',' << r.steps_probes << ',' << r.cpu_flex << ','
    << r.cpu_probes << ',' << err << '\n';
  return o.str();
}

struct Job {
  std::string assembly, axis, value;
  double strain, rate, pressure;
  const World* state;
  Settings s;
};

// The factor values of each axis (one factor at a time, the rest at the defaults).
void add_axes(std::vector<Job>& jobs, const std::string& name, double strain, double rate, double pressure,
              const World* state, const std::vector<std::string>& axes, bool full) {
  auto want = [&](const std::string& a) { return std::find(axes.begin(), axes.end(), a) != axes.end(); };
  auto add = [&](const std::string& axis, const std::string& value, const Settings& s) {
    jobs.push_back({name, axis, value, strain, rate, pressure, state, s});
  };
  add("reference", "ref", reference_settings());
  {
    // A second, equally converged reference (another time step): the spread between the two is
    // the floor below which an "error" is the path sensitivity of a frictional packing.
    Settings b = reference_settings();
    b.dt_factor = 0.04;
    b.ramp_steps = 20000;
    add("reference_b", "ref_b", b);
  }
  add("default", "default", Settings{});
  if (want("dt"))
    for (double f : {0.05, 0.2, 0.3, 0.4, 0.5}) {
      Settings s;
      s.dt_factor = f;
      // The same ramp duration in time: the dt axis isolates the integration error.
      s.ramp_steps = static_cast<std::uint64_t>(std::llround(2000.0 * 0.1 / f));
      add("dt", rate_tag(f), s);
    }
  if (want("damping")) {
    for (double a : {0.3, 0.5, 0.8, 0.9}) {
      Settings s;
      s.damping_coefficient = a;
      add("damping", "local " + rate_tag(a), s);
    }
    for (double c : {0.03, 0.1, 0.3, 1.0}) {
      Settings s;
      s.damping = DampingStyle::GlobalViscous;
      s.damping_coefficient = c;
      add("damping", "viscous " + rate_tag(c), s);
    }
  }
  if (want("tolerance"))
    for (double t : {1e-3, 3e-4, 1e-4, 3e-5, 3e-6, 1e-6}) {
      Settings s;
      s.tolerance = t;
      add("tolerance", rate_tag(t), s);
    }
  if (want("ramp"))
    for (std::uint64_t n : {250, 500, 1000, 4000, 8000}) {
      Settings s;
      s.ramp_steps = n;
      add("ramp", std::to_string(n), s);
    }
  if (want("increment")) {
    const std::vector<double> incs = full ? std::vector<double>{2.5e-5, 5e-5, 2e-4, 5e-4, 1e-3, 2e-3, 4e-3}
                                          : std::vector<double>{5e-5, 1e-3, 4e-3};
    for (double inc : incs) {
      Settings s;
      s.increment = inc;  // over the default 2000 steps (the rate grows with the increment)
      add("increment", rate_tag(inc), s);
      if (full) {
        Settings t = s;  // the same rate as the default: steps in proportion
        t.ramp_steps = std::max<std::uint64_t>(100, static_cast<std::uint64_t>(std::llround(2000.0 * inc / 1e-4)));
        add("increment_rate", rate_tag(inc), t);
        Settings u = reference_settings();  // tight settings: is the increment dependence numerical?
        u.increment = inc;
        add("increment_ref", rate_tag(inc), u);
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = "accuracy_study.csv", cache = "accuracy_cache", presets = "presets/paper";
  std::string assemblies_arg = "circle256_s1,circle256_s2,circle256_s3,circle256_s4,circle256_s5,circle256_s6,"
      "circle1024_s1,circle1024_s2,oval256_s1,oval256_s2,nobby256_s1,nobby256_s2,oval1024_s1,nobby1024_s1";
  std::string axes_arg = "dt,damping,tolerance,ramp,increment,rate";
  int jobs_n = 1;
  CLI::App app{"Run time against error of the probe moduli (docs/benchmarks.md)"};
  app.add_option("--out", out, "CSV to write")->capture_default_str();
  app.add_option("--cache", cache, "Directory of the cached packings and biaxial states")->capture_default_str();
  app.add_option("--presets", presets, "Directory of <shape>_<n>.json presets")->capture_default_str();
  app.add_option("--assemblies", assemblies_arg, "Comma-separated <shape><n>_s<seed>")->capture_default_str();
  app.add_option("--axes", axes_arg, "Comma-separated factors to vary")->capture_default_str();
  app.add_option("--jobs", jobs_n, "Rows measured in parallel (CPU time is per thread)")->check(CLI::Range(1, 8));
  CLI11_PARSE(app, argc, argv);
  auto split = [](const std::string& s) {
    std::vector<std::string> v;
    std::stringstream in(s);
    for (std::string t; std::getline(in, t, ',');)
      if (!t.empty()) v.push_back(t);
    return v;
  };
  const std::vector<std::string> axes = split(axes_arg);
  try {
    fs::create_directories(cache);
    std::vector<Job> jobs;
    std::vector<std::unique_ptr<World>> states;  // kept alive for the jobs
    std::vector<Preset> preset_store;
    // Pass 1 fills the cache (packings and biaxial states) in parallel; pass 2 reads it.
    for (int pass = 0; pass < 2; ++pass) {
    std::vector<std::function<void()>> prep;
    for (const std::string& name : split(assemblies_arg)) {
      // <shape><n>_s<seed>
      const auto us = name.find("_s");
      std::size_t digit = name.find_first_of("0123456789");
      if (us == std::string::npos || digit == std::string::npos || digit > us)
        throw std::invalid_argument("--assemblies: expected <shape><n>_s<seed>, got " + name);
      const std::string shape = name.substr(0, digit), n = name.substr(digit, us - digit);
      Assembly a{name, presets + "/" + shape + "_" + n + ".json", std::stoull(name.substr(us + 2)), {}};
      const Preset preset = load_preset(a.preset);
      // 1 % for every assembly; 15 % (past the peak, Table 1's last row) for the 256 circles.
      const bool circle256 = shape == "circle" && n == "256";
      a.strains = shape == "circle" ? std::vector<double>{0.01, 0.15} : std::vector<double>{0.01};
      const double rate0 = preset.biaxial.strain_rate;
      if (pass == 0) {
        const fs::path cdir = cache;
        prep.push_back([=] {
          std::fprintf(stderr, "accuracy_study: preparing %s\n", a.name.c_str());
          loaded_states(preset, a, rate0, a.strains, cdir);
          if (circle256 && std::find(axes.begin(), axes.end(), "rate") != axes.end())
            for (double rate : {1e-4, 5e-5, 1e-5, 5e-6, 2.5e-6}) loaded_states(preset, a, rate, a.strains, cdir);
        });
        continue;
      }
      auto base = loaded_states(preset, a, rate0, a.strains, cache);
      for (auto& [strain, w] : base) {
        states.push_back(std::make_unique<World>(std::move(w)));
        const bool full = shape == "circle";
        // At 15 % only the probe-increment axis (the open question of docs/reproduction.md)
        // and the reference rows.
        const std::vector<std::string> use =
            strain > 0.1 ? std::vector<std::string>{"increment"} : axes;
        std::vector<std::string> chosen;
        for (const auto& x : use)
          if (std::find(axes.begin(), axes.end(), x) != axes.end()) chosen.push_back(x);
        add_axes(jobs, name, strain, rate0, preset.biaxial.pressure, states.back().get(), chosen, full);
      }
      // Loading rate of the initial compression (256 circles at 1 and 15 %): each rate gives its own
      // state; probes at the default settings, the slowest rate's reference row is the reference.
      if (circle256 && std::find(axes.begin(), axes.end(), "rate") != axes.end()) {
        for (double rate : {1e-4, 5e-5, 1e-5, 5e-6, 2.5e-6}) {
          auto st = loaded_states(preset, a, rate, a.strains, cache);
          for (auto& [strain, w] : st) {
            states.push_back(std::make_unique<World>(std::move(w)));
            if (rate == 2.5e-6)
              jobs.push_back({name, "rate_reference", rate_tag(rate), strain, rate, preset.biaxial.pressure,
                              states.back().get(), reference_settings()});
            jobs.push_back({name, "rate", rate_tag(rate), strain, rate, preset.biaxial.pressure, states.back().get(),
                            Settings{}});
          }
        }
        // The default rate's row on this axis is the "default" row of the 1 % state.
      }
    }
    if (pass == 0) {
      // Largest tasks first (1024 ovals and nobbies generate slowly).
      std::reverse(prep.begin(), prep.end());
      std::atomic<std::size_t> next_prep{0};
      std::vector<std::thread> pool;
      for (int t = 0; t < jobs_n; ++t)
        pool.emplace_back([&] {
          for (std::size_t k; (k = next_prep++) < prep.size();) {
            try {
              prep[k]();
            } catch (const std::exception& e) {  // reported; pass 2 retries it on the main thread
              std::fprintf(stderr, "accuracy_study: preparation failed: %s\n", e.what());
            }
          }
        });
      for (auto& t : pool) t.join();
    }
    }
    std::fprintf(stderr, "accuracy_study: %zu rows\n", jobs.size());
    std::ofstream file(out);
    if (!file) throw std::runtime_error("cannot write " + out);
    file << csv_header();
    std::mutex mu;
    std::atomic<std::size_t> next{0};
    std::size_t done = 0;
    auto worker = [&] {
      for (std::size_t k; (k = next++) < jobs.size();) {
        const Job& j = jobs[k];
        Row r = measure(*j.state, j.pressure, j.s);
        r.assembly = j.assembly;
        r.axis = j.axis;
        r.value = j.value;
        r.strain = j.strain;
        r.rate = j.rate;
        std::lock_guard<std::mutex> lock(mu);
        file << csv_row(r) << std::flush;
        ++done;
        std::fprintf(stderr, "[%zu/%zu] %s %.0f%% %s=%s: K_load %.4f K_psi %.4f cpu %.1f s%s\n", done, jobs.size(),
                     j.assembly.c_str(), 100 * j.strain, j.axis.c_str(), j.value.c_str(), r.k_load, r.k_psi,
                     r.cpu_flex + r.cpu_probes, r.ok ? (r.converged ? "" : " (NOT converged)") : " FAILED");
      }
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < jobs_n; ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "accuracy_study: %s\n", e.what());
    return 2;
  }
  return 0;
}
