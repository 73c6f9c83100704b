#include "probe_checks.hpp"

#include <algorithm>
#include <cmath>

namespace granbend {

std::vector<std::string> probe_flags(const ProbeResult& r, const Reload* reload, const ProbeLimits& limits) {
  std::vector<std::string> flags;
  if (r.kind == ProbeKind::Null) return flags;  // a control: nothing of it enters the means
  const int tc = static_cast<int>(RveBoundary::ThroughCenters);
  if (r.style == ProbeStyle::Relaxed) {
    if (!r.relax.converged) flags.push_back("not_relaxed");
    const double k_final = r.kind == ProbeKind::Bending ? r.k_psi[tc].imposed : r.k_eps[tc].imposed;
    const double k_ramp = r.kind == ProbeKind::Bending ? r.k_psi_ramp[tc].imposed : r.k_eps_ramp[tc].imposed;
    // Both of one sign and within the factor of each other, or the relaxation made the modulus.
    const bool same_sign = (k_final > 0.0) == (k_ramp > 0.0);
    const double ratio = std::abs(k_final) / std::max(std::abs(k_ramp), 1e-300);
    if (!same_sign || ratio > limits.relaxation_factor || ratio < 1.0 / limits.relaxation_factor)
      flags.push_back("relaxation_dominated");
  }
  // An active set that cycles gives the last solve's moduli, not a consistent tangent.
  if (r.style == ProbeStyle::Stiffness && !r.active_set_converged) flags.push_back("active_set");
  if (!(r.strain_ratio >= 1.0 / limits.strain_ratio_factor && r.strain_ratio <= limits.strain_ratio_factor))
    flags.push_back("strain_ratio");
  if (!(r.kinetic_ratio <= limits.kinetic_ratio)) flags.push_back("kinetic");
  const double mismatch = std::max(r.after[0].mismatch_sigma, r.after[1].mismatch_sigma);
  if (!(mismatch <= limits.sum_mismatch)) flags.push_back("sum_mismatch");
  if (r.style == ProbeStyle::Continued && reload && reload->loading && !reload->recovered) flags.push_back("not_reloaded");
  const double k = r.kind == ProbeKind::Bending ? r.k_psi[tc].imposed : r.k_eps[tc].imposed;
  const bool must_be_positive = r.kind != ProbeKind::Compression;  // unloading and bending
  if (!(std::abs(k) <= limits.bound_factor * r.voigt_modulus) || (must_be_positive && !(k > 0.0))) flags.push_back("out_of_bounds");
  return flags;
}

}  // namespace granbend
