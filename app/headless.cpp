#include "headless.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/equilibrium.hpp"
#include "engine/input_error.hpp"
#include "engine/state_file.hpp"
#include "engine/stress.hpp"
#include "engine/text_file.hpp"
#include "preset.hpp"

namespace granbend {

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

std::string strain_tag(double strain) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(3) << strain * 100.0;
  return s.str();
}

json profile_json(const Profile& p) {
  return {{"steps", p.steps},
          {"seconds", {{"update_pairs", p.update_pairs},
                       {"update_geometry", p.update_geometry},
                       {"collide", p.collide},
                       {"integrate", p.integrate},
                       {"checks", p.checks},
                       {"total", p.total()}}}};
}

void write_curve_csv(const std::vector<BiaxialRecord>& curve, const std::string& path) {
  std::ostringstream out;
  out << std::setprecision(10);
  out << "step,time,strain_11,strain_22,volumetric_strain,sigma_11,sigma_22,stress_ratio,coordination\n";
  for (const BiaxialRecord& r : curve)
    out << r.step << ',' << r.time << ',' << r.strain_11 << ',' << r.strain_22 << ',' << r.volumetric_strain << ','
        << r.sigma_11 << ',' << r.sigma_22 << ',' << r.stress_ratio << ',' << r.coordination << '\n';
  write_file_atomically(path, out.str());
}

class Progress {
 public:
  explicit Progress(bool quiet) : quiet_(quiet), t0_(std::chrono::steady_clock::now()) {}
  void say(const std::string& line) const {
    if (quiet_) return;
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    std::fprintf(stderr, "[%7.1fs] %s\n", t, line.c_str());
  }

 private:
  bool quiet_;
  std::chrono::steady_clock::time_point t0_;
};

json run_member(const Preset& preset, std::uint64_t seed, const fs::path& out, const Progress& progress) {
  json member{{"seed", seed}};
  const std::string tag = "seed" + std::to_string(seed);
  const auto t0 = std::chrono::steady_clock::now();
  World world;
  if (!preset.import_csv.empty()) {
    progress.say(tag + ": importing " + preset.import_csv);
    world = import_assembly_csv(preset.import_csv, preset.world, preset.shapes);
    member["assembly"] = {{"source", preset.import_csv}, {"particles", world.particles.count()}};
  } else {
    PackingParams pp = preset.packing;
    pp.seed = seed;
    progress.say(tag + ": generating " + std::to_string(pp.count) + " " + std::string(to_string(pp.shape.kind)) +
                 " particles");
    PackingReport report;
    world = make_isotropic_packing(pp, preset.world, &report);
    member["assembly"] = {{"particles", world.particles.count()},
                          {"steps", report.steps},
                          {"converged", report.converged},
                          {"solid_fraction", report.solid_fraction},
                          {"coordination", report.coordination},
                          {"pressure", pressure(cell_stress(world))}};
    progress.say(tag + ": packed, solid fraction " + std::to_string(report.solid_fraction) + ", coordination " +
                 std::to_string(report.coordination));
  }
  if (preset.biaxial_enabled && world.cell.periodic) {
    progress.say(tag + ": biaxial compression to " + strain_tag(preset.biaxial.save_strains.empty()
                                                                   ? 0.0
                                                                   : preset.biaxial.save_strains.back()) + " %");
    json states = json::array();
    fs::create_directories(out / "states");
    const BiaxialResult result = run_biaxial_loading(world, preset.biaxial, [&](double strain, const World& state) {
      json s{{"strain", strain}, {"step", state.step_count}};
      if (preset.save_states) {
        const fs::path file = out / "states" / (tag + "_strain" + strain_tag(strain) + ".state");
        save_state(state, file.string());
        s["file"] = fs::relative(file, out).string();
      }
      const Mat2 sigma = cell_stress(state);
      s["sigma_11"] = sigma(0, 0);
      s["sigma_22"] = sigma(1, 1);
      states.push_back(s);
      progress.say(tag + ": state at " + strain_tag(strain) + " % strain, sigma11/sigma22 = " +
                   std::to_string(sigma(0, 0) / sigma(1, 1)));
    });
    const fs::path curve = out / ("initial_loading_" + tag + ".csv");
    write_curve_csv(result.curve, curve.string());
    const BiaxialRecord& last = result.curve.back();
    member["biaxial"] = {{"states", states},
                         {"curve", fs::relative(curve, out).string()},
                         {"final", {{"strain_11", last.strain_11},
                                    {"sigma_11", last.sigma_11},
                                    {"sigma_22", last.sigma_22},
                                    {"stress_ratio", last.stress_ratio},
                                    {"volumetric_strain", last.volumetric_strain},
                                    {"coordination", last.coordination}}}};
  }
  if (preset.dynamics_steps > 0) {
    progress.say(tag + ": plain dynamics, " + std::to_string(preset.dynamics_steps) + " steps");
    run(world, preset.dynamics_steps);
    const EnergyMeasure e = measure_energy(world);
    member["dynamics"] = {{"steps", preset.dynamics_steps}, {"kinetic_energy", e.kinetic}, {"elastic_energy", e.elastic}};
  }
  if (preset.export_csv) {
    export_assembly_csv(world, (out / ("assembly_" + tag + ".csv")).string());
    export_contacts_csv(world, (out / ("contacts_" + tag + ".csv")).string());
  }
  member["profile"] = profile_json(world.profile);
  member["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return member;
}

}  // namespace

int run_headless(const HeadlessOptions& options) {
  const Progress progress(options.quiet);
  Preset preset;
  try {
    preset = load_preset(options.preset_path);
  } catch (const InputError& e) {
    std::fprintf(stderr, "granbend: error: %s\n", e.what());
    return kExitInputError;
  }
  if (options.seed_override >= 0) preset.seeds = {static_cast<std::uint64_t>(options.seed_override)};
  const fs::path out(options.out_dir);
  json results{{"preset", preset.name}, {"preset_file", preset.source}, {"format", "granbend-results 1"},
               {"members", json::array()}};
  try {
    fs::create_directories(out);
    for (std::uint64_t seed : preset.seeds) {
      results["members"].push_back(run_member(preset, seed, out, progress));
      write_file_atomically((out / "results.json").string(), results.dump(2) + "\n");  // a killed run keeps what it finished
    }
  } catch (const InputError& e) {
    std::fprintf(stderr, "granbend: error: %s\n", e.what());
    return kExitInputError;
  } catch (const NumericalBlowup& e) {
    std::fprintf(stderr, "granbend: error: %s\n", e.what());
    results["error"] = {{"kind", "numerical_blowup"}, {"step", e.step}, {"particle", e.particle}, {"message", e.what()}};
    write_file_atomically((out / "results.json").string(), results.dump(2) + "\n");
    return kExitNumericalBlowup;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "granbend: error: %s\n", e.what());
    return kExitRuntimeError;
  }
  // Summary on stdout.
  std::printf("granbend: preset '%s', %zu member(s), results in %s\n", preset.name.c_str(), preset.seeds.size(),
              (out / "results.json").string().c_str());
  for (const json& m : results["members"]) {
    std::printf("  seed %llu: %zu particles", static_cast<unsigned long long>(m["seed"].get<std::uint64_t>()),
                m["assembly"]["particles"].get<std::size_t>());
    if (m.contains("biaxial"))
      for (const json& s : m["biaxial"]["states"])
        std::printf(", %.1f%%: sigma11/sigma22 = %.3f", 100.0 * s["strain"].get<double>(),
                    s["sigma_11"].get<double>() / s["sigma_22"].get<double>());
    std::printf(" (%.1f s)\n", m["wall_seconds"].get<double>());
  }
  return kExitOk;
}

}  // namespace granbend
