#pragma once
// When a probe cannot be trusted: the checks that flag it, each with its
// name in results.json. A flagged probe is reported but left out of the
// ensemble means (app/experiment.cpp).
//  - "not_relaxed"          (relaxed) the relaxation after the ramp did not converge.
//  - "relaxation_dominated" (relaxed) the modulus after the relaxation differs from the one at
//                           the end of the ramp by more than a factor relaxation_factor: an
//                           avalanche during the relaxation, not the increment, made the change.
//  - "strain_ratio"         the RVE's measured strain (eps_11, or psi_112 for bending) over the
//                           imposed one outside [1/strain_ratio_factor, strain_ratio_factor]: the
//                           RVE did not follow its boundary.
//  - "kinetic"              the RVE's kinetic energy (relative to the boundary's flow) over the
//                           elastic energy of its contacts above kinetic_ratio at the end: something
//                           in the measured sub-assembly still moves fast (a particle that flies,
//                           a collapse). The ring is left out: it is the boundary, not the measure.
//  - "sum_mismatch"         the boundary and contact sums of sigma (Eq. 5) differ by more than
//                           sum_mismatch at the end: the RVE is not near equilibrium.
//  - "not_reloaded"         (continued, on every probe of the state) the RVE's stress ratio did not
//                           come back to its value at the conversion within the reloading's limit.
//  - "active_set"           (stiffness) the sliding contacts did not settle within the solver's
//                           iterations (they cycle): no consistent tangent was found.
//  - "out_of_bounds"        the probe's modulus (through centres, imposed) outside its physical
//                           bounds: above bound_factor times the RVE's affine (Voigt) bound in
//                           magnitude (an elastic lattice reaches the bound itself; the margin
//                           is for a fit's noise), or an unloading or bending modulus that is not
//                           positive.
#include <string>
#include <vector>

#include "probe.hpp"

namespace granbend {

struct ProbeLimits {
  double relaxation_factor = 2.0;
  double strain_ratio_factor = 2.0;
  double kinetic_ratio = 1e-2;
  double sum_mismatch = 1e-2;
  double bound_factor = 1.2;
};

std::vector<std::string> probe_flags(const ProbeResult& probe, const Reload* reload, const ProbeLimits& limits);

}  // namespace granbend
