// probe_study: what one saved biaxial state gives under each probe style, with the time series
// of a continued probe (docs/reproduction.md, "How the probes are run"). For a state file saved
// by a headless run (output.save_states), it converts the state as the experiment does, runs the
// requested probes and prints one line per probe; --series writes every sample of the continued
// probes (imposed and measured strains, the RVE's stresses, the kinetic ratio) as CSV.
//
//   probe_study --state S.state --preset P.json [--style continued|relaxed] [--kinds compression,...]
//               [--strain 2e-3] [--transient 0] [--sample 20] [--lx0 L] [--series out.csv]
//
// The continued probes' rate is the preset's biaxial strain_rate * lx0 / lx (lx0: the cell's width
// at the start of the loading, --lx0; default the state's own, right at 0 %).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "app/preset.hpp"
#include "engine/probe.hpp"
#include "engine/state_file.hpp"
#include "engine/stress.hpp"

using namespace granbend;

int main(int argc, char** argv) {
  CLI::App app{"probe_study: probes of one saved state"};
  std::string state_path, preset_path, style = "continued", kinds_text = "compression,extension,bending,null", series;
  double strain = -1, transient = -1, lx0 = 0;
  std::uint64_t sample = 0;
  app.add_option("--state", state_path, "Saved periodic state (granbend-state)")->required();
  app.add_option("--preset", preset_path, "Preset it came from")->required();
  app.add_option("--style", style, "relaxed or continued");
  app.add_option("--kinds", kinds_text, "Probe kinds, comma separated");
  app.add_option("--strain", strain, "Continued: imposed strain of the whole probe");
  app.add_option("--transient", transient, "Continued: strain left out of the fit");
  app.add_option("--sample", sample, "Continued: steps between samples");
  app.add_option("--lx0", lx0, "Cell width at the start of the loading");
  app.add_option("--series", series, "CSV of the continued probes' samples");
  CLI11_PARSE(app, argc, argv);
  const Preset preset = load_preset(preset_path);
  World periodic = load_state(state_path);
  evaluate_contacts(periodic);  // the state file keeps pairs and springs, not contacts
  ProbeParams params = preset.probe;
  params.style = style == "relaxed" ? ProbeStyle::Relaxed : ProbeStyle::Continued;
  if (strain > 0) params.continued_strain = strain;
  if (transient >= 0) params.transient_strain = transient;
  if (sample > 0) params.sample_interval = sample;
  params.strain_rate = preset.biaxial.strain_rate * (lx0 > 0 ? lx0 : periodic.cell.lx) / periodic.cell.lx;
  std::vector<ProbeKind> kinds;
  std::stringstream ks(kinds_text);
  for (std::string k; std::getline(ks, k, ',');)
    kinds.push_back(k == "compression" ? ProbeKind::Compression
                    : k == "extension" ? ProbeKind::Extension
                    : k == "bending"   ? ProbeKind::Bending
                                       : ProbeKind::Null);
  World world = periodic;
  const Mat2 sp = cell_stress(periodic);
  const PreparedState prep = prepare_probe_state(world, preset.biaxial.pressure, params.style, preset.flexible_relax);
  const MacroStress s0 = rve_stress(world, prep.rve, RveBoundary::ThroughCenters).boundary_sum;
  const MacroStress e0 = rve_stress(world, prep.rve, RveBoundary::Encompassing).boundary_sum;
  std::printf("state %s: %zu particles, ring %zu (sides %zu + %zu, membrane %zu), outside ring %zu, stopped %zu; "
              "RVE %zu (peripheral %zu, rattlers %zu); settle %llu steps\n",
              state_path.c_str(), world.particles.count(), prep.boundary.chain.size(), prep.boundary.left.size(),
              prep.boundary.right.size(), prep.conversion.membrane, prep.conversion.outside_ring,
              prep.conversion.stopped_contact_free, prep.rve.members(), prep.rve.peripheral.size(), prep.rve.rattlers.size(),
              static_cast<unsigned long long>(prep.settle.steps));
  std::printf("periodic sigma11 %.4e sigma22 %.4e ratio %.4f; RVE at the start: through centres %.4e %.4e ratio %.4f, "
              "encompassing %.4e %.4e ratio %.4f; rate %.3e\n",
              sp(0, 0), sp(1, 1), sp(0, 0) / sp(1, 1), s0.sigma(0, 0), s0.sigma(1, 1), s0.sigma(0, 0) / s0.sigma(1, 1),
              e0.sigma(0, 0), e0.sigma(1, 1), e0.sigma(0, 0) / e0.sigma(1, 1), params.strain_rate);
  std::ofstream csv;
  if (!series.empty()) {
    csv.open(series);
    csv << "kind,step,eps,psi,eps_measured,psi_measured,theta31_measured,sigma11_tc,sigma22_tc,sigma121_tc,T13_tc,"
           "sigma11_enc,sigma121_enc,kinetic_ratio,force_ratio,sigma11_tc_contact,sigma121_tc_contact,sigma11_enc_contact\n";
    csv.precision(10);
  }
  for (ProbeKind kind : kinds) {
    World w = world;
    FlexibleBoundary b = prep.boundary;
    const ProbeResult r = run_probe(w, b, prep.rve, kind, params, {}, !series.empty());
    const int tc = 0, en = 1;
    std::printf("%-11s steps %6llu  K_eps %.4f (enc %.4f, meas %.4f, ramp/secant %.4f)  K_psi %.4f (enc %.4f, meas %.4f, "
                "ramp/secant %.4f)  K_theta %.4f  stderr %.4f  strain ratio %.3f  rot ratio %.3f  kin %.2e  mismatch %.2e\n",
                to_string(kind), static_cast<unsigned long long>(r.steps), r.k_eps[tc].imposed, r.k_eps[en].imposed,
                r.k_eps[tc].measured, r.k_eps_ramp[tc].imposed, r.k_psi[tc].imposed, r.k_psi[en].imposed,
                r.k_psi[tc].measured, r.k_psi_ramp[tc].imposed, r.k_theta[tc].imposed, r.slope_stderr[tc], r.strain_ratio,
                r.rotation_ratio, r.kinetic_ratio, r.max_mismatch());
    for (const ProbeSample& q : r.series)
      csv << to_string(kind) << ',' << q.step << ',' << q.eps << ',' << q.psi << ',' << q.kinematics.displacement_gradient(0, 0)
          << ',' << q.kinematics.psi_112 << ',' << q.kinematics.theta_31 << ',' << q.stress[0].sigma(0, 0) << ','
          << q.stress[0].sigma(1, 1) << ',' << q.stress[0].sigma3[0][1][0] << ',' << q.stress[0].torque[0] << ','
          << q.stress[1].sigma(0, 0) << ',' << q.stress[1].sigma3[0][1][0] << ',' << q.kinetic_ratio << ',' << q.force_ratio
          << ',' << q.contact_stress[0].sigma(0, 0) << ',' << q.contact_stress[0].sigma3[0][1][0] << ','
          << q.contact_stress[1].sigma(0, 0) << '\n';
  }
  return 0;
}
