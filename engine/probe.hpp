#pragma once
// The incremental probes of the paper (Fig. 2): biaxial compression and
// extension (d psi = 0) and "bending" (d eps_11 = 0, d psi != 0), applied to
// the side particles through Eqs. (1)-(2) gradually over `ramp_steps`, then
// relaxed with the sides held, the membrane pressure acting throughout. The
// RVE's stresses before and after give the moduli of Eqs. (9)-(11):
//   K_eps   = (d sigma_11 / d eps_11) / k
//   K_psi   = (2/k) (d sigma_121 / d psi_121) (A / I22)
//   K_theta = (1/k) (d T_13 / d theta_3,1) (A / I22)
//   K_mu    = (1/k) (d mu_13 / d theta_3,1) (A / I22)
// each with the imposed strain measure (d eps_11, d psi_112, d theta_3,1 = -d psi
// by Eq. 2) and with the RVE-measured one (boundary-average gradient, fitted
// second gradient, fitted rotation gradient).
#include <array>

#include "relax.hpp"
#include "rve.hpp"

namespace granbend {

enum class ProbeKind { Compression, Extension, Bending };
const char* to_string(ProbeKind kind);

struct ProbeParams {
  double strain_increment = 1e-4;      // |d eps_11| of compression and extension
  // d psi_112 of bending: the strain at the top and bottom of the RVE equals
  // strain_increment, i.e. d psi = strain_increment / (RVE half-height).
  std::uint64_t ramp_steps = 2000;
  RelaxCriterion relax;
};

struct ModulusPair {
  double imposed = 0.0;   // with the imposed strain measure
  double measured = 0.0;  // with the RVE-measured strain measure
};

struct ProbeResult {
  ProbeKind kind = ProbeKind::Compression;
  double d_eps = 0.0, d_psi = 0.0;       // imposed
  RveKinematics kinematics;               // measured over the RVE
  std::array<RveStress, 2> before, after; // by RveBoundary
  std::array<ModulusPair, 2> k_eps, k_psi, k_theta, k_mu;  // by RveBoundary; only the probe's own moduli are set
  SideReactions reactions_before, reactions_after;
  RelaxResult relax;
  std::uint64_t steps = 0;
  double max_mismatch() const;  // largest boundary/contact-sum mismatch, both variants, after the probe
};

// Relaxes a flexible-boundary world with its sides held until the criterion holds.
RelaxResult relax_flexible(World& world, FlexibleBoundary& boundary, const RelaxCriterion& criterion,
                           const StepObserver& observer = {});

// Runs one probe on a copy-able prepared state (relaxed, RVE defined on it).
ProbeResult run_probe(World& world, FlexibleBoundary& boundary, const Rve& rve, ProbeKind kind,
                      const ProbeParams& params, const StepObserver& observer = {});

// RVE half-height used to scale the bending increment.
double rve_half_height(const World& world, const Rve& rve);

}  // namespace granbend
