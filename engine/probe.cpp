#include "probe.hpp"

#include <algorithm>
#include <cmath>

namespace granbend {

const char* to_string(ProbeKind kind) {
  switch (kind) {
    case ProbeKind::Compression: return "compression";
    case ProbeKind::Extension: return "extension";
    case ProbeKind::Bending: return "bending";
  }
  return "?";
}

double ProbeResult::max_mismatch() const { return std::max(after[0].max_mismatch(), after[1].max_mismatch()); }

RelaxResult relax_flexible(World& world, FlexibleBoundary& boundary, const RelaxCriterion& criterion,
                           const StepObserver& observer) {
  boundary.eps_rate = boundary.psi_rate = 0.0;
  RelaxResult result;
  while (result.steps < criterion.max_steps) {
    const std::uint64_t chunk = std::min(criterion.check_interval, criterion.max_steps - result.steps);
    for (std::uint64_t s = 0; s < chunk; ++s) step_flexible(world, boundary);
    result.steps += chunk;
    result.measure = measure_equilibrium(world);
    if (observer && !observer(world)) {
      result.stopped = true;
      break;
    }
    if (result.steps >= criterion.min_steps && result.measure.force_ratio < criterion.force_ratio &&
        result.measure.moment_ratio < criterion.moment_ratio) {
      result.converged = true;
      break;
    }
  }
  return result;
}

double rve_half_height(const World& world, const Rve& rve) {
  double lo = 1e300, hi = -1e300;
  for (std::uint32_t k : rve.peripheral) {
    lo = std::min(lo, world.particles.y[k] - rve.origin.y());
    hi = std::max(hi, world.particles.y[k] - rve.origin.y());
  }
  return 0.5 * (hi - lo);
}

ProbeResult run_probe(World& world, FlexibleBoundary& boundary, const Rve& rve, ProbeKind kind,
                      const ProbeParams& params, const StepObserver& observer) {
  ProbeResult r;
  r.kind = kind;
  const double k = world.params.law.kn;
  switch (kind) {
    case ProbeKind::Compression: r.d_eps = -params.strain_increment; break;
    case ProbeKind::Extension: r.d_eps = params.strain_increment; break;
    case ProbeKind::Bending: r.d_psi = params.strain_increment / rve_half_height(world, rve); break;
  }
  const Configuration reference = snapshot_configuration(world);
  for (int v = 0; v < 2; ++v) r.before[v] = rve_stress(world, rve, static_cast<RveBoundary>(v));
  r.reactions_before = side_reactions(world, boundary);
  const std::uint64_t step0 = world.step_count;
  // Ramp: constant rates of Eqs. (1)-(2), positions from the assembly's origin.
  const double duration = static_cast<double>(params.ramp_steps) * world.dt;
  boundary.eps_rate = r.d_eps / duration;
  boundary.psi_rate = r.d_psi / duration;
  for (std::uint64_t s = 0; s < params.ramp_steps; ++s) step_flexible(world, boundary);
  r.relax = relax_flexible(world, boundary, params.relax, observer);
  r.steps = world.step_count - step0;
  for (int v = 0; v < 2; ++v) r.after[v] = rve_stress(world, rve, static_cast<RveBoundary>(v));
  r.reactions_after = side_reactions(world, boundary);
  r.kinematics = rve_kinematics(reference, world, rve);
  for (int v = 0; v < 2; ++v) {
    const double a_over_i = rve.area[v] / rve.i22[v];
    const MacroStress& b0 = r.before[v].boundary_sum;
    const MacroStress& b1 = r.after[v].boundary_sum;
    if (kind != ProbeKind::Bending) {
      const double ds11 = b1.sigma(0, 0) - b0.sigma(0, 0);
      r.k_eps[v] = {ds11 / r.d_eps / k, ds11 / r.kinematics.displacement_gradient(0, 0) / k};  // Eq. (9)
    } else {
      const double ds121 = b1.sigma3[0][1][0] - b0.sigma3[0][1][0];
      const double dT13 = b1.torque[0] - b0.torque[0];
      const double dmu13 = b1.couple[0] - b0.couple[0];
      r.k_psi[v] = {2.0 / k * ds121 / r.d_psi * a_over_i,
                    2.0 / k * ds121 / r.kinematics.psi_112 * a_over_i};          // Eq. (10)
      r.k_theta[v] = {dT13 / (-r.d_psi) * a_over_i / k,
                      dT13 / r.kinematics.theta_31 * a_over_i / k};               // Eq. (11), theta_3,1 = -psi
      r.k_mu[v] = {dmu13 / (-r.d_psi) * a_over_i / k, dmu13 / r.kinematics.theta_31 * a_over_i / k};  // Eq. (12)
    }
  }
  return r;
}

}  // namespace granbend
