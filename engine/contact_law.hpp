#pragma once
// The linear-frictional contact law of the paper (Section 2): normal spring kn,
// incremental tangential spring kt capped by Coulomb friction mu*fn, no contact
// moments. Optional viscous dashpots (off by default; the probes use none).
namespace granbend {

struct ContactLaw {
  double kn = 1.0;   // normal stiffness [force/length]; k = 1 sets the unit of force
  double kt = 1.0;   // tangential stiffness; the paper uses kt = kn
  double mu = 0.5;   // Coulomb friction coefficient
  // Dashpot damping ratios zeta: c = 2 zeta sqrt(m* k) (linear spring-dashpot,
  // restitution e = exp(-pi zeta / sqrt(1 - zeta^2))). 0 = elastic.
  double normal_damping_ratio = 0.0;
  double tangential_damping_ratio = 0.0;
};

}  // namespace granbend
