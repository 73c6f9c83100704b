#pragma once
// The incremental probes of the paper (Fig. 2): biaxial compression and
// extension (d psi = 0) and "bending" (d eps_11 = 0, d psi != 0), imposed on
// the side particles through Eqs. (1)-(2), the membrane pressure acting
// throughout, and a null probe (nothing imposed) as a control of drift. Two
// styles (ProbeStyle):
//  - Relaxed: from a static equilibrium, the increment is ramped over
//    `ramp_steps`, then the state is relaxed with the sides held; the moduli
//    are the changes between the two equilibria.
//  - Continued: the paper's "the sides approached (or retracted) at a constant
//    rate of strain" as "a continuation of the initial monotonic loading": no
//    relaxation; the state converted from the periodic cell, still moving as it
//    did, continues at the initial loading's strain rate (compression carries
//    the side motion on, extension reverses it, bending rotates the sides so
//    that the RVE's top and bottom edges move as fast). The moduli are the
//    least-squares slopes of the RVE's stresses against the imposed measure
//    over the probe, after a transient.
// The moduli of Eqs. (9)-(12):
//   K_eps   = (d sigma_11 / d eps_11) / k
//   K_psi   = (2/k) (d sigma_121 / d psi_121) (A / I22)
//   K_theta = (1/k) (d T_13 / d theta_3,1) (A / I22)
//   K_mu    = (1/k) (d mu_13 / d theta_3,1) (A / I22)
// each with the imposed strain measure (d eps_11, d psi_112, d theta_3,1 = -d psi
// by Eq. 2) and with the RVE-measured one (boundary-average gradient, fitted
// second gradient, fitted rotation gradient).
#include <array>
#include <string>
#include <vector>

#include "relax.hpp"
#include "rve.hpp"

namespace granbend {

enum class ProbeKind { Compression, Extension, Bending, Null };
const char* to_string(ProbeKind kind);
// Stiffness: the quasi-static tangent of the state's contact network (stiffness.hpp), no dynamics.
enum class ProbeStyle { Relaxed, Continued, Stiffness };
const char* to_string(ProbeStyle style);

inline constexpr std::uint64_t kProbeRelaxMaxSteps = 200'000;

struct ProbeParams {
  ProbeStyle style = ProbeStyle::Relaxed;
  // |d eps_11| of compression and extension; bending: d psi_112 such that the
  // strain at the top and bottom of the RVE equals it, i.e.
  // d psi = strain_increment / (RVE half-height). Continued: over the fit window.
  double strain_increment = 1e-4;
  std::uint64_t ramp_steps = 2000;
  // Relaxed (and the conversion before it): a relaxation still above its ratios after
  // kProbeRelaxMaxSteps steps is given up (a probe then flagged not_relaxed). Of the 4382 that
  // converged in the kept ensembles, 99 % within 37 050 steps and 5 beyond 200 000; the 78 that
  // never did ran to the former 2e6 (docs/benchmarks.md, "Relaxations that never end").
  RelaxCriterion relax{.max_steps = kProbeRelaxMaxSteps};
  // Continued: |d eps_11 / dt| (the experiment sets the initial loading's, at the state); the
  // reloading after the conversion: the loading continues under the flexible boundaries for at
  // least min_reload_strain (the conversion's shock), then until the RVE's stress ratio, averaged
  // over the last strain_increment, is back to reload_ratio of its value at the conversion, at most
  // max_reload_strain (states that were not loading, the 0 % state, are not reloaded). The
  // defaults make it a fixed reload (min = max), the ratio only checked at its end: a reload that
  // stops when the ratio crosses the threshold starts every probe on a rise of the sawtooth the
  // stress follows under continued loading (an optional-stopping bias; 2e-3 covers the recovery
  // strains measured at 1024 circles, 5e-4 to 1.3e-3); then per probe a transient left out of the fit,
  // transient_transits times the time an elastic wave takes to cross the RVE (its width over
  // sqrt(kn / density)), followed by the fit window of strain_increment (bending: the strain at
  // the RVE's top and bottom edges); steps between samples of the fit.
  double strain_rate = 0.0;
  double reload_ratio = 0.95;
  double min_reload_strain = 2e-3;
  double max_reload_strain = 2e-3;
  double transient_transits = 3.0;
  std::uint64_t sample_interval = 20;
};

struct ModulusPair {
  double imposed = 0.0;   // with the imposed strain measure
  double measured = 0.0;  // with the RVE-measured strain measure
};

// One sample of a continued probe (or the ends of a relaxed one).
struct ProbeSample {
  std::uint64_t step = 0;
  double eps = 0.0, psi = 0.0;  // imposed since the probe's start
  RveKinematics kinematics;     // measured since the probe's start
  std::array<MacroStress, 2> stress;  // boundary sums, by RveBoundary
  std::array<MacroStress, 2> contact_stress;  // contact sums, by RveBoundary
  double kinetic_ratio = 0.0;   // equilibrium.hpp
  double force_ratio = 0.0;
};

struct ProbeResult {
  ProbeKind kind = ProbeKind::Compression;
  ProbeStyle style = ProbeStyle::Relaxed;
  double d_eps = 0.0, d_psi = 0.0;       // imposed over the measurement (continued: the fit window)
  RveKinematics kinematics;               // measured over the same
  std::array<RveStress, 2> before, after; // by RveBoundary, at the measurement's ends
  std::array<ModulusPair, 2> k_eps, k_psi, k_theta, k_mu;  // by RveBoundary; only the probe's own moduli are set
  // Relaxed: the moduli at the end of the ramp, before the relaxation. Continued: the secants
  // over the fit window (ends only), beside the least-squares slopes above.
  std::array<ModulusPair, 2> k_eps_ramp, k_psi_ramp, k_theta_ramp;
  std::array<double, 2> slope_stderr{};   // continued: standard error of the probe's main imposed slope (K units)
  // K_eps and K_psi from the contact sums of Eqs. (5)-(6) instead of the boundary sums. Equal in
  // equilibrium; in a dynamic (continued) probe the boundary sums also carry the RVE's inertia and
  // body damping, sum over members of (m a - F_damping) x, which the contact sums (the mean
  // stress: the average-stress theorem with body forces, Nemat-Nasser & Hori, Micromechanics,
  // 1999) leave out.
  std::array<ModulusPair, 2> k_eps_contact, k_psi_contact;
  // Measured over imposed: eps_11 (compression, extension) or psi_112 (bending); NaN for the null probe.
  double strain_ratio = 0.0;
  double rotation_ratio = 0.0;            // bending: theta_3,1 measured / (-d psi)
  double kinetic_ratio = 0.0;             // at the end (equilibrium.hpp)
  double voigt_modulus = 0.0;             // through centres, at the start (rve.hpp): no modulus above it
  SideReactions reactions_before, reactions_after;
  RelaxResult relax;
  std::uint64_t steps = 0, transient_steps = 0, samples = 0;
  double transient_strain = 0.0;          // continued: the transient as imposed strain
  std::vector<ProbeSample> series;        // continued, when ProbeObserver asks to keep it
  bool active_set_converged = true;       // stiffness: the sliding contacts settled (stiffness.hpp)
  double max_mismatch() const;  // largest boundary/contact-sum mismatch, both variants, at the end
};

// A periodic state made ready for probes of a style: converted to flexible boundaries, then
// relaxed with the sides held (Relaxed) or kept in the cell's motion (Continued), the RVE
// defined on it and the origin of Eqs. (1)-(2) put at the RVE's centroid.
// Continued: the conversion's boundary is compliant where the periodic neighbours were stiff (the
// membrane is a pressure), and at and after the peak the RVE's stress falls by 10-20 % within a
// few thousand steps of it; the paper's conversion keeps "a fabric and stress that is nearly the
// same as during the preceding loading stage", so the loading first continues under the flexible
// boundaries ("a continuation of the initial monotonic loading") until the RVE's stress ratio
// sigma_11/sigma_22 is back within reload_ratio of its value at the conversion (the same RVE's, so
// that a small RVE's difference from its whole periodic cell does not enter).
struct Reload {
  double periodic_ratio = 0.0;  // sigma_11/sigma_22 of the periodic state (cell stress)
  double start_ratio = 0.0;     // the RVE's, at the conversion (the reference)
  double lowest_ratio = 0.0;    // the RVE's lowest during the reloading
  double ratio = 0.0;           // the RVE's when the probes branch off (the last sample)
  double strain = 0.0;          // imposed compression of the reloading
  std::uint64_t steps = 0;
  bool loading = false;         // the periodic state was being loaded (else: no reloading)
  bool recovered = false;       // reload_ratio reached within max_reload_strain (or not loading)
};
struct PreparedState {
  FlexibleBoundary boundary;
  Rve rve;
  ConversionReport conversion;
  RelaxResult settle;  // Relaxed only
  Reload reload;       // Continued only
};
using FlexibleObserver = std::function<bool(const World&, const FlexibleBoundary&)>;
PreparedState prepare_probe_state(World& world, double pressure, const ProbeParams& params,
                                  const RelaxCriterion& relax, const FlexibleObserver& observer = {});

// Relaxes a flexible-boundary world with its sides held until the criterion holds.
RelaxResult relax_flexible(World& world, FlexibleBoundary& boundary, const RelaxCriterion& criterion,
                           const StepObserver& observer = {});

// Runs one probe from a prepared state: relaxed (a static equilibrium, RVE defined on it) or
// continued (the converted state with continue_cell_motion applied). keep_series: the continued
// probe's samples go into ProbeResult::series.
ProbeResult run_probe(World& world, FlexibleBoundary& boundary, const Rve& rve, ProbeKind kind,
                      const ProbeParams& params, const StepObserver& observer = {}, bool keep_series = false);

// The quasi-static probe of a state (stiffness.hpp): the increment of the contact network's tangent
// stiffness under the probe's imposed increments, measured by the same RVE sums and kinematics.
// The probes of one state share its factorised stiffness (pass one StiffnessSystem of world and
// boundary to each kind); the overload without it makes one of its own.
struct StiffnessSolution;
class StiffnessSystem;
ProbeResult run_stiffness_probe(const World& world, const FlexibleBoundary& boundary, const Rve& rve, ProbeKind kind,
                                const ProbeParams& params, StiffnessSolution* solution = nullptr);
ProbeResult run_stiffness_probe(StiffnessSystem& system, const World& world, const Rve& rve, ProbeKind kind,
                                const ProbeParams& params, StiffnessSolution* solution = nullptr);

// RVE half-height used to scale the bending increment, and its width (peripheral centres).
double rve_half_height(const World& world, const Rve& rve);
double rve_width(const World& world, const Rve& rve);

// Least-squares slope of y against x and its standard error (NaN for fewer than 3 points).
struct LineFit {
  double slope = 0.0, stderr_slope = 0.0;
};
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace granbend
